# expect line 5: Input should be a valid integer
plan: MAX_WORD
steps:
  - loop:
      max: five
      until: "attempt > 1"
      steps: [{skill: NOOP}]
