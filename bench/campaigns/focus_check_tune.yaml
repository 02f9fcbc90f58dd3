# STACK with and without FOCUS_CHECK (docs/envelope.md item 17), side by side on the
# tune range: unfaulted envelope and errors scenes, seeds 20-39 (no new failures, wall).
#   planexec campaign run bench/campaigns/focus_check_tune.yaml --out OUT --workers 1
campaign: focus-check-tune
description: STACK with and without the focus checks, unfaulted, tune seeds
plans: [{plan: stack, params: {focus_check: false}}, stack]
scenes: [{family: envelope}, {family: errors}]
seeds: {range: [20, 40]}
timeout: 900 s
keep: {reports: all, traces: failures}
