# expect line 6: LookResult has no attribute 'maxabs'
plan: ATTR
steps:
  - loop:
      max: 3
      until: "err.maxabs < 0.001"
      steps:
        - {skill: PLT_LOOK, save: err}
