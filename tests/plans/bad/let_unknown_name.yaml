# expect line 7: let 'aim': undefined name 'margni' (did you mean 'margin'?)
plan: LET_NAME
params:
  threshold: {type: length, default: "0.1 in"}
  margin:    {type: length, default: "0.045 in"}
let:
  aim: "threshold - margni / 2"
steps:
  - {skill: MEASURE_TEST, save: err, when: "attempt < 2"}
