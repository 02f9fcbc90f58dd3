# expect line 8: a retry route of the plan could repeat MOVE_INCREMENTAL_TEST
plan: BLIND_RETRY_PLAN
steps:
  - {skill: NOOP}
  - {plan: ./lib/moves.yaml}
on_failure:
  - match: {failure: hardware}
    action: retry
