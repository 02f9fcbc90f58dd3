# expect line 7: the answer is not a valid LookResult of PLT_LOOK: max_abs: Field required
plan: BAD_ANSWER
steps:
  - skill: PLT_LOOK
    on_failure:
      - {match: {failure: perception.not_found}, action: answer,
         value: {found: false}}
