plan: REOPEN_HAND
doc: >
  After a correcting move stopped part of the way (5.1.6: an incremental move is
  never blindly repeated), make sure the hand is fully open so the feedback loop
  can close with the touch sensors and measure again.
steps:
  - id: open
    skill: UNGRASP
    args: {opening: "2.4 in"}
