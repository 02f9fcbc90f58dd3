plan: STACK
doc: >
  Stack the top cube on the bottom cube with visual feedback (thesis 5.4): GRASP the
  top cube, locate the bottom cube's top edges (its c.t.c. and the required corner),
  MOVE the top cube TO just above it with the hand-mark parallel to its MVVF, find the
  hand-mark there (rule III), PUTDOWN, then the feedback loop: locate the bottom cube
  again (6.4: it may have been bumped), find the hand-mark, measure the top cube's
  near bottom corner against the required corner, and while the error is not under
  the threshold LIFT, correct and PUTDOWN again. The visual check marks the top cube
  stable (rule II), so it is released; then, with the hand out of the way, the top
  cube's top edges are located once more and the stack is checked (STACK_ERROR): a
  stack the loop misjudged is grasped again, corrected by that free-edge error and
  checked again (RESTACK, at most twice), else it ends as a known failure. Where the
  loop cannot measure the held cube's corner, STAND_CHECK asks the hand whether the
  cube stands (rule II) so the free-edge check can judge it.
params:
  top:       {type: object, default: A}
  bottom:    {type: object, default: B}
  threshold: {type: length, default: "0.1 in"}
  offset_x:  {type: length, default: "0.125 in"}   # inward from the bottom cube's MVVF
  offset_y:  {type: length, default: "0.125 in"}   # inward from the bottom cube's SVVF
  clearance: {type: length, default: "0.5 in"}
  margin:    {type: length, default: "0.045 in"}  # the corner's uncertainty + arm repeatability
  sight_error: {type: length, default: "0.035 in"} # the final check's own along the line of sight, the tilt's share apart
  coarse:    {type: length, default: "0.4 in"}    # the hand-mark shows it this far off: put over
  park_x:    {type: length, default: "0 in"}      # where the hand waits: the arm's rest
  park_y:    {type: length, default: "14 in"}
  park_z:    {type: length, default: "8 in"}
  focus_check: {type: bool, default: true}    # FOCUS_CHECK at the park before the first look
  focus_recheck: {type: bool, default: true}  # and again before the final check (a drift since)
let:
  # the loop stops half the margin inside the threshold (a whole margin: 3 of 100 ran out)
  aim: "threshold - margin / 2"
  offset: "[offset_x, offset_y]"  # the required corner, inward from B's MVVF and SVVF
goal: {kind: stacked, object: "${top}", on: "${bottom}", offset: ["${offset_x}", "${offset_y}"],
       tolerance: "${threshold}"}
steps:
  - id: check                      # unknown cubes or an offset it would not stand at
    skill: CHECK_TASK
    args: {object: "${top}", onto: "${bottom}", offset: "${offset}"}
  # the focus pot's offset, before the first look: a drifted one defocuses every view and
  # errs its magnification alike, so the shift, the loop and the final check would err
  # together; one auto-focus on the hand-mark at the park refits it (docs/envelope.md 17)
  - id: focus
    skill: FOCUS_CHECK
    args: &focus_check {x: "${park_x}", y: "${park_y}", z: "${park_z}"}
    when: "focus_check"
    on_failure:
      - match: {failure: [perception.not_found, perception.focus]}
        action: answer
        value: &unchecked {predicted: 0, focused: 0, disagreement: 0, bound: 0, drifted: false,
                           updated: false, focus_offset: 0, old_focus_offset: 0}
        message: "the hand-mark not focused: the focus pot constants stand"
  # the run's height shift from the bottom cube while the hand is away: once the top cube
  # is held, the hand and it stand in front of the bottom cube in the camera's view and
  # bias the ends of its vertical edge (docs/envelope.md item 12)
  - id: before                     # a fresh c.t.c. to predict its vertical edge from
    skill: LOCATE_TOP_EDGES
    args: {object: "${bottom}"}
    when: "world.objects[bottom].support == 'table'"
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
      - match: {failure: perception.not_found}
        action: answer
        value: {x: 0, y: 0, z: 0, corner_x: 0, corner_y: 0, moved: 0}
        message: "not found with the hand away: the top-edge measurements after the grasp give the height shift, as before"
  - id: shift                      # its near vertical edge's two ends, three looks
    skill: HEIGHT_SHIFT
    args: {object: "${bottom}"}
    when: "world.objects[bottom].support == 'table'"
    save: hs
    on_failure:
      - match: {failure: [perception.not_found, guard]}
        action: answer
        value: {}
        message: "no vertical edge measured: the top-edge measurements after the grasp give the height shift, as before"
  # not measured on the bottom cube's edge (an end not found, looks that stray): measure
  # it on the top cube's, where it stands on the table before the grasp (the run's one
  # shift serves every view, docs/envelope.md item 15)
  - id: top_before
    skill: LOCATE_TOP_EDGES
    args: {object: "${top}"}
    when: &top_shift >-
      world.objects[bottom].support == 'table' and world.objects[top].support == 'table'
      and not hs.learnt and top not in hs.crowded_by
    on_failure:
      - match: {failure: perception.not_found}
        action: answer
        value: {x: 0, y: 0, z: 0, corner_x: 0, corner_y: 0, moved: 0}
        message: "not found: GRASP locates it"
  - id: top_shift
    skill: HEIGHT_SHIFT
    args: {object: "${top}"}
    when: *top_shift
    on_failure:
      - match: {failure: [perception.not_found, guard]}
        action: answer
        value: {}
        message: "no vertical edge measured: the top-edge shift stands, and the final check allows for its error"
  - id: grasp                      # (a)
    plan: grasp
    args: {cube: "${top}", threshold: "${threshold}"}
  - id: shift_parked               # the top cube stood by the edge: measure with it away
    plan: shift_parked
    args: {cube: "${bottom}", park_x: "${park_x}", park_y: "${park_y}", park_z: "${park_z}"}
    when: "world.objects[bottom].support == 'table' and top in hs.crowded_by"
    on_failure:
      # the cube slipped out on the way to the park: find it, grasp it again and go on
      # (the top-edge shift stands, and the final check allows for its error)
      - match: {failure: hardware.grip_slipped}
        action: recover
        plan: regrasp_dropped
        args: {cube: "${top}", threshold: "${threshold}"}
        then: resume
      - match: {failure: [perception.not_found, guard]}
        action: answer
        value: {}
        message: "no vertical edge measured: the top-edge measurements give the height shift, and the final check allows for their error"
  - id: bottom_edges               # (b) the TFBC's edges: the bottom cube's c.t.c.
    skill: LOCATE_TOP_EDGES
    args: {object: "${bottom}"}
    guards: [I, IV]
    on_failure:
      # an edge not found (a lost window, noise): look again, it only looks
      - match: {failure: perception.not_found}
        action: retry
        max: 2
      # still not found: the arm over it hides it; look again with the hand parked
      - match: {failure: perception.not_found}
        action: recover
        plan: relocate
        args: {cube: "${bottom}", park_x: "${park_x}", park_y: "${park_y}",
               park_z: "${park_z}"}
        then: resume
  - id: carry                      # (c) just above, hand-mark parallel to its MVVF
    skill: MOVETO
    args:
      object: "${bottom}"
      above: "${world.objects[bottom].size / 4 + 0.75 * world.objects[top].size + clearance}"
    on_failure:
      # the cube slipped out on the way: find it, grasp it again, carry again
      - match: {failure: hardware.grip_slipped}
        action: recover
        plan: regrasp_dropped
        args: {cube: "${top}", threshold: "${threshold}"}
        then: retry
      # a cube that slipped late lands on the bottom cube: the set-down presses on it
      - match: {failure: hardware.arm_stopped.opposing_force, attempt: {max: 1}}
        action: recover
        plan: regrasp_dropped
        args: {cube: "${top}", threshold: "${threshold}"}
        then: retry
  - id: corrections                # 5.1.5 b: the hand-mark over the bottom cube (rule III)
    skill: FIND_HAND
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
      # still not found (3 of 200 stacks: its corners among B's edges): look 1 in higher
      - match: {failure: perception.not_found}
        action: recover
        plan: look_higher
        args: {height: "1 in"}
        then: resume
  - id: down                       # (d) PUTDOWN on the bottom cube (1 in more: see above)
    skill: PUTDOWN
    args: {onto: "${bottom}",
           max_travel: "${clearance + 0.5 * world.objects[top].size + 0.0254}"}
    guards: [I, III, IV]
  - id: feedback                   # (e)-(f)
    loop:
      # the held cube's corner is half hidden: the check after the release (`final`, free
      # top edges) is the judge, and a misjudged stack is re-stacked there
      until: "err.max_abs < aim"
      max: 6
      steps:
        - id: recheck              # 6.4: locate the bottom cube again after placing on it
          skill: LOCATE_CUBE
          args: {object: "${bottom}"}
          # a bottom cube on another cube (a tower's second storey) is not located by its
          # bottom corner: that corner stands on the lower cube's top, whose own corner is
          # found instead (0.17-0.22 in off); its free top edges, located before the top
          # cube hid them, stand
          when: "world.objects[bottom].support == 'table'"
        - id: look                 # (e) the hand-mark: the prediction's image correction
          skill: FIND_HAND
        - id: measure              # (e)-(f) the BFTC corner against the required corner
          skill: PLACE_ERROR
          args: {object: "${top}", onto: "${bottom}", offset: "${offset}",
                 threshold: "${aim}"}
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
          args: {onto: "${bottom}"}
          when: "err.max_abs >= aim"
    on_failure:
      # the cube slipped out of the hand (LIFT felt it go, or PUTDOWN met no support):
      # find it, grasp it again, put it back and check it, then release it
      - match: {failure: hardware.grip_slipped}
        action: recover
        plan: reseat
        args: &reseat {top: "${top}", bottom: "${bottom}", threshold: "${threshold}",
                       offset_x: "${offset_x}", offset_y: "${offset_y}",
                       clearance: "${clearance}"}
        then: resume
      - match: {failure: hardware.grip_failed, skill: PUTDOWN}
        action: recover
        plan: reseat
        args: *reseat
        then: resume
      # no corner of the held cube found: the hand-mark still tells where it is (5.1.3);
      # one put down grossly off (hanging over the bottom cube's edge, where the corner-
      # finder finds no corner) is still held: lift it, move it over and put it down
      # again, then the hand says whether it stands (docs/envelope.md item 18)
      - match: {failure: perception.not_found, skill: PLACE_ERROR}
        action: recover
        plan: put_over
        max: 1
        args: {top: "${top}", bottom: "${bottom}", offset_x: "${offset_x}",
               offset_y: "${offset_y}", coarse: "${coarse}"}
        then: resume
      # the hand says it may not stand (its centre under 0.3 in inside the top face): it
      # is still held, so move it over by the hand-mark whatever the error
      - match: {failure: tolerance, skill: STANDS}
        action: recover
        plan: put_over
        max: 1
        args: {top: "${top}", bottom: "${bottom}", offset_x: "${offset_x}",
               offset_y: "${offset_y}", coarse: "0 in"}
        then: resume
      # the corner not found, or the loop ran out: the hand says whether it stands (rule
      # II); the check with the hand away judges the stack
      - match: {failure: [perception.not_found, tolerance]}
        action: recover
        plan: stand_check
        args: {top: "${top}", bottom: "${bottom}"}
        then: resume
  - id: release                    # rule II: stable (the visual check) and c.t.c. known
    skill: UNGRASP
    args: {opening: "2.4 in"}
  - id: clear
    skill: LIFT
    args: {height: "2 in"}
  - id: away                       # the hand out of the camera's way
    skill: MOVETO
    args: {x: "${park_x}", y: "${park_y}", z: "${park_z}"}
  - id: focus_again                # a drift since the first check (the hand is parked now)
    skill: FOCUS_CHECK
    args: *focus_check
    when: "focus_recheck"
    on_failure:
      - match: {failure: [perception.not_found, perception.focus]}
        action: answer
        value: *unchecked
        message: "the hand-mark not focused: the focus pot constants stand"
  - id: verify                     # the top cube's top edges, no finger hiding them now
    skill: LOCATE_TOP_EDGES
    args: {object: "${top}"}
    on_failure:
      # an edge not found (a lost window, noise): look again, it only looks
      - match: {failure: perception.not_found}
        action: retry
        max: 1
      # still not: the faces saturate in a bright light, or the yaw is off: look again
      - match: {failure: perception.not_found}
        action: recover
        plan: look_again
        args: {cube: "${top}"}
        then: resume
  # the stack as it stands, from the free top edges: a misjudged one is re-stacked, else
  # it fails knowingly; 3/4 of the margin inside (no (e), fewest failures of 200 stacks)
  - id: final
    skill: STACK_ERROR
    args: {object: "${top}", onto: "${bottom}", offset: "${offset}",
           threshold: "${threshold - 0.75 * margin}", sight_margin: "${0.75 * margin}",
           sight_error: "${sight_error}"}
    save: final
    on_failure:
      # a corner's edges not found in this view (noise, a lost window): look again, it
      # only looks; still not found, the stack is not checked: a known failure
      - match: {failure: perception.not_found}
        action: retry
        max: 2
      # misjudged: the free top edges are the better measurement; grasp the top cube
      # again, correct by them and check again (bounded)
      - match: {failure: tolerance}
        action: recover
        plan: restack
        max: 3
        args: {top: "${top}", bottom: "${bottom}", threshold: "${threshold}",
               margin: "${margin}", offset_x: "${offset_x}", offset_y: "${offset_y}",
               park_x: "${park_x}", park_y: "${park_y}", park_z: "${park_z}"}
        then: retry
