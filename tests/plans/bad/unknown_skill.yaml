# expect line 5: unknown skill 'PLT_OPNE' (did you mean 'PLT_OPEN'?)
plan: TYPO
steps:
  - skill: PLT_NOOP
  - skill: PLT_OPNE
    args: {opening: "2 in"}
