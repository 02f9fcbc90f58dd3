# expect line 5: Input should be 'I', 'II', 'III', 'IV' or 'V'
plan: BAD_GUARD
steps:
  - skill: NOOP
    guards: [I, VI]
