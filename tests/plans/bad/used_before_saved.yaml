# expect line 4: undefined name 'err'; defined: attempt, world; 'err' is saved by a later step
plan: ORDER
steps:
  - {skill: PLT_MOVE_BY, args: {dx: "${err.dx}"}}
  - {skill: PLT_LOOK, save: err}
