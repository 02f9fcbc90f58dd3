# TOWER with and without STACK's focus checks side by side (docs/envelope.md item 17),
# tune seeds 0-9; add `faults: [{name: pot_drift@none, templates: [{kind: pot_drift,
# command: read_pots, focus: 0.005 in}]}]` and `seeds: {range: [100, 110]}` for the drift.
#   planexec campaign run bench/campaigns/focus_tower_tune.yaml --out OUT --workers 1
campaign: focus-tower-side
description: TOWER with and without STACK's focus checks, side by side, tune seeds 0-9
plans: [{plan: tower, params: {focus_check: false}}, {plan: tower, params: {focus_check: true}}]
scenes: [{family: tower}]
seeds: {range: [0, 10]}
timeout: 900 s
keep: {reports: all, traces: failures}
