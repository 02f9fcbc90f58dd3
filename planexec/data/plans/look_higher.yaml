plan: LOOK_HIGHER
doc: >
  The hand-mark was not found with the held cube just above the bottom cube (rule
  III's corrections for PUTDOWN): lift the hand a little so the mark's corners stand
  clear of the bottom cube's edges in the image, and find it there (FIND_HAND,
  5.1.5 b). The caller resumes with its PUTDOWN, which comes down the extra height.
params:
  height: {type: length, default: "1 in"}
steps:
  - id: up
    skill: LIFT
    args: {height: "${height}"}
  - id: look
    skill: FIND_HAND
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
