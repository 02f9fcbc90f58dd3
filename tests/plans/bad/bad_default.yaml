# expect line 4: unknown length unit 'parsecs'
plan: BAD_DEFAULT
params:
  threshold: {type: length, default: "3 parsecs"}
steps:
  - skill: NOOP
