# expect line 6: duplicate step id 'look'
plan: DUP
steps:
  - {id: look, skill: PLT_LOOK}
  - skill: PLT_NOOP
    id: look
