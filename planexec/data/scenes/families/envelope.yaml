# The whole envelope at once (docs/envelope.md): the placement of `placement`, the
# errors of `errors`, the light of `light` and the clutter of `clutter` together.
# Format: scenes/README.md.
family: envelope
description: everything a user may set up at once (placement, errors, light, clutter)
base: default
cubes:
  x: [-10 in, 10 in]
  y: [-14 in, 11 in]
  yaw: [-45 deg, 45 deg]
  apart: 3.2 in
  camera_range: [20 in, 40 in]
  reachable: true
  seen_whole: true
  edge_on: 0.2
arm:
  error_field: [0 in, 0.6 in]
  wavelength: [20 in, 40 in]
  z_max: [0 in, 0.08 in]
  repeatability: [0.03 in, 0.05 in]
camera:
  drift: [0, 20]
  scale_share: [0, 0.5]
  focus: [0 in, 0.01 in]
lighting: [0.75, 1.25]
clutter:
  count: [1, 2]
  sizes: [1.25 in, 1.5 in]
  near: [1 in, 3 in]
  near_to: [A, B]
tasks:
  GRASP:
    params:
      cube: {choose: [A, B]}
  PLACE:
    params:
      cube: A
    free_place: {x: [-8 in, 8 in], y: [-10 in, 8 in], clear: 3.2 in, shadow: 3 in}
