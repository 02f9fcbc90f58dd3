plan: GRASP
doc: >
  Grasp a cube precisely (thesis 5.2): open, move high over its centre with the
  fingers parallel to its most visible face, find the hand-mark there and centre the
  fingers over the cube, lower them, then the feedback loop: close with the touch
  sensors, find the hand-mark, measure the hand's error against the touch plane,
  and while it is not under the threshold open and correct; then grip.
goal: {kind: grasped, object: "${cube}", tolerance: "${threshold}"}
params:
  cube:      {type: object, default: A}
  threshold: {type: length, default: "0.1 in"}
  clearance: {type: length, default: "1.5 in"}   # the fingertips pass over the cube
  margin: {type: number, default: 0.7}           # the loop's aim, a share of the threshold
  centring: {type: length, default: "0.2 in"}    # fingers over the cube well enough to lower
let:  # aim inside the threshold by the measurement's uncertainty (c.t.c., arm repeatability)
  aim: "threshold * margin"        # so the TRUE error ends under it, not just the measured
steps:
  - id: open                       # (a) fingers fully opened
    skill: UNGRASP
    args: {opening: "2.4 in"}
  - id: locate                     # the cube's c.t.c. seen with the camera centred on it
    skill: LOCATE_CUBE
    args: {object: "${cube}"}
    # not a cube on a cube that stands on another (a tower's second storey): by its bottom
    # corner, on the middle cube's top, the middle cube's own top corner is found instead
    # (9 raster units off); the free top edges that located it stand
    when: >-
      world.objects[cube].support in (None, 'table')
      or world.objects[world.objects[cube].support].support == 'table'
    on_failure:                    # not found again: go on with the estimate we have
      - match: {failure: perception.not_found}
        action: recover
        plan: keep_estimate
        args: {cube: "${cube}"}
        then: resume
  - id: approach                   # (a) high over the centre, fingers parallel to the MVVF
    skill: MOVETO
    args: {object: "${cube}", above: "${clearance}"}
    guards: [I, IV, III]           # 5.1.6: c.t.c. known, supports nothing, corrections known
    on_failure:
      # rule III: find the square's corrections with the hand high over the cube, retry;
      # over the point MOVETO goes to (its h.t.c. if known, else its c.t.c., 5.1.5 a),
      # whose square the rule asks about
      - match: {failure: guard, rule: III}
        action: recover
        plan: find_corrections
        args:
          x: "${world.objects[cube].htc.x if world.objects[cube].htc_known else world.objects[cube].ctc.x}"
          y: "${world.objects[cube].htc.y if world.objects[cube].htc_known else world.objects[cube].ctc.y}"
        then: retry
      # the hand pressed on something (6.4, fig. 38 a): moving again would press again
      - match: {failure: hardware.arm_stopped.opposing_force}
        action: escalate
      # a transient stop of a planned (absolute) move: move again
      - match: {failure: hardware.arm_stopped}
        action: retry
        max: 2
        backoff: "0.5 s"
  - id: centring                  # 5.1.5 b: the hand-mark found over the cube (WM2/WM3);
    loop:                          # centre the fingers before they come down (6.4, fig. 38 a)
      until: "pre.max_abs < centring"
      max: 3
      steps:
        - id: sight
          skill: FIND_HAND
        - id: offset
          skill: HAND_OFFSET
          args: {object: "${cube}"}
          save: pre
        - id: centre
          skill: CORRECT
          args: {dx: "${-pre.dx}", dy: "${-pre.dy}"}
          when: "pre.max_abs >= centring"
          on_failure:
            - match: {failure: hardware.arm_stopped}
              action: recover
              plan: reopen_hand
              then: resume
  - id: lower                      # straight down to the grasp height, over the same point
    skill: MOVETO
    args: {object: "${cube}", here: true}
  - id: feedback                   # (b)-(e)
    loop:
      until: "err.max_abs < aim"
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
          when: "err.max_abs >= aim"
        - id: correct              # (e) the incremental move: never blindly repeated
          skill: CORRECT
          args: {dx: "${-err.dx}", dy: "${-err.dy}", dz: "${-err.dz}"}
          when: "err.max_abs >= aim"
          on_failure:
            # the hand stopped part of the way: resume the loop, which measures again
            - match: {failure: hardware.arm_stopped}
              action: recover
              plan: reopen_hand
              then: resume
  - id: grip                       # (f) WM1 before the close, WM12 + WM4 after success
    skill: GRIP
    args: {object: "${cube}"}
on_failure:
  # lowering onto the cube instead of beside it: never pressed again blindly (6.4)
  - match: {failure: hardware.arm_stopped.opposing_force, skill: MOVETO}
    action: escalate
