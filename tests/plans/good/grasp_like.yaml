plan: GRASP_LIKE
doc: A grasp-shaped plan over test skills (thesis 5.2 structure).
params:
  cube:      {type: object, default: A}
  threshold: {type: length, default: "0.1 in"}
  tries:     {type: int, default: 3}
steps:
  - id: open
    skill: RELEASE_TEST
    args: {opening: "2.4 in"}
    guards: [II]
  - id: correct
    loop:
      until: "abs(err.dx) < threshold and abs(err.dy) < threshold"
      max: 5
      steps:
        - id: look
          skill: MEASURE_TEST
          args: {start: "${threshold * 4}"}
          save: err
          on_failure:
            - match: {failure: perception.not_found}
              action: answer
              value: {max_abs: 0.0, dx: 0.0, dy: 0.0}
        - skill: MOVE_INCREMENTAL_TEST
          args: {dx: "${-err.dx}", dy: "${-err.dy}"}
  - plan: helper
    args: {width: "${threshold * 2}"}
  - plan: ./helper.yaml
on_failure:
  - match: {failure: hardware.arm_stopped, skill: RELEASE_TEST, stack: "GRASP_LIKE/*", attempt: 2}
    action: retry
    max: 2
    backoff: "0.5 s"
  - match: {failure: guard, rule: III}
    action: recover
    plan: helper
    args: {width: "1 in"}
    then: resume
  - match: {failure: perception, attempt: {min: 1, max: 3}}
    action: escalate
