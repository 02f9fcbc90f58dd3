# expect line 7: let 'd': in let 'c': the expression with its lets written out has more than 10000 parts
plan: LET_BLOWUP
let:
  a: "[attempt, attempt, attempt, attempt, attempt, attempt, attempt, attempt, attempt, attempt]"
  b: "[a, a, a, a, a, a, a, a, a, a]"
  c: "[b, b, b, b, b, b, b, b, b, b]"
  d: "[c, c, c, c, c, c, c, c, c, c]"
  e: "[d, d, d, d, d, d, d, d, d, d]"
steps:
  - {skill: NOOP, when: "len(e) > 1"}
