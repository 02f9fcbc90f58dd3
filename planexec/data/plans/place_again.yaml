plan: PLACE_AGAIN
doc: >
  Recovery of PLACE's feedback loop when the held cube's corner was not found after a
  PUTDOWN (perception.not_found) or the loop ran out (tolerance). As STACK judges its
  stack with the hand away (STAND_CHECK, STACK_ERROR, RESTACK), the cube, set down on
  the table (stable, rule II), is released and the hand moved out of the camera's way;
  the cube is located free (LOCATE_CUBE, then its top edges: no finger hides them) and,
  while it is off the place, grasped again (5.2), lifted, corrected by that error, put
  down, released and located again (bounded: still off, a known failure). The caller
  resumes after its feedback loop, with the hand already open.
params:
  cube:      {type: object}
  x:         {type: length}
  y:         {type: length}
  threshold: {type: length, default: "0.1 in"}
  margin:    {type: length, default: "0.03 in"}
  park_x:    {type: length, default: "0 in"}      # where the hand waits: the arm's rest
  park_y:    {type: length, default: "14 in"}
  park_z:    {type: length, default: "8 in"}
let:
  aim: "threshold - margin"        # as PLACE's
  miss: "max(abs(world.objects[cube].ctc.x - x), abs(world.objects[cube].ctc.y - y))"
steps:
  - id: look
    plan: place_seen
    args: &seen {cube: "${cube}", park_x: "${park_x}", park_y: "${park_y}",
                 park_z: "${park_z}"}
  - id: again                      # off the place: grasp, correct by the free error
    when: "miss >= aim"
    loop:
      until: "miss < aim"
      max: 3
      steps:
        - id: grasp
          plan: grasp
          args: {cube: "${cube}", threshold: "${threshold}"}
        - id: lift
          skill: LIFT
        - id: correct              # the incremental move: never blindly repeated
          skill: CORRECT
          args: {dx: "${x - world.objects[cube].ctc.x}",
                 dy: "${y - world.objects[cube].ctc.y}"}
          on_failure:
            # stopped part of the way (5.1.6): put it down and measure again
            - match: {failure: hardware.arm_stopped}
              action: answer
        - id: down
          skill: PUTDOWN
          args: {onto: table}
        - id: relook
          plan: place_seen
          args: *seen
