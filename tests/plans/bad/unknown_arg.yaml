# expect line 5: PLT_OPEN has no argument 'width'
plan: UNKNOWN_ARG
steps:
  - skill: PLT_OPEN
    args: {width: "2 in", opening: "1 in"}
