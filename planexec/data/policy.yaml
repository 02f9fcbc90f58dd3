policy: default
doc: >
  The routes tried after every plan's own (thesis 7.2.5); a failure no route matches
  fails the run. Retries repeat idempotent skills only (5.1.6), within the budgets, each
  after a backoff that grows (`growth`, at most `backoff_max`) to outlast a transient.
budgets:
  run: 20          # retries in one run, over all skills
  skill: 8         # retries of one skill (or one sub-plan) in one run
  default_max: 3   # retries a route allows when it gives no max
on_failure:
  # the hand pressed on something (6.4, fig. 38 a): not a transient, a retry presses again
  - match: {failure: hardware.arm_stopped.opposing_force}
    action: escalate
  - match: {failure: hardware.arm_stopped}
    # 5.1.6: "the arm simply stops moving and indicates the source of failure":
    # a transient, so a planned (idempotent) move is tried again after a pause; a LIFT
    # stopped part of the way resumes to its height.
    action: retry
    max: 3
    backoff: "0.5 s"   # then 1 s, 2 s
    growth: 2
    backoff_max: "2 s"
  # A.1: averaged pot readings too noisy: read them again once the burst is over.
  # A burst lasts up to 2 s (scenes/README.md, pot_noise): four retries wait
  # 0.25 + 0.5 + 1 + 2 = 3.75 s in all.
  - match: {failure: hardware.camera.pot_noise}
    action: retry
    max: 4
    backoff: "0.25 s"
    growth: 2
    backoff_max: "2 s"
  # A touch sensor that reads a touch before the fingers moved: stuck, perhaps for a
  # while; wait (0.5 + 1 + 2 + 2 s) and close again, the fingers still open.
  - match: {failure: hardware.touch.stuck}
    action: retry
    max: 4
    backoff: "0.5 s"
    growth: 2
    backoff_max: "2 s"
  # A grip that slipped or found nothing may have moved the cube (5.1.6: WM1
  # stays set): the caller must look again, so it is not retried blindly.
  # 5.2 b: the hand closed without a touch: a sensor may be dead for a while (a
  # transient, docs/faults.md): open the hand and close again, a bounded number of times
  - match: {failure: hardware.touch, skill: CLOSE_TOUCH}
    action: recover
    plan: reopen_hand
    then: retry
    max: 3
  - match: {failure: hardware.grip_failed}
    action: escalate
