# expect line 4: params.gain.default: '.inf' is not a finite number
plan: INFINITE
params:
  gain: {type: number, default: .inf}
steps:
  - skill: NOOP
