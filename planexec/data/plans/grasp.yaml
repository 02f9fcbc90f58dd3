plan: GRASP
doc: >
  Grasp a cube precisely (thesis 5.2): open, move over its centre with the fingers
  parallel to its most visible face, then the feedback loop: close with the touch
  sensors, find the hand-mark, measure the hand's error against the touch plane,
  and while it is not under the threshold open and correct; then grip.
params:
  cube:      {type: object, default: A}
  threshold: {type: length, default: "0.1 in"}
steps:
  - id: open                       # (a) fingers fully opened
    skill: UNGRASP
    args: {opening: "2.4 in"}
  - id: approach                   # (a) over the centre, fingers parallel to the MVVF
    skill: MOVETO
    args: {object: "${cube}"}
    guards: [I, IV, III]           # 5.1.6: c.t.c. known, supports nothing, corrections known
    on_failure:
      # rule III: find the square's corrections with the hand high over the cube, retry
      - match: {failure: guard, rule: III}
        action: recover
        plan: find_corrections
        args:
          x: "${world.objects[cube].ctc.x}"
          y: "${world.objects[cube].ctc.y}"
        then: retry
      # a transient stop of a planned (absolute) move: move again
      - match: {failure: hardware.arm_stopped}
        action: retry
        max: 2
        backoff: "0.5 s"
  - id: feedback                   # (b)-(e)
    loop:
      until: "err.max_abs < threshold"
      max: 6
      steps:
        - id: touch                # (b) close with the touch sensors enabled
          skill: CLOSE_TOUCH
        - id: look                 # (d) the hand-mark's two lower corners
          skill: FIND_HAND
        - id: measure              # (c)-(e) corners on the touch plane -> the hand's error
          skill: GRASP_ERROR
          args: {object: "${cube}"}
          save: err
        - id: reopen               # (e) open before correcting
          skill: UNGRASP
          args: {opening: "2.4 in"}
          when: "err.max_abs >= threshold"
        - id: correct              # (e) the incremental move: never blindly repeated
          skill: CORRECT
          args: {dx: "${-err.dx}", dy: "${-err.dy}", dz: "${-err.dz}"}
          when: "err.max_abs >= threshold"
          on_failure:
            # the hand stopped part of the way: resume the loop, which measures again
            - match: {failure: hardware.arm_stopped}
              action: recover
              plan: reopen_hand
              then: resume
  - id: grip                       # (f) WM1 before the close, WM12 + WM4 after success
    skill: GRIP
    args: {object: "${cube}"}
