# expect line 6: argument 'dx' of PLT_MOVE_BY: expected a length such as '0.1 in', got 'A' (it is parameter 'cube', of type object
plan: PARAM_TYPE
params:
  cube: {type: object, default: A}
steps:
  - {skill: PLT_MOVE_BY, args: {dx: "${cube}"}}
