# expect line 6: a loop needs 'max'
plan: UNBOUNDED
params:
  threshold: {type: length, default: "0.1 in"}
steps:
  - loop:
      until: "err.max_abs < threshold"
      steps:
        - {skill: MEASURE_TEST, save: err}
