# expect line 5: steps.0.args.dx: '.nan' is not a finite number
plan: NAN
steps:
  - skill: MOVE_INCREMENTAL_TEST
    args: {dx: .nan, dy: 0.0}
