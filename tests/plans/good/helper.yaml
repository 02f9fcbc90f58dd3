plan: HELPER
params:
  width: {type: length, default: "2 in"}
steps:
  - skill: PLT_OPEN
    args: {opening: "${width}"}
  - {skill: PLT_NOOP}
