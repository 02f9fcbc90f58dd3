# expect line 5: GRIP_TEST needs argument 'object'
plan: MISSING_ARG
steps:
  - skill: GRIP_TEST
    args: {fail: false}
