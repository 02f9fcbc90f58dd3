plan: HELPER
params:
  width: {type: length, default: "2 in"}
steps:
  - skill: RELEASE_TEST
    args: {opening: "${width}"}
  - {skill: NOOP}
