# The envelope's clutter (docs/envelope.md): one or two other cubes (1.25 or 1.5 in)
# 1-3 in (the gap between the squares) from A or B, inside the camera's windows round
# them, all seen whole; cubes and errors otherwise as in `default`. Format:
# scenes/README.md.
family: clutter
description: one or two other cubes 1-3 in from A or B, otherwise default
base: default
cubes:
  x: [-4 in, 4 in]
  y: [-2 in, 3 in]
  yaw: [-40 deg, 40 deg]
  apart: 3.2 in
  seen_whole: true
arm:
  error_field: [0 in, 0.6 in]
  repeatability: [0.03 in, 0.05 in]
camera:
  drift: [0, 20]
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
    free_place: {x: [-6 in, 6 in], y: [-3 in, 3 in], clear: 3.2 in, shadow: 3 in}
