# The envelope's placement (docs/envelope.md): cubes A and B anywhere on the table the
# arm reaches and the camera sees whole, 20-40 in from its lens, at any yaw in
# [-45, 45) deg, one in five turned so that a vertical face is seen exactly edge-on;
# the arm's and camera's errors as in `default`. Format: scenes/README.md.
family: placement
description: A and B anywhere reachable and seen whole 20-40 in from the lens, any yaw, some edge-on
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
  repeatability: [0.03 in, 0.05 in]
camera:
  drift: [0, 20]
tasks:
  GRASP:
    params:
      cube: {choose: [A, B]}
  PLACE:
    params:
      cube: A
    free_place: {x: [-8 in, 8 in], y: [-10 in, 8 in], clear: 3.2 in, shadow: 3 in}
