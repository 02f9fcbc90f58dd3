# expect line 8: unknown failure code 'tolerence' (did you mean 'tolerance'?)
plan: LIST_TYPO
steps:
  - skill: MEASURE_TEST
    on_failure:
      - match:
          failure: [perception.not_found,
                    tolerence]
        action: answer
        value: {max_abs: 0.0, dx: 0.0, dy: 0.0}
