# expect line 6: a recover route needs `plan:`
plan: NO_RECOVERY_PLAN
steps:
  - skill: NOOP
on_failure:
  - match: {failure: guard}
    action: recover
