policy: default
doc: >
  The routes tried after every plan's own (thesis 7.2.5). A failure no route
  matches escalates to the enclosing step and, at the top, fails the run.
  Retry routes apply to idempotent skills only (5.1.6: an incremental move is
  never blindly repeated); the budgets stop retry storms. A transient is waited
  out with a backoff that grows (each wait `growth` times the last, at most
  `backoff_max`), so the waits of one route outlast the transient's length.
budgets:
  run: 20          # retries in one run, over all skills
  skill: 8         # retries of one skill (or one sub-plan) in one run
  default_max: 3   # retries a route allows when it gives no max
on_failure:
  - match: {failure: hardware.arm_stopped}
    # 5.1.6: "the arm simply stops moving and indicates the source of failure":
    # a transient, so a planned (idempotent) move is tried again after a pause.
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
  # A grip that slipped or found nothing may have moved the cube (5.1.6: WM1
  # stays set): the caller must look again, so it is not retried blindly.
  - match: {failure: hardware.grip_failed}
    action: escalate
