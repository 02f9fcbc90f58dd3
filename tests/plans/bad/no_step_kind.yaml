# expect line 5: a step needs one of the keys 'skill' (call a skill), 'plan' (call a plan) or 'loop'
plan: NO_KIND
steps:
  - skill: NOOP
  - skil: NOOP
