plan: NEEDS_PARAM
params:
  cube: {type: object}
  fast: {type: bool, default: false}
  turn: {type: angle, default: "3 deg"}
  gain: {type: number, default: 0.5}
steps:
  - skill: CHECK_EMPTY_TEST
    args: {feature: true}
    save: seen
  - loop:
      until: "seen.empty or world.held == cube or attempt >= 2"
      max: 2
      steps: [{skill: GRIP_TEST, args: {object: "${cube}"}}]
