# expect line 8: repeating 'ab' 1000000000 times
plan: REPEAT
params:
  n: {type: int, default: 3}
steps:
  - skill: MEASURE_TEST
    save: err
  - loop: {until: "len('ab' * 10**9) > n", max: 3, steps: [{skill: NOOP}]}
