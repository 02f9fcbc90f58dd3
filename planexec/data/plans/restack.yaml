plan: RESTACK
doc: >
  Recovery of STACK's final check (STACK_ERROR failed: with the hand out of the way
  the top cube's free top edges put it outside the threshold). The free edges are the
  better measurement (no finger hides them), so: measure that error once more, GRASP
  the top cube where it stands on the bottom cube (5.2), LIFT it, CORRECT by the
  measured error (and the grip's push), PUTDOWN again, make the visual check that marks
  it stable (rule II, PLACE_ERROR; corrected while it is not inside STACK's aim:
  SHIFT_ON; a slip there is recovered by RESEAT), release it and move the hand away,
  and locate the top cube's top edges again for the caller's check, which is then
  retried.
params:
  top:       {type: object}
  bottom:    {type: object}
  threshold: {type: length, default: "0.1 in"}
  margin:    {type: length, default: "0.045 in"}  # STACK passes its own (corner + arm repeatability)
  offset_x:  {type: length, default: "0.125 in"}
  offset_y:  {type: length, default: "0.125 in"}
  park_x:    {type: length, default: "0 in"}
  park_y:    {type: length, default: "14 in"}
  park_z:    {type: length, default: "8 in"}
let:
  # 5.4 e-f: the visual check stops inside the threshold as STACK's loop does; at the
  # goal's threshold a landing the final check rejects was released (docs/tuning.md)
  aim: "threshold - margin / 2"
steps:
  - id: error                      # the free top edges against the bottom cube (WM6)
    skill: STACK_ERROR
    args: {object: "${top}", onto: "${bottom}", offset: "${[offset_x, offset_y]}",
           threshold: "${world.objects[top].size}"}
    save: free
    on_failure:
      # a corner's edges not found in this view (noise, a lost window): look again
      - match: {failure: perception.not_found}
        action: retry
        max: 2
  - id: grasp                      # 5.2, the top cube on the bottom one
    plan: grasp
    args: {cube: "${top}", threshold: "${threshold}"}
  - id: shift                      # lift, correct by it, put down, check (rule II)
    plan: shift_on
    args: {top: "${top}", bottom: "${bottom}", dx: "${-free.dx}", dy: "${-free.dy}",
           threshold: "${aim}", offset_x: "${offset_x}", offset_y: "${offset_y}"}
    on_failure:
      # the cube slipped out of the hand (LIFT or PUTDOWN felt it): find it, grasp it
      # again, put it back and check it; then release it
      - match: {failure: hardware.grip_slipped}
        action: recover
        plan: reseat
        args: &reseat {top: "${top}", bottom: "${bottom}", threshold: "${threshold}",
                       offset_x: "${offset_x}", offset_y: "${offset_y}"}
        then: resume
      - match: {failure: hardware.grip_failed, skill: PUTDOWN}
        action: recover
        plan: reseat
        args: *reseat
        then: resume
  - id: release
    skill: UNGRASP
    args: {opening: "2.4 in"}
  - id: clear
    skill: LIFT
    args: {height: "2 in"}
  - id: away
    skill: MOVETO
    args: {x: "${park_x}", y: "${park_y}", z: "${park_z}"}
  - id: verify
    skill: LOCATE_TOP_EDGES
    args: {object: "${top}"}
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 2
      # the faces saturate in a bright light, or the yaw is off: look again
      - match: {failure: perception.not_found}
        action: recover
        plan: look_again
        args: {cube: "${top}"}
        then: resume
