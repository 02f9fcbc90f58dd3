# STACK's second focus check (before the final check) against a focus pot drift that
# fires mid-run, at the first set-down (a phase both variants reach alike; at_time would
# fire at another step once the first check has taken its ~20 s): no checks, the first
# check only, both; envelope tune seeds 100-119 (docs/envelope.md item 17).
#   planexec campaign run bench/campaigns/focus_recheck_tune.yaml --out OUT --workers 1
campaign: focus-recheck-tune
description: STACK's focus checks against a focus pot drift at the first set-down, tune seeds
plans:
  - {plan: stack, params: {focus_check: false, focus_recheck: false}}
  - {plan: stack, params: {focus_recheck: false}}
  - stack
scenes: [{family: envelope}]
seeds: {range: [100, 120]}
timeout: 900 s
keep: {reports: all, traces: all}
faults:
  - templates: [{kind: pot_drift, command: move_down_until_force, focus: 0.005 in}]
    triggers: [{occurrence: 1}]
