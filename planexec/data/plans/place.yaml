plan: PLACE
doc: >
  Place a cube precisely at a table point (thesis 5.3): check that the place is
  empty (rule V), GRASP the cube, MOVE it TO above the place, find the hand-mark
  there (the square's image corrections, 5.1.5 b, rule III), PUTDOWN, then the
  feedback loop: find the hand-mark, measure the cube's bottom corner against the
  place with the support hypothesis, and while the error is not under the
  threshold LIFT, correct and PUTDOWN again. Then release (rule II) and lift the
  hand clear.
params:
  cube:      {type: object, default: A}
  x:         {type: length, default: "-4.5 in"}
  y:         {type: length, default: "-1.0 in"}
  threshold: {type: length, default: "0.1 in"}
  clearance: {type: length, default: "0.5 in"}
  margin:    {type: length, default: "0.03 in"}   # the measurement's uncertainty (see aim)
let:
  # the feedback loop stops `margin` inside the threshold: the corner measurement is good
  # to about 0.02 in and every correcting move adds the arm's repeatability (0.03-0.05
  # in), so a measured 0.099 in may truly be over 0.1 in
  aim: "threshold - margin"
goal: {kind: placed, object: "${cube}", at: ["${x}", "${y}"], tolerance: "${threshold}"}
steps:
  - id: task                       # an unknown cube or a place off the table: refused
    skill: CHECK_TASK
    args: {object: "${cube}", x: "${x}", y: "${y}"}
  - id: check                      # the place is empty (rule V, 5.1.6)
    skill: CHECK_EMPTY
    args: {x: "${x}", y: "${y}", size: "${world.objects[cube].size}", ignore: "${cube}"}
    guards: [V]
    on_failure:
      - match: {failure: perception.not_found}
        action: answer             # the corner-finder found nothing: the place is empty
        value: {empty: true}
  - id: grasp                      # (a) GRASP, with visual feedback (5.2)
    plan: grasp
    args: {cube: "${cube}", threshold: "${threshold}"}
  - id: carry                      # (a) MOVETO above the place
    skill: MOVETO
    args:
      x: "${x}"
      y: "${y}"
      z: "${0.75 * world.objects[cube].size + clearance}"
    on_failure:
      # the cube slipped out on the way: find it, grasp it again, carry again
      - match: {failure: hardware.grip_slipped}
        action: recover
        plan: regrasp_dropped
        args: {cube: "${cube}", threshold: "${threshold}"}
        then: retry
      # a cube that slipped late lands under the set-down: the hand presses on it
      - match: {failure: hardware.arm_stopped.opposing_force, attempt: {max: 1}}
        action: recover
        plan: regrasp_dropped
        args: {cube: "${cube}", threshold: "${threshold}"}
        then: retry
  - id: corrections                # 5.1.5 b: the hand-mark over the place (rule III)
    skill: FIND_HAND
    on_failure:
      # as STACK's: a corner lost once (noise) is looked for again
      - match: {failure: perception.not_found}
        action: retry
        max: 1
      # still not found (a place near the camera: the mark turned away from the camera
      # there with the grasp yaw, or its lower corners among the held cube's edges seen
      # steeply): turn the fingers parallel to the cube's MVVF there and look, then 1 in
      # higher; PUTDOWN comes down the more
      - match: {failure: perception.not_found}
        action: recover
        plan: look_facing
        args: {x: "${x}", y: "${y}", z: "${0.75 * world.objects[cube].size + clearance}"}
        then: resume
  - id: down                       # (b) PUTDOWN on the table (1 in more: see above)
    skill: PUTDOWN
    args: {onto: table,
           max_travel: "${clearance + 0.5 * world.objects[cube].size + 0.0254}"}
    guards: [III, V]
  - id: feedback                   # (c)-(f)
    loop:
      until: "err.max_abs < aim"
      max: 6
      steps:
        - id: look                 # (c) the hand-mark: the prediction's image correction
          skill: FIND_HAND
          on_failure:
            # not found with the cube set down (seen steeply near the camera): find it
            # 1 in higher and set the cube down again
            - match: {failure: perception.not_found}
              action: recover
              plan: look_above
              args: {onto: table}
              then: resume
        - id: measure              # (d)-(f) the bottom corner on the table plane
          skill: PLACE_ERROR
          args: {object: "${cube}", x: "${x}", y: "${y}", threshold: "${aim}"}
          save: err
          on_failure:
            # the corner-finder missed the corner: look again (it only looks)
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
            # stopped part of the way (5.1.6): put it down and measure again
            - match: {failure: hardware.arm_stopped}
              action: answer
        - id: redown
          skill: PUTDOWN
          args: {onto: table}
          when: "err.max_abs >= aim"
    on_failure:
      # the cube slipped out of the hand (LIFT felt it go, or PUTDOWN met no support):
      # find it, grasp it again, put it back at the place and measure; then release it
      - match: {failure: hardware.grip_slipped}
        action: recover
        plan: replace
        args: &replace {cube: "${cube}", x: "${x}", y: "${y}", threshold: "${threshold}",
                        clearance: "${clearance}", margin: "${margin}"}
        then: resume
      - match: {failure: hardware.grip_failed, skill: PUTDOWN}
        action: recover
        plan: replace
        args: *replace
        then: resume
      # the held cube's corner not found after the PUTDOWN, or the loop ran out (as
      # STACK's route): judge the cube set down with the hand away, correct it from there
      - match: {failure: [perception.not_found, tolerance]}
        action: recover
        plan: place_again
        args: {cube: "${cube}", x: "${x}", y: "${y}", threshold: "${threshold}",
               margin: "${margin}"}
        then: resume
  - id: release                    # rule II: only a stable cube is released; the open
    plan: place_release            # hand lifted clear of it (PLACE_AGAIN did both already)
    when: "world.held == cube"
