# expect line 6: ErrorResult has no attribute 'maxabs'
plan: ATTR
steps:
  - loop:
      max: 3
      until: "err.maxabs < 0.001"
      steps:
        - {skill: MEASURE_TEST, save: err}
