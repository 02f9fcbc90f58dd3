# expect line 6: argument 'opening' of RELEASE_TEST: expected a length such as '0.1 in'
plan: WRONG_TYPE
steps:
  - skill: RELEASE_TEST
    args:
      opening: two inches
