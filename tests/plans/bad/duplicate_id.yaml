# expect line 6: duplicate step id 'look'
plan: DUP
steps:
  - {id: look, skill: MEASURE_TEST}
  - skill: NOOP
    id: look
