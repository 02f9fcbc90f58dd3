plan: TOWER
doc: >
  Build a tower of three cubes: STACK the middle cube on the bottom cube, then STACK
  the top cube on the middle one, where it now stands (thesis 5.4, twice). Each STACK
  checks its own stack with the hand out of the way, so the second starts from a
  checked first storey; its bottom cube is located on its support, at its height. The
  goals: the middle cube on the bottom one and the top cube on the middle one, both
  at the offsets, judged at the end (the first storey must still hold when the second
  is done).
params:
  bottom:    {type: object, default: B}
  middle:    {type: object, default: A}
  top:       {type: object, default: C}
  threshold: {type: length, default: "0.1 in"}
  offset_x:  {type: length, default: "0.125 in"}   # inward from the lower cube's MVVF
  offset_y:  {type: length, default: "0.125 in"}   # inward from the lower cube's SVVF
  focus_check: {type: bool, default: false}  # STACK's focus checks: not cheap here (envelope item 17)
goal:
  - {kind: stacked, object: "${middle}", "on": "${bottom}",
     offset: ["${offset_x}", "${offset_y}"], tolerance: "${threshold}"}
  - {kind: stacked, object: "${top}", "on": "${middle}",
     offset: ["${offset_x}", "${offset_y}"], tolerance: "${threshold}"}
steps:
  - id: check                      # unknown cubes, or a storey that would not stand
    skill: CHECK_TASK
    args: {object: "${middle}", onto: "${bottom}", offset: "${[offset_x, offset_y]}"}
  - id: first                      # the middle cube on the bottom one
    plan: stack
    args: {top: "${middle}", bottom: "${bottom}", threshold: "${threshold}",
           offset_x: "${offset_x}", offset_y: "${offset_y}", focus_check: "${focus_check}",
           focus_recheck: "${focus_check}"}
  # the second's start check is the first's last: the first STACK checked the focus at the
  # park just before its final check, and the hand waits there still
  - id: second                     # the top cube on the middle one, where it stands now
    plan: stack
    args: {top: "${top}", bottom: "${middle}", threshold: "${threshold}",
           offset_x: "${offset_x}", offset_y: "${offset_y}", focus_check: false,
           focus_recheck: "${focus_check}"}
