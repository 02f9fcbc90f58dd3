# expect line 4: a recursive alias: this value contains itself
plan: SELF
steps:
  - &step
    skill: NOOP
    doc: *step
