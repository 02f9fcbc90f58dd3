# expect line 4: plan cycle: plan_cycle.yaml -> cycle_b.yaml -> plan_cycle.yaml
plan: CYCLE_A
steps:
  - plan: ./lib/cycle_b.yaml
