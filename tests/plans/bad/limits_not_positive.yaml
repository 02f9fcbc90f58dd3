# expect line 4: limits.max_sim_time: Input should be greater than 0
plan: LIMITED
limits:
  max_sim_time: 0 s
steps:
  - skill: NOOP
