# STACK with and without FOCUS_CHECK (docs/envelope.md item 17) under the focus pot
# drifting (envelope_faults.yaml's pot_drift@none, and the same drift firing mid-run),
# side by side on envelope tune seeds 100-119.
#   planexec campaign run bench/campaigns/focus_drift_tune.yaml --out OUT --workers 1
campaign: focus-drift-tune
description: STACK with and without the focus checks under a focus pot drift, tune seeds
plans: [{plan: stack, params: {focus_check: false}}, stack]
scenes: [{family: envelope}]
seeds: {range: [100, 120]}
timeout: 900 s
keep: {reports: all, traces: failures}
faults:
  - name: pot_drift@none
    templates: [{kind: pot_drift, command: read_pots, focus: 0.005 in}]
  - templates: [{kind: pot_drift, command: read_pots, focus: 0.005 in}]
    triggers: [{at_time: 60 s}]   # mid-run: a run takes ~120 s simulated
