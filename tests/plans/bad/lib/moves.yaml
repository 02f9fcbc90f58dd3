plan: MOVES
steps:
  - {skill: MOVE_INCREMENTAL_TEST, args: {dx: "1 mm"}}
