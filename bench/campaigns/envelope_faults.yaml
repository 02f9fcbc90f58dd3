# 1,008 faulted STACK trials over the whole envelope (issue 11, docs/envelope.md):
# every fault kind of scenes/README.md x every trigger kind (occurrence, probability,
# at_time, none: from the first command it can fire on), 36 fault sets, each on 28
# scenes drawn from the `envelope` family (placement, errors, light and clutter at once).
# Run (report range, nothing tuned on it):
#   planexec campaign run bench/campaigns/envelope_faults.yaml --out OUT --workers 2
campaign: envelope-faults
description: STACK under every fault kind and trigger, on envelope scenes
plans: [stack]
scenes: [{family: envelope}]
seeds: {count: 28, base: 36000}   # the range after item 22 (docs/envelope.md); 31000-35000 were earlier reports
timeout: 900 s
keep: {reports: failures, traces: failures}
faults:
  - templates: [{kind: arm_stop, command: move_to}]
    triggers: [{occurrence: 3}]
  - templates: [{kind: arm_stop, command: move_incremental}]
    triggers: [{probability: 0.3}]
  - templates: [{kind: arm_stop, command: move_down_until_force}]
    triggers: [{at_time: 12 s}]
  - name: arm_stop@none
    templates: [{kind: arm_stop, command: lift}]
  - templates: [{kind: touch_dead, command: close_until_touch}]
    triggers: [{occurrence: 1}]
  - templates: [{kind: touch_dead, command: move_to, duration: 3 s}]
    triggers: [{probability: 0.2}]
  - templates: [{kind: touch_dead, command: read_window}]
    triggers: [{at_time: 10 s}]
  - name: touch_dead@none
    templates: [{kind: touch_dead, command: open_to, finger: 2, duration: 2 s}]
  - templates: [{kind: touch_stuck, command: close_until_touch, duration: 3 s}]
    triggers: [{occurrence: 1}]
  - templates: [{kind: touch_stuck, command: move_to}]
    triggers: [{probability: 0.2}]
  - templates: [{kind: touch_stuck, command: read_window, finger: 2}]
    triggers: [{at_time: 10 s}]
  - name: touch_stuck@none
    templates: [{kind: touch_stuck, command: open_to}]
  - templates: [{kind: grip_slip, command: move_to}]
    triggers: [{occurrence: 4}]
  - templates: [{kind: grip_slip, command: lift}]
    triggers: [{probability: 0.5}]
  - templates: [{kind: grip_slip, command: move_to}]
    triggers: [{at_time: 12 s}]
  - name: grip_slip@none
    templates: [{kind: grip_slip, command: lift}]
  - templates: [{kind: window_fail, command: read_window, reads: 2}]
    triggers: [{occurrence: 20}]
  - templates: [{kind: window_fail, command: read_window}]
    triggers: [{probability: 0.03}]
  - templates: [{kind: window_fail, command: read_window, reads: 3}]
    triggers: [{at_time: 8 s}]
  - name: window_fail@none
    templates: [{kind: window_fail, command: read_window}]
  - templates: [{kind: pot_noise, command: read_pots, scale: 25}]
    triggers: [{occurrence: 5}]
  - templates: [{kind: pot_noise, command: read_pots}]
    triggers: [{probability: 0.1}]
  - templates: [{kind: pot_noise, command: read_pots, scale: 40}]
    triggers: [{at_time: 10 s}]
  - name: pot_noise@none
    templates: [{kind: pot_noise, command: read_pots}]
  - templates: [{kind: cube_bump, command: move_down_until_force}]
    triggers: [{occurrence: 2}]
  - templates: [{kind: cube_bump, command: move_down_until_force, distance: 0.25 in}]
    triggers: [{probability: 0.5}]
  - templates: [{kind: cube_bump, command: move_down_until_force}]
    triggers: [{at_time: 15 s}]
  - name: cube_bump@none
    templates: [{kind: cube_bump, command: move_down_until_force, distance: 0.1 in}]
  - templates: [{kind: lighting, command: read_window, factor: 0.7}]
    triggers: [{occurrence: 10}]
  - templates: [{kind: lighting, command: servo_to, factor: 1.2}]
    triggers: [{probability: 0.1}]
  - templates: [{kind: lighting, command: move_to, factor: 0.85}]
    triggers: [{at_time: 10 s}]
  - name: lighting@none
    templates: [{kind: lighting, command: read_pots, factor: 1.3, duration: 5 s}]
  - templates: [{kind: pot_drift, command: servo_to, pan: 4 mrad}]
    triggers: [{occurrence: 3}]
  - templates: [{kind: pot_drift, command: read_window, tilt: -5 mrad}]
    triggers: [{probability: 0.05}]
  - templates: [{kind: pot_drift, command: move_to, pan: -3 mrad, tilt: 3 mrad}]
    triggers: [{at_time: 10 s}]
  - name: pot_drift@none
    templates: [{kind: pot_drift, command: read_pots, focus: 0.005 in}]
