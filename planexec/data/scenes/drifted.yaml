# The default setting two weeks after the last calibration updating (6.3.1: "up to 20
# raster units in the x-direction ... and 10 in the y-direction"): the pot constants
# have drifted by about 20 raster units of prediction error, so the scene analysis
# puts the cubes about 0.5 in off, and the arm is accurate to 0.1 in (2.1.4). Run
# calibrate.yaml first (4.4): it brings the camera model within about 2 raster units,
# and with --world-state FILE the next runs keep it. Format: scenes/README.md.
seed: 0
description: default cubes, the camera drifted by about 20 raster units, an accurate arm
objects:
  - name: A
    size: 1.25 in
    position: [-1.5 in, 0.5 in]
    yaw: 8 deg
    faces: [0.62, 0.50, 0.70, 0.82, 0.95, 0.30]   # +x -x +y -y(towards the camera) top bottom
  - name: B
    size: 1.50 in
    position: [1.5 in, 0.0 in]
    yaw: -12 deg
    faces: [0.58, 0.46, 0.66, 0.76, 0.90, 0.28]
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
    pan: -1.5379          # rad: centred on the middle of the two cubes
    tilt: 0.6229
    focus_range: 27 in
    lens: 1               # the 2 in lens
    lens_focal_lengths: [1 in, 2 in, 3 in, 6.5 in]
    background_volts: 0.1
  drift:                  # the believed model = the true one plus these
    pan_pot_offset: 12 mrad
    tilt_pot_offset: -10 mrad
    focus_offset: 0.005 in
arm:
  start: [0 in, 14 in, 8 in]
  error_field:
    max: 0.1 in
    z_max: 0.02 in
    wavelength: 30 in
  repeatability: 0.04 in
lighting: 1.0
scene_analysis:
  image_noise: 0.3
