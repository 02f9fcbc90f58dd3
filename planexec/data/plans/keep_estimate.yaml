plan: KEEP_ESTIMATE
doc: >
  The cube was not found again where it was believed to be (its corner hidden by a
  neighbour, say): keep the estimate the world model has (the scene analysis' c.t.c.,
  WM6) and go on; the grasp's feedback loop measures against it. Looks at the cube
  once more so the trace shows where.
params:
  cube: {type: object}
steps:
  - id: look
    skill: CENTER_CAMERA
    args: {"on": "${cube}"}       # quoted: a bare `on` key is YAML 1.1 for true
