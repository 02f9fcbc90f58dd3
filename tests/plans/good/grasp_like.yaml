plan: GRASP_LIKE
doc: A grasp-shaped plan over test skills (thesis 5.2 structure).
params:
  cube:      {type: object, default: A}
  threshold: {type: length, default: "0.1 in"}
  tries:     {type: int, default: 3}
steps:
  - id: open
    skill: PLT_OPEN
    args: {opening: "2.4 in"}
    guards: [II]
  - id: correct
    loop:
      until: "abs(err.dx) < threshold and err.found"
      max: 5
      steps:
        - id: look
          skill: PLT_LOOK
          args: {object: "${cube}"}
          save: err
          on_failure:
            - match: {failure: perception.not_found}
              action: answer
              value: {max_abs: 0.0, dx: 0.0, found: false}
        - skill: PLT_MOVE_BY
          args: {dx: "${-err.dx}"}
  - plan: helper
    args: {width: "${threshold * 2}"}
  - plan: ./helper.yaml
on_failure:
  - match: {failure: hardware.arm_stopped, skill: PLT_OPEN, stack: "GRASP_LIKE/*", attempt: 2}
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
