# expect line 8: could repeat MOVE_INCREMENTAL_TEST, which is not idempotent
plan: BLIND_RETRY
steps:
  - skill: MOVE_INCREMENTAL_TEST
    args: {dx: "0.2 in"}
    on_failure:
      - match: {failure: hardware.arm_stopped}
        action: retry
        max: 2
