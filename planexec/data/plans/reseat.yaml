plan: RESEAT
doc: >
  Recovery of STACK's feedback loop when the top cube slipped out of the hand (LIFT
  felt the grip go, hardware.grip_slipped) or was no longer in it (PUTDOWN felt no
  support, hardware.grip_failed): it fell back on the bottom cube or beside it. Find it
  and grasp it again (REGRASP_DROPPED: LOCATE_CUBE looks on the bottom cube under the
  hand first, then on the table); if it fell off, carry it back above the bottom cube,
  find the hand-mark there (rule III) and PUTDOWN; then the visual check that marks it
  stable (STACK_CHECK, rule II). The caller resumes with the release, and its check with
  the hand away judges the stack.
params:
  top:       {type: object}
  bottom:    {type: object}
  threshold: {type: length, default: "0.1 in"}
  offset_x:  {type: length, default: "0.125 in"}
  offset_y:  {type: length, default: "0.125 in"}
  clearance: {type: length, default: "0.5 in"}
steps:
  - id: regrasp
    plan: regrasp_dropped
    args: {cube: "${top}", threshold: "${threshold}"}
  - id: carry                      # it fell off the bottom cube: back above it
    skill: MOVETO
    when: "world.objects[top].support != bottom"
    args:
      object: "${bottom}"
      above: "${world.objects[bottom].size / 4 + 0.75 * world.objects[top].size + clearance}"
  - id: corrections                # as STACK's: the same carry above the bottom cube
    skill: FIND_HAND
    when: "world.objects[top].support != bottom"
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
      - match: {failure: perception.not_found}
        action: recover
        plan: look_higher
        args: {height: "1 in"}
        then: resume
  - id: down
    skill: PUTDOWN
    when: "world.objects[top].support != bottom"
    args: {onto: "${bottom}",
           max_travel: "${clearance + 0.5 * world.objects[top].size + 0.0254}"}
    guards: [I, III, IV]
  - id: check
    plan: stack_check
    args: {top: "${top}", bottom: "${bottom}", threshold: "${threshold}",
           offset_x: "${offset_x}", offset_y: "${offset_y}"}
