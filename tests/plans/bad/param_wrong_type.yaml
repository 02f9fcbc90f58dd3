# expect line 6: argument 'dx' of MOVE_INCREMENTAL_TEST: expected a length such as '0.1 in', got 'A' (it is parameter 'cube', of type object
plan: PARAM_TYPE
params:
  cube: {type: object, default: A}
steps:
  - {skill: MOVE_INCREMENTAL_TEST, args: {dx: "${cube}"}}
