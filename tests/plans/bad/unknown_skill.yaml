# expect line 5: unknown skill 'RELEASE_TST' (did you mean 'RELEASE_TEST'?)
plan: TYPO
steps:
  - skill: NOOP
  - skill: RELEASE_TST
    args: {opening: "2 in"}
