# expect line 5: unknown plan 'no_such_plan'
plan: CALLS_NOTHING
steps:
  - skill: NOOP
  - plan: no_such_plan
