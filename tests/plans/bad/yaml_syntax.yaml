# expect line 6: YAML syntax error
plan: BROKEN
steps:
  - skill: NOOP
    args: {opening: "2 in"
  - skill: NOOP
