# expect line 6: a budget failure is never routed
plan: FOREVER
steps:
  - skill: NOOP
on_failure:
  - match: {failure: budget}
    action: abort
