plan: LOOK_FACING
doc: >
  The hand-mark was not found over a table point a cube was carried to with the yaw it
  was grasped at: where the direction to the camera differs much from the grasp
  point's (near the camera), the mark facing the camera there can be turned 60-80 deg
  from it, seen too narrow to find. Turn the hand over the point so the fingers are
  parallel to the held cube's MVVF there, as GRASP held it (5.2 a; MOVETO mvvf: by a
  multiple of 90 deg, the cube's yaw unchanged modulo 90 deg), and find the mark
  (FIND_HAND); not found still, look 1 in higher (LOOK_HIGHER). The caller resumes
  with its PUTDOWN.
params:
  x: {type: length}
  y: {type: length}
  z: {type: length}
steps:
  - id: turn
    skill: MOVETO
    args: {x: "${x}", y: "${y}", z: "${z}", mvvf: true}
    on_failure:
      - match: {failure: hardware.arm_stopped.opposing_force}
        action: escalate
      - match: {failure: hardware.arm_stopped}
        action: retry
        max: 2
        backoff: "0.5 s"
  - id: look
    skill: FIND_HAND
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
      - match: {failure: perception.not_found}
        action: recover
        plan: look_higher
        args: {height: "1 in"}
        then: resume
