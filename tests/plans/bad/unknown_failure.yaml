# expect line 6: unknown failure code 'hardware.arm_stoped' (did you mean 'hardware.arm_stopped'?)
plan: BAD_CODE
steps:
  - skill: NOOP
on_failure:
  - match: {failure: hardware.arm_stoped}
    action: abort
