plan: FIND_CORRECTIONS
doc: >
  Rule III's recovery (5.1.6, 5.1.5 b): put the open hand high over a table point,
  its hand-mark turned to the camera, and find it (FIND_HAND), so the image
  corrections of that 4-inch square (WM2/WM3) become known. High enough that the
  corner-finder does not take a cube's corner for the hand-mark.
params:
  x: {type: length}
  y: {type: length}
  height: {type: length, default: "4 in"}
steps:
  - id: open
    skill: UNGRASP
    args: {opening: "2.4 in"}
  - id: over
    skill: MOVETO
    args: {x: "${x}", y: "${y}", z: "${height}", face_camera: true}
    on_failure:                    # handled here, not by the caller's routes
      - match: {failure: hardware.arm_stopped.opposing_force}
        action: escalate
      - match: {failure: hardware.arm_stopped}
        action: retry
        max: 2
        backoff: "0.5 s"
  - id: look
    skill: FIND_HAND
    on_failure:
      # STACK's routes for the same failure: a corner lost once (noise) is looked for
      # again; still not found (another corner taken for the mark's, unstack seed 32:
      # two corners 7 raster units apart where the mark's are 25): look 1 in higher
      - match: {failure: perception.not_found}
        action: retry
        max: 1
      - match: {failure: perception.not_found}
        action: recover
        plan: look_higher
        args: {height: "1 in"}
        then: resume
