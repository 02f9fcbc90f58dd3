plan: TOWER4
doc: >
  Build a tower of four cubes: a tower of three (TOWER: the second cube on the bottom
  one, the third on the second), then STACK the top cube on the third, where it now
  stands two storeys up (thesis 5.4, three times). Each STACK checks its own storey
  with the hand out of the way, so the next starts from a checked tower. The goals: every
  storey at the offsets, judged at the end (the lower storeys must still hold when the
  top one is done).
params:
  bottom:    {type: object, default: B}
  second:    {type: object, default: A}
  third:     {type: object, default: C}
  top:       {type: object, default: D}
  threshold: {type: length, default: "0.1 in"}
  offset_x:  {type: length, default: "0.125 in"}   # inward from the lower cube's MVVF
  offset_y:  {type: length, default: "0.125 in"}   # inward from the lower cube's SVVF
goal:
  - {kind: stacked, object: "${second}", "on": "${bottom}",
     offset: ["${offset_x}", "${offset_y}"], tolerance: "${threshold}"}
  - {kind: stacked, object: "${third}", "on": "${second}",
     offset: ["${offset_x}", "${offset_y}"], tolerance: "${threshold}"}
  - {kind: stacked, object: "${top}", "on": "${third}",
     offset: ["${offset_x}", "${offset_y}"], tolerance: "${threshold}"}
steps:
  - id: lower                      # the tower of three it stands on
    plan: tower
    args: {bottom: "${bottom}", middle: "${second}", top: "${third}",
           threshold: "${threshold}", offset_x: "${offset_x}", offset_y: "${offset_y}"}
  - id: upper                      # the top cube on the third, where it stands now
    plan: stack
    args: {top: "${top}", bottom: "${third}", threshold: "${threshold}",
           offset_x: "${offset_x}", offset_y: "${offset_y}",
           focus_check: false, focus_recheck: false}  # as TOWER's (envelope item 17)
