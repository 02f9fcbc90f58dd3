plan: NEEDS_PARAM
params:
  cube: {type: object}
  fast: {type: bool, default: false}
  turn: {type: angle, default: "3 deg"}
  gain: {type: number, default: 0.5}
steps:
  - skill: PLT_LOOK
    args: {object: "${cube}"}
    save: seen
  - loop:
      until: "seen.found or world.held == cube or attempt >= 2"
      max: 2
      steps: [{skill: PLT_NOOP}]
