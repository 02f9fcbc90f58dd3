# expect line 9: in let 'held': undefined name 'world'; defined: cube, held
plan: LET_GOAL
params:
  cube: {type: object, default: A}
let:
  held: "world.held"
goal:
  kind: grasped
  object: "${held}"
steps:
  - skill: NOOP
