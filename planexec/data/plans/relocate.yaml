plan: RELOCATE
doc: >
  The bottom cube's top edges were not found with the top cube just grasped: the arm
  reaching over it from behind hides it when the top cube stands in front of it (2 of
  100 stacks). Lift the held cube, take it to the park position out of
  the camera's way, and locate the cube's top edges again (5.4 b). The caller resumes
  after the failed look, and its carry starts from the park position.
params:
  cube:   {type: object}
  park_x: {type: length, default: "0 in"}
  park_y: {type: length, default: "14 in"}
  park_z: {type: length, default: "8 in"}
steps:
  - id: clear
    skill: LIFT
    args: {height: "2 in"}
  - id: away
    skill: MOVETO
    args: {x: "${park_x}", y: "${park_y}", z: "${park_z}"}
  - id: look
    skill: LOCATE_TOP_EDGES
    args: {object: "${cube}"}
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 2
      # the faces saturate in a bright light, or the yaw is off: look again
      - match: {failure: perception.not_found}
        action: recover
        plan: look_again
        args: {cube: "${cube}"}
        then: resume
