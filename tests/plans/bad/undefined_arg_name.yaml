# expect line 6: undefined name 'cube'
plan: UNDEFINED_ARG
params:
  threshold: {type: length, default: "0.1 in"}
steps:
  - {skill: GRIP_TEST, args: {object: "${cube}"}}
