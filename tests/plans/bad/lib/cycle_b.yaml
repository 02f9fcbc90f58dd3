plan: CYCLE_B
steps:
  - {skill: NOOP}
  - plan: ../plan_cycle.yaml
