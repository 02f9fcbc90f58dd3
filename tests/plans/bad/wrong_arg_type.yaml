# expect line 6: argument 'opening' of PLT_OPEN: expected a length such as '0.1 in'
plan: WRONG_TYPE
steps:
  - skill: PLT_OPEN
    args:
      opening: two inches
