# expect line 7: the answer is not a valid ErrorResult of MEASURE_TEST: dy: Field required
plan: BAD_ANSWER
steps:
  - skill: MEASURE_TEST
    on_failure:
      - {match: {failure: perception.not_found}, action: answer,
         value: {dx: 0.0, max_abs: 0.0}}
