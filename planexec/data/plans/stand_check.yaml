plan: STAND_CHECK
doc: >
  STACK's feedback loop could not measure the held cube's corner (not found) or its
  measurements jumped about until the loop ran out: check from the hand instead that
  the cube stands on the bottom cube (STANDS: its centre well inside the top face,
  rule II), so it can be released; the caller resumes with the release, and its check
  with the hand away (STACK_ERROR, RESTACK) judges the stack.
params:
  top:    {type: object}
  bottom: {type: object}
steps:
  - id: look                       # the hand-mark over the bottom cube (WM2, 5.1.5 b)
    skill: FIND_HAND
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
  - id: stands
    skill: STANDS
    args: {object: "${top}", onto: "${bottom}"}
