plan: STACK_CHECK
doc: >
  The top cube held on the bottom cube, just put down (5.4 e-f): the visual check that
  marks it stable (rule II). Locate the bottom cube again (6.4: it may have been
  bumped), find the hand-mark, measure the top cube's near bottom corner against the
  required corner (PLACE_ERROR), and while it is out of the threshold LIFT, CORRECT and
  PUTDOWN again. A corner never found, or a loop run out, asks the hand whether the cube
  stands (STAND_CHECK) instead. The caller releases it and checks the stack with the hand
  away (STACK_ERROR). Used by RESTACK and RESEAT.
params:
  top:       {type: object}
  bottom:    {type: object}
  threshold: {type: length, default: "0.1 in"}
  offset_x:  {type: length, default: "0.125 in"}
  offset_y:  {type: length, default: "0.125 in"}
steps:
  - id: check
    loop:
      until: "err.max_abs < threshold"
      max: 3
      steps:
        - id: recheck
          skill: LOCATE_CUBE
          args: {object: "${bottom}"}
          # a bottom cube on another cube (a tower's second storey) is not located by its
          # bottom corner: that corner stands on the lower cube's top, whose own corner is
          # found instead (0.17-0.22 in off); its free top edges, located before the top
          # cube hid them, stand
          when: "world.objects[bottom].support == 'table'"
        - id: look
          skill: FIND_HAND
        - id: measure
          skill: PLACE_ERROR
          args: {object: "${top}", onto: "${bottom}", offset: "${[offset_x, offset_y]}",
                 threshold: "${threshold}"}
          save: err
          on_failure:
            - match: {failure: perception.not_found}
              action: retry
              max: 2
        - id: relift
          skill: LIFT
          when: "err.max_abs >= threshold"
        - id: recorrect            # the incremental move: never blindly repeated
          skill: CORRECT
          args: {dx: "${-err.dx}", dy: "${-err.dy}"}
          when: "err.max_abs >= threshold"
          on_failure:
            # stopped part of the way (5.1.6): put it down and measure again
            - match: {failure: hardware.arm_stopped}
              action: answer
        - id: redown
          skill: PUTDOWN
          args: {onto: "${bottom}"}
          when: "err.max_abs >= threshold"
    on_failure:                    # no corner, or the loop ran out: does it stand?
      - match: {failure: [perception.not_found, tolerance]}
        action: recover
        plan: stand_check
        args: {top: "${top}", bottom: "${bottom}"}
        then: resume
