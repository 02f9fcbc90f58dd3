# The envelope's tower of three (docs/envelope.md): A, B and C (bases/three.yaml)
# anywhere in front of the camera, then A on B and C on A (plans/tower.yaml); the arm's
# and camera's errors as in `default`. Format: scenes/README.md.
family: tower
description: three cubes in front of the camera, for a tower C on A on B
base: bases/three.yaml
cubes:
  x: [-5 in, 5 in]
  y: [-2 in, 3 in]
  yaw: [-40 deg, 40 deg]
  apart: 3.2 in
  seen_whole: true
arm:
  error_field: [0 in, 0.6 in]
  repeatability: [0.03 in, 0.05 in]
camera:
  drift: [0, 20]
tasks:
  TOWER:
    params: {bottom: B, middle: A, top: C}
