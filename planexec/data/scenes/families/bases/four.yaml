# Four cubes on the table for a tower of four (D on C on A on B): B (1.5 in) the bottom,
# A, C and D (1.25 in) to go on it; the camera and arm as in default.yaml. The base scene
# of the `tower4` family (its draws move the cubes). Format: scenes/README.md.
seed: 0
description: cubes A, B, C and D in front of the camera, for a tower of four
objects:
  - name: A
    size: 1.25 in
    position: [-3.0 in, 0.5 in]
    yaw: 8 deg
    faces: [0.62, 0.50, 0.70, 0.82, 0.95, 0.30]
  - name: B
    size: 1.50 in
    position: [0.5 in, 0.0 in]
    yaw: -12 deg
    faces: [0.58, 0.46, 0.66, 0.76, 0.90, 0.28]
  - name: C
    size: 1.25 in
    position: [3.5 in, 1.0 in]
    yaw: 4 deg
    faces: [0.60, 0.48, 0.68, 0.80, 0.92, 0.30]
  - name: D
    size: 1.25 in
    position: [-1.0 in, 3.5 in]
    yaw: -6 deg
    faces: [0.61, 0.49, 0.69, 0.81, 0.93, 0.29]
camera:
  true:
    model:
      p: [0.5 in, -25 in, 17 in]
      swing: 1.2 deg
      dp: [0.3 in, -1.5 in, 3 in]
      pan_pot_offset: -2.0
      pan_pot_scale: 0.5 mrad
      tilt_pot_offset: 0.1
      tilt_pot_scale: 0.4 mrad
      focus_offset: 1.9 in
      focus_scale: 0.001 in
      kx: 600 / in
      ky: 590 / in
      focal_length: 2 in
    pan: -1.5379
    tilt: 0.6229
    focus_range: 27 in
    lens: 1
    lens_focal_lengths: [1 in, 2 in, 3 in, 6.5 in]
    background_volts: 0.1
  drift:
    pan_pot_offset: 2 mrad
    tilt_pot_offset: -3 mrad
    focus_offset: 0.003 in
arm:
  start: [0 in, 14 in, 8 in]
  error_field:
    max: 0.4 in
    z_max: 0.05 in
    wavelength: 30 in
  repeatability: 0.04 in
lighting: 1.0
scene_analysis:
  image_noise: 0.3
