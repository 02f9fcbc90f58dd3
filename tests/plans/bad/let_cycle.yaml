# expect line 6: let 'aim' refers to itself (aim -> low -> aim)
plan: LET_CYCLE
params:
  threshold: {type: length, default: "0.1 in"}
let:
  aim: "min(threshold, low * 2)"
  low: "aim / 2"
steps:
  - skill: NOOP
