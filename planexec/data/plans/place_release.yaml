plan: PLACE_RELEASE
doc: >
  Let go of a cube set down on the table (rule II: only a stable cube is released) and
  lift the open hand clear of it.
steps:
  - id: release
    skill: UNGRASP
    args: {opening: "2.4 in"}
  - id: clear
    skill: LIFT
    args: {height: "2 in"}
