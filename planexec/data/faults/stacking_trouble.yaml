# What goes wrong in stacking (6.4): the bottom cube moves when the top one is set
# on it, and now and then a window read is lost.
seed: 7
faults:
  - kind: cube_bump
    distance: 0.15 in
  - kind: window_fail
    probability: 0.02
    times: 5
