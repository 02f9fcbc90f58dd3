# expect line 6: PLT_OPEN returns no result, so there is nothing to save
plan: NOTHING_TO_SAVE
steps:
  - skill: PLT_OPEN
    args: {opening: "1 in"}
    save: opened
