# expect line 6: let name 'threshold' is already a parameter; give the expression a name of its own
plan: LET_SHADOW
params:
  threshold: {type: length, default: "0.1 in"}
let:
  threshold: "0.5 * 0.0254"
steps:
  - skill: NOOP
