# expect line 5: Input should be 'I', 'II', 'III', 'IV' or 'V'
plan: BAD_GUARD
steps:
  - skill: PLT_NOOP
    guards: [I, VI]
