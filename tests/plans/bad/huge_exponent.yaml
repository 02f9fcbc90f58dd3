# expect line 5: '4000000**4000000 > 1' would be too costly to evaluate
plan: POWER
steps:
  - skill: NOOP
    when: "4000000**4000000 > 1"
