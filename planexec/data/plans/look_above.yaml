plan: LOOK_ABOVE
doc: >
  The hand-mark was not found with the held cube set down in a feedback loop (a place
  near the camera, seen steeply: the mark's lower corners among the cube's edges).
  LIFT the held cube a little, find the hand-mark there (FIND_HAND, 5.1.5 b: the
  square's image correction), and PUTDOWN again where it was, so the caller's
  measurement that follows (PLACE_ERROR) sees the cube set down, as it assumes.
params:
  onto:   {type: object, default: table}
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
  - id: down
    skill: PUTDOWN
    args: {onto: "${onto}"}
