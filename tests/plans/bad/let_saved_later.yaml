# expect line 7: in let 'far': undefined name 'err'; defined: attempt, far, world; 'err' is saved by a later step
plan: LET_ORDER
let:
  far: "err.max_abs > 0.01"
steps:
  - skill: NOOP
    when: "far"
  - {skill: MEASURE_TEST, save: err}
