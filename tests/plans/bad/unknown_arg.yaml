# expect line 5: RELEASE_TEST has no argument 'width'
plan: UNKNOWN_ARG
steps:
  - skill: RELEASE_TEST
    args: {width: "2 in", opening: "1 in"}
