# The arm stops with an error half-way through its 3rd planned trajectory (5.1.6).
faults:
  - kind: arm_stop
    command: move_to
    occurrence: 3
    at_fraction: 0.5
