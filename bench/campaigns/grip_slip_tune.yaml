# STACK under the four grip_slip fault sets of envelope_faults.yaml, on the tune range
# of the envelope family (seeds 0-27): the dropped-cube search's tuning campaign
# (docs/tuning.md, "The dropped cube looked for where it falls").
#   planexec campaign run bench/campaigns/grip_slip_tune.yaml --out OUT --workers 1
campaign: grip-slip-tune
description: STACK under grip slips (carry and lift), on envelope tune scenes
plans: [stack]
scenes: [{family: envelope}]
seeds: {count: 28, base: 0}
timeout: 900 s
keep: {reports: failures, traces: failures}
faults:
  - templates: [{kind: grip_slip, command: move_to}]
    triggers: [{occurrence: 4}]
  - templates: [{kind: grip_slip, command: lift}]
    triggers: [{probability: 0.5}]
  - templates: [{kind: grip_slip, command: move_to}]
    triggers: [{at_time: 12 s}]
  - name: grip_slip@none
    templates: [{kind: grip_slip, command: lift}]
