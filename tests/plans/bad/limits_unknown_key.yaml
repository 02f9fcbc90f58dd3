# expect line 4: unknown key 'max_step' in limits (did you mean 'max_steps'?)
plan: LIMITED
limits:
  max_step: 100
steps:
  - skill: NOOP
