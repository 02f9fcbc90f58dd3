plan: MOVES
steps:
  - {skill: PLT_MOVE_BY, args: {dx: "1 mm"}}
