# The envelope's errors (docs/envelope.md): a coordination error field of up to 0.6 in
# (wavelength 20-40 in, up to 0.08 in vertically), repeatability 0.03-0.05 in and up to
# 20 raster units of pot drift, up to half of it in the pot scales (an error that
# differs from one head direction to another), with up to 0.01 in of focus drift; the
# cubes placed as in `default`. Format: scenes/README.md.
family: errors
description: the arm's and camera's errors over the envelope, cubes as in default
base: default
cubes:
  x: [-4 in, 4 in]
  y: [-2 in, 3 in]
  yaw: [-40 deg, 40 deg]
  apart: 3.2 in
arm:
  error_field: [0 in, 0.6 in]
  wavelength: [20 in, 40 in]
  z_max: [0 in, 0.08 in]
  repeatability: [0.03 in, 0.05 in]
camera:
  drift: [0, 20]
  scale_share: [0, 0.5]
  focus: [0 in, 0.01 in]
tasks:
  GRASP:
    params:
      cube: {choose: [A, B]}
  PLACE:
    params:
      cube: A
    free_place: {x: [-6 in, 6 in], y: [-3 in, 3 in], clear: 3.2 in, shadow: 3 in}
