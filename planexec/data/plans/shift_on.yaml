plan: SHIFT_ON
doc: >
  RESTACK's correction of a top cube grasped where it stands on the bottom cube: LIFT
  it, CORRECT by the error measured with the hand away (the free top edges) and by the
  push the grip gave it (centring it between the fingers), PUTDOWN
  again and make the visual check that marks it stable (STACK_CHECK, rule II). One step
  of RESTACK, so that a slip anywhere in it is recovered as a whole (RESEAT).
params:
  top:       {type: object}
  bottom:    {type: object}
  dx:        {type: length}
  dy:        {type: length}
  threshold: {type: length, default: "0.1 in"}
  offset_x:  {type: length, default: "0.125 in"}
  offset_y:  {type: length, default: "0.125 in"}
steps:
  - id: lift
    skill: LIFT
  - id: correct                    # the unobstructed measurement, less the grip's push (5.2 f)
    skill: CORRECT
    args: {dx: "${dx}", dy: "${dy}", grip_push_of: "${top}"}
    on_failure:
      # stopped part of the way (5.1.6): never repeated; the check measures again
      - match: {failure: hardware.arm_stopped}
        action: answer
  - id: down
    skill: PUTDOWN
    args: {onto: "${bottom}"}
  - id: check                      # rule II's visual check; the caller judges the result
    plan: stack_check
    args: {top: "${top}", bottom: "${bottom}", threshold: "${threshold}",
           offset_x: "${offset_x}", offset_y: "${offset_y}"}
