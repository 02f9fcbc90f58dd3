# The envelope's unstacking (docs/envelope.md): A stacked on B (the `stacked` scene),
# the stack anywhere in front of the camera; UNSTACK puts A on a free table spot and
# leaves B where it was; the arm's and camera's errors as in `default`. Format:
# scenes/README.md.
family: unstack
description: A on B anywhere in front of the camera; A to a free spot
base: stacked
cubes:
  x: [-4 in, 4 in]
  y: [-2 in, 3 in]
  yaw: [-40 deg, 40 deg]
arm:
  error_field: [0 in, 0.6 in]
  repeatability: [0.03 in, 0.05 in]
camera:
  drift: [0, 20]
tasks:
  UNSTACK:
    params: {cube: A, below: B}
    free_place: {x: [-6 in, 6 in], y: [-3 in, 3 in], clear: 3.2 in, shadow: 3 in}
