plan: PUT_OVER
doc: >
  Recovery of STACK's feedback loop when no corner of the held cube was found (or the
  hand said it may not stand): the hand-mark, found by the loop at this pose, still tells
  where the held cube is (HELD_ERROR, 5.1.3). Put down ``coarse`` or more off (a carry
  the coordination error left 0.5-0.9 in off, the cube hanging over the bottom cube's
  edge, where the corner-finder finds none of its corners), it is still in the hand: LIFT
  it, move it over by that error, find the hand-mark there (rule III) and PUTDOWN again
  (docs/envelope.md item 18). Then the hand says whether it stands (STAND_CHECK, rule
  II); the caller resumes with the release, and its check with the hand away judges the
  stack.
params:
  top:       {type: object}
  bottom:    {type: object}
  offset_x:  {type: length, default: "0.125 in"}
  offset_y:  {type: length, default: "0.125 in"}
  coarse:    {type: length, default: "0.4 in"}   # this far off it is put over again
let:
  offset: "[offset_x, offset_y]"
steps:
  - id: held                       # the loop's hand-mark sighting, at this pose
    skill: HELD_ERROR
    args: {object: "${top}", onto: "${bottom}", offset: "${offset}"}
    save: held
  - id: lift
    skill: LIFT
    when: &gross "held.max_abs >= coarse"
  - id: over                       # the lift is vertical: the error stands
    skill: CORRECT
    args: {dx: "${-held.dx}", dy: "${-held.dy}"}
    when: *gross
    on_failure:
      # stopped part of the way (5.1.6): put it down there, the hand judges it
      - match: {failure: hardware.arm_stopped}
        action: answer
  - id: resight                    # rule III at the new point
    skill: FIND_HAND
    when: *gross
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
  - id: down
    skill: PUTDOWN
    args: {onto: "${bottom}"}
    guards: [I, III, IV]
    when: *gross
  - id: stand
    plan: stand_check
    args: {top: "${top}", bottom: "${bottom}"}
