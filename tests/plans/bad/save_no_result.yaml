# expect line 6: RELEASE_TEST returns no result, so there is nothing to save
plan: NOTHING_TO_SAVE
steps:
  - skill: RELEASE_TEST
    args: {opening: "1 in"}
    save: opened
