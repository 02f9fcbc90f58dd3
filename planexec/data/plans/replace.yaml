plan: REPLACE
doc: >
  Recovery of PLACE's feedback loop when the cube slipped out of the hand (LIFT felt the
  grip go, hardware.grip_slipped) or was no longer in it (PUTDOWN felt no support,
  hardware.grip_failed): it fell at or near the place. Find it and grasp it again
  (REGRASP_DROPPED), carry it back above the place, find the hand-mark there (rule
  III), PUTDOWN and make PLACE's feedback loop again (5.3 c-f); the caller resumes with
  the release.
params:
  cube:      {type: object}
  x:         {type: length}
  y:         {type: length}
  threshold: {type: length, default: "0.1 in"}
  clearance: {type: length, default: "0.5 in"}
  margin:    {type: length, default: "0.03 in"}
let:
  aim: "threshold - margin"        # as PLACE's
steps:
  - id: regrasp
    plan: regrasp_dropped
    args: {cube: "${cube}", threshold: "${threshold}"}
  - id: carry
    skill: MOVETO
    args: {x: "${x}", y: "${y}", z: "${0.75 * world.objects[cube].size + clearance}"}
  - id: corrections                # as PLACE's: the same carry to the same place
    skill: FIND_HAND
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
      # a place near the camera (placement seed 4 in PLACE): the mark turned away with
      # the regrasp's yaw, or among the cube's edges: turn it to the camera, look, then
      # 1 in higher (LOOK_FACING, as PLACE's)
      - match: {failure: perception.not_found}
        action: recover
        plan: look_facing
        args: {x: "${x}", y: "${y}", z: "${0.75 * world.objects[cube].size + clearance}"}
        then: resume
  - id: down
    skill: PUTDOWN
    args: {onto: table, max_travel: "${clearance + 0.5 * world.objects[cube].size + 0.0254}"}  # 1 in more: see corrections
    guards: [III, V]
  - id: feedback                   # as PLACE's (5.3 c-f)
    loop:
      until: "err.max_abs < aim"
      max: 6
      steps:
        - id: look
          skill: FIND_HAND
          on_failure:
            # as PLACE's: not found with the cube set down, found 1 in higher
            - match: {failure: perception.not_found}
              action: recover
              plan: look_above
              args: {onto: table}
              then: resume
        - id: measure
          skill: PLACE_ERROR
          args: {object: "${cube}", x: "${x}", y: "${y}", threshold: "${aim}"}
          save: err
          on_failure:
            - match: {failure: perception.not_found}
              action: retry
              max: 2
        - id: lift
          skill: LIFT
          when: "err.max_abs >= aim"
        - id: correct              # the incremental move: never blindly repeated
          skill: CORRECT
          args: {dx: "${-err.dx}", dy: "${-err.dy}"}
          when: "err.max_abs >= aim"
          on_failure:
            - match: {failure: hardware.arm_stopped}
              action: answer
        - id: redown
          skill: PUTDOWN
          args: {onto: table}
          when: "err.max_abs >= aim"
    on_failure:
      # as PLACE's: the corner not found after the PUTDOWN, or the loop ran out: judge
      # the cube set down with the hand away, correct it from there
      - match: {failure: [perception.not_found, tolerance]}
        action: recover
        plan: place_again
        args: {cube: "${cube}", x: "${x}", y: "${y}", threshold: "${threshold}",
               margin: "${margin}"}
        then: resume
