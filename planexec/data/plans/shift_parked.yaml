plan: SHIFT_PARKED
doc: >
  STACK's height shift was not measured before the grasp because the top cube's image came
  within a window of the bottom cube's vertical edge (HEIGHT_SHIFT crowded by it). With
  the top cube now held, lift it and take it to the park position out of the camera's
  way, locate the bottom cube again and measure the shift there (5.4 b, f). Without it
  the weaker top-edge shift stands, and STACK's final check must allow for its error.
  The caller's carry starts from the park position.
params:
  cube:   {type: object}
  park_x: {type: length, default: "0 in"}
  park_y: {type: length, default: "14 in"}
  park_z: {type: length, default: "8 in"}
steps:
  - id: clear
    skill: LIFT
    args: {height: "2 in"}
  - id: away
    skill: MOVETO
    args: {x: "${park_x}", y: "${park_y}", z: "${park_z}"}
  - id: look                       # a fresh c.t.c. to predict its vertical edge from
    skill: LOCATE_TOP_EDGES
    args: {object: "${cube}"}
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
  - id: shift                      # its near vertical edge's two ends, three looks
    skill: HEIGHT_SHIFT
    args: {object: "${cube}"}
