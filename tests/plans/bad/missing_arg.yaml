# expect line 5: PLT_OPEN needs argument 'opening'
plan: MISSING_ARG
steps:
  - skill: PLT_OPEN
    args: {}
