# expect line 9: undefined name 'threshhold' (did you mean 'threshold'?)
plan: UNDEFINED
params:
  threshold: {type: length, default: "0.1 in"}
steps:
  - id: correct
    loop:
      max: 5
      until: "err.max_abs < threshhold"
      steps:
        - skill: MEASURE_TEST
          save: err
