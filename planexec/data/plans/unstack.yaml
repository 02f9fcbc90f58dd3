plan: UNSTACK
doc: >
  Take a cube off the cube it stands on and put it at a free table spot (thesis 5.3
  from a stack): PLACE does it all (the spot checked empty, rule V; GRASP on the
  cube below's top; carried, put down and corrected by visual feedback; released).
  The goals: the cube at the spot, and the cube it stood on left where it was (a grasp
  or a lift that drags it is a wrong state).
params:
  cube:      {type: object, default: A}
  below:     {type: object, default: B}
  x:         {type: length, default: "-4.5 in"}
  y:         {type: length, default: "-1.0 in"}
  threshold: {type: length, default: "0.1 in"}
goal:
  - {kind: placed, object: "${cube}", at: ["${x}", "${y}"], tolerance: "${threshold}"}
  - {kind: unmoved, object: "${below}"}
steps:
  - id: check                      # unknown cubes, a spot off the table
    skill: CHECK_TASK
    args: {object: "${cube}", x: "${x}", y: "${y}"}
  - id: place                      # the cube to the spot
    plan: place
    args: {cube: "${cube}", x: "${x}", y: "${y}", threshold: "${threshold}"}
