# expect line 6: an empty failure list matches nothing: name at least one failure code
plan: EMPTY_LIST
steps:
  - skill: MEASURE_TEST
    on_failure:
      - match: {failure: []}
        action: answer
        value: {max_abs: 0.0, dx: 0.0, dy: 0.0}
