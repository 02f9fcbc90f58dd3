# expect line 4: undefined name 'err'; defined: attempt, world; 'err' is saved by a later step
plan: ORDER
steps:
  - {skill: MOVE_INCREMENTAL_TEST, args: {dx: "${err.dx}"}}
  - {skill: MEASURE_TEST, save: err}
