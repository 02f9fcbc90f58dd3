plan: INSERT
doc: >
  Insert a cube into the square hole of a holed object (thesis 5.4, last part): the
  stacking task with the cube centred over the hole. After each PUTDOWN check how far
  the cube was lowered: past half the hole's depth it is in the hole and is released;
  otherwise it rests on the rim, so its corner is measured against the centred place
  (support hypothesis: the object's top), and it is LIFTed, corrected and put down
  again. The grip stays firm throughout, so the cube does not turn over the hole.
params:
  top:       {type: object, default: A}
  into:      {type: object, default: C}
  depth:     {type: length, default: "0.6 in"}    # the hole's depth (the prototype)
  threshold: {type: length, default: "0.1 in"}
  clearance: {type: length, default: "0.5 in"}
  margin:    {type: length, default: "0.045 in"}
goal: {kind: inserted, object: "${top}", into: "${into}", tolerance: "${threshold}"}
steps:
  - id: check                      # unknown objects, or a cube that would not fit in it
    skill: CHECK_TASK
    args: {object: "${top}", onto: "${into}", centred: true}
  - id: grasp
    plan: grasp
    args: {cube: "${top}", threshold: "${threshold}"}
  - id: block_edges                # the holed object's top edges: its c.t.c. (5.4 b)
    skill: LOCATE_TOP_EDGES
    args: {object: "${into}"}
    guards: [I, IV]
    on_failure:
      # an edge not found (a lost window, noise): look again, it only looks
      - match: {failure: perception.not_found}
        action: retry
        max: 2
  - id: carry                      # just above it, hand-mark parallel to its MVVF
    skill: MOVETO
    args:
      object: "${into}"
      above: "${world.objects[into].size / 4 + 0.75 * world.objects[top].size + clearance}"
    on_failure:
      - match: {failure: hardware.grip_slipped}
        action: recover
        plan: regrasp_dropped
        args: {cube: "${top}", threshold: "${threshold}"}
        then: retry
      # a cube that slipped late lands on the block: the set-down presses on it
      - match: {failure: hardware.arm_stopped.opposing_force, attempt: {max: 1}}
        action: recover
        plan: regrasp_dropped
        args: {cube: "${top}", threshold: "${threshold}"}
        then: retry
  - id: corrections                # the hand-mark over it (rule III)
    skill: FIND_HAND
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
  - id: down
    skill: PUTDOWN
    args: {onto: "${into}", max_travel: "${clearance + depth + 0.5 * world.objects[top].size}",
           hole_depth: "${depth}"}
    guards: [I, III, IV]
  - id: lowered                    # in the hole already?
    skill: LOWERED
    args: {object: "${top}", into: "${into}", depth: "${depth}"}
    save: low
  - id: feedback
    loop:
      until: "low.inside"
      max: 6
      steps:
        - id: look
          skill: FIND_HAND
          when: "not low.inside"
        - id: measure              # on the rim: the corner against the centred place
          skill: PLACE_ERROR
          args:
            object: "${top}"
            onto: "${into}"
            offset: "${[(world.objects[into].size - world.objects[top].size) / 2] * 2}"
            threshold: "${threshold - margin}"
          save: err
          on_failure:
            # the corner-finder missed the corner: look again (it only looks)
            - match: {failure: perception.not_found}
              action: retry
              max: 2
          when: "not low.inside"
        - id: lift
          skill: LIFT
          when: "not low.inside"
        - id: correct
          skill: CORRECT
          args: {dx: "${-err.dx}", dy: "${-err.dy}"}
          when: "not low.inside"
          on_failure:
            # stopped part of the way (5.1.6): put it down and measure again
            - match: {failure: hardware.arm_stopped}
              action: answer
        - id: redown
          skill: PUTDOWN
          args: {onto: "${into}", max_travel: "${depth + 0.5 * world.objects[top].size}",
                 hole_depth: "${depth}"}
          when: "not low.inside"
        - id: relowered
          skill: LOWERED
          args: {object: "${top}", into: "${into}", depth: "${depth}"}
          save: low
          when: "not low.inside"
  - id: release                    # rule II: in the hole it is stable, its c.t.c. known
    skill: UNGRASP
    args: {opening: "2.4 in"}
  - id: clear
    skill: LIFT
    args: {height: "2 in"}
