plan: CYCLE_B
steps:
  - {skill: PLT_NOOP}
  - plan: ../plan_cycle.yaml
