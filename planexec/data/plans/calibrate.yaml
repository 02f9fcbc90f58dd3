# Calibration updating from the hand-mark (thesis 4.4-4.6, 6.3.1). The hand visits 13
# positions over the table, farthest from the camera first, one hand-mark turned to the
# camera; the pan/tilt pot constants are refitted from where the corners were found.
# "One, or at most two runs" (6.3.1): a second run only if the first leaves the fitted
# error above max_error. Then the focus pot constants (4.5), unless -p focus=false, and
# pan/tilt once more if that moved the range in focus by more than `refocus` (4.6).
# The run's camera model is replaced, and WM2/WM3 get the corrections the runs measured.
plan: CALIBRATE
doc: Update the camera model's pot constants from the hand-mark (thesis 4.4-4.5).
goal: {kind: calibrated, tolerance: 4}      # raster units of mean prediction error (6.3.1)
params:
  max_error: {type: number, default: 4.0}  # raster units a run may leave (6.3.1), else repeated
  positions: {type: int, default: 13}      # arm positions per run (6.3.1)
  focus: {type: bool, default: true}       # also update the focus pot constants (4.5)
  refocus: {type: length, default: "2 in"} # a focus change this large: pan/tilt once more
steps:
  - id: pan_tilt
    doc: 4.4 a-d; the fitted error includes the arm's own error, so an arm worse than ~0.15 in fails here
    loop:
      until: "cal.fitted < max_error"
      max: 2                              # "one, or at most two runs"
      steps:
        - {id: update, skill: CALIBRATE_PAN_TILT, args: {positions: "${positions}"}, save: cal}
  - id: focus
    doc: 4.5 a-d, after pan/tilt so the corners are found where predicted (4.6)
    when: "focus"
    skill: CALIBRATE_FOCUS
    save: focus_cal
  - id: pan_tilt_again
    doc: >
      4.6: the cycle once more ("then we should call the focus updating program once
      again", here the other way round): a large focus change also changed the image
      scale pan/tilt was fitted at
    when: "focus and focus_cal.shift > refocus"
    loop:
      until: "cal_again.fitted < max_error"
      max: 1
      steps:
        - {id: update_again, skill: CALIBRATE_PAN_TILT, args: {positions: "${positions}"},
           save: cal_again}
