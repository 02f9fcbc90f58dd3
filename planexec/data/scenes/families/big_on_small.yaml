# The envelope's big-on-small STACK (docs/envelope.md): B (1.5 in) on A (1.25 in) at
# the default offsets; cubes and errors as in `default`. Format: scenes/README.md.
family: big_on_small
description: STACK the bigger cube B on the smaller A, otherwise default
base: default
cubes:
  x: [-4 in, 4 in]
  y: [-2 in, 3 in]
  yaw: [-40 deg, 40 deg]
  apart: 3.2 in
arm:
  error_field: [0 in, 0.6 in]
  repeatability: [0.03 in, 0.05 in]
camera:
  drift: [0, 20]
tasks:
  STACK:
    params: {top: B, bottom: A}
