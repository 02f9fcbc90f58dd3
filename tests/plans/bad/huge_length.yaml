# expect line 5: '1e308 in' is not a plausible length
plan: FAR
steps:
  - skill: MOVE_INCREMENTAL_TEST
    args: {dx: "1e308 in"}
