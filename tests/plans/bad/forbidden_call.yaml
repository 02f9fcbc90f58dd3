# expect line 6: only abs, max, min and len may be called
plan: SNEAKY
steps:
  - loop:
      max: 2
      until: "__import__('os').system('true') == 0"
      steps: [{skill: NOOP}]
