# The scenes bench/tasks.py measures GRASP, PLACE and STACK on: the default scene's
# cubes A and B anywhere in front of the camera (at least 3.2 in apart, so the fingers
# fit between them), a coordination error field of up to 0.6 in (the most the thesis'
# visual feedback corrected, 6.4), the arm's repeatability 0.03-0.05 in (2.1.4) and up
# to 20 raster units of pot drift (6.3.1). GRASP picks A or B; PLACE puts A at a free
# place. Format: scenes/README.md, "Scene families".
family: default
description: A and B anywhere in front of the camera, 0-0.6 in coordination error, 0-20 raster units of drift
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
  GRASP:
    params:
      cube: {choose: [A, B]}
  PLACE:
    params:
      cube: A
    free_place: {x: [-6 in, 6 in], y: [-3 in, 3 in], clear: 3.2 in, shadow: 3 in}
