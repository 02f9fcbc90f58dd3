# Sensor and camera trouble: finger 2's touch sensor dies after 20 s, a burst of pot
# noise on the 2nd pot read, the lights dim and the pan pot drifts by 2 mrad.
faults:
  - kind: touch_dead
    finger: 2
    at_time: 20 s
  - kind: pot_noise
    occurrence: 2
    scale: 30
    duration: 2 s
  - kind: lighting
    factor: 0.8
    at_time: 60 s
  - kind: pot_drift
    pan: 2 mrad
    at_time: 60 s
  - kind: grip_slip
    probability: 0.05
