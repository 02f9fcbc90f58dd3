# expect line 5: plan 'MOVES' has no parameter 'distance'
plan: CALL_BAD
steps:
  - plan: ./lib/moves.yaml
    args: {distance: "1 in"}
