# expect line 6: YAML syntax error
plan: BROKEN
steps:
  - skill: PLT_NOOP
    args: {opening: "2 in"
  - skill: PLT_NOOP
