# The envelope's light (docs/envelope.md): every face's volts times 0.75-1.25 (a bright
# light saturates the video on the light faces); cubes and errors as in `default`.
# Format: scenes/README.md.
family: light
description: dim to bright light (0.75-1.25), otherwise default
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
lighting: [0.75, 1.25]
tasks:
  GRASP:
    params:
      cube: {choose: [A, B]}
  PLACE:
    params:
      cube: A
    free_place: {x: [-6 in, 6 in], y: [-3 in, 3 in], clear: 3.2 in, shadow: 3 in}
