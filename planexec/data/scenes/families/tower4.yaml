# The envelope's tower of four (docs/envelope.md): A, B, C and D (bases/four.yaml)
# anywhere in front of the camera, then A on B, C on A and D on C (plans/tower4.yaml);
# the arm's and camera's errors as in `default`. Format: scenes/README.md.
family: tower4
description: four cubes in front of the camera, for a tower D on C on A on B
base: bases/four.yaml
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
  TOWER4:
    params: {bottom: B, second: A, third: C, top: D}
