# expect line 8: a retry route of the plan could repeat PLT_MOVE_BY
plan: BLIND_RETRY_PLAN
steps:
  - {skill: PLT_NOOP}
  - {plan: ./lib/moves.yaml}
on_failure:
  - match: {failure: hardware}
    action: retry
