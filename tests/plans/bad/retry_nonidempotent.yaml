# expect line 8: could repeat PLT_MOVE_BY, which is not idempotent
plan: BLIND_RETRY
steps:
  - skill: PLT_MOVE_BY
    args: {dx: "0.2 in"}
    on_failure:
      - match: {failure: hardware.arm_stopped}
        action: retry
        max: 2
