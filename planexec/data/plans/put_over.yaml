plan: PUT_OVER
doc: >
  Recovery of STACK's feedback loop when no corner of the held cube was found and the
  hand says it may not stand (STANDS, rule II): it is still in the hand, so the state is
  recoverable (docs/envelope.md item 18). LIFT it, find the hand-mark, move it over the
  bottom cube by where the hand-mark puts it (HELD_ERROR, 5.1.3), find the hand-mark
  there (rule III), PUTDOWN again and ask the hand again whether it stands. The caller
  resumes with the release, and its check with the hand away judges the stack.
params:
  top:       {type: object}
  bottom:    {type: object}
  offset_x:  {type: length, default: "0.125 in"}
  offset_y:  {type: length, default: "0.125 in"}
let:
  offset: "[offset_x, offset_y]"
steps:
  - id: lift
    skill: LIFT
  - id: look                       # the hand-mark over the bottom cube (WM2, 5.1.5 b)
    skill: FIND_HAND
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
  - id: held
    skill: HELD_ERROR
    args: {object: "${top}", onto: "${bottom}", offset: "${offset}"}
    save: held
  - id: over
    skill: CORRECT
    args: {dx: "${-held.dx}", dy: "${-held.dy}"}
    on_failure:
      # stopped part of the way (5.1.6): put it down there, the hand judges it
      - match: {failure: hardware.arm_stopped}
        action: answer
  - id: resight                    # rule III at the new point
    skill: FIND_HAND
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
  - id: down
    skill: PUTDOWN
    args: {onto: "${bottom}"}
    guards: [I, III, IV]
  - id: stand
    plan: stand_check
    args: {top: "${top}", bottom: "${bottom}"}
