# expect line 5: unknown key 'arg' in a skill step (did you mean 'args'?)
plan: TYPO
steps:
  - skill: RELEASE_TEST
    arg: {opening: "2 in"}
