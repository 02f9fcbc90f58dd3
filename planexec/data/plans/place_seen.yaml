plan: PLACE_SEEN
doc: >
  A cube set down on the table (stable there, rule II) seen with the hand out of the
  way: release it and lift the open hand clear (PLACE_RELEASE), move it to the park position, and locate
  the cube free (LOCATE_CUBE, its bottom corner; then its top edges, 5.4 b, a second
  measurement no finger hides). PLACE_AGAIN judges the place by it.
params:
  cube:   {type: object}
  park_x: {type: length, default: "0 in"}
  park_y: {type: length, default: "14 in"}
  park_z: {type: length, default: "8 in"}
steps:
  - id: release
    plan: place_release
  - id: away
    skill: MOVETO
    args: {x: "${park_x}", y: "${park_y}", z: "${park_z}"}
  - id: locate
    skill: LOCATE_CUBE
    args: {object: "${cube}"}
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 2
  - id: edges
    skill: LOCATE_TOP_EDGES
    args: {object: "${cube}"}
    on_failure:
      - match: {failure: perception.not_found}
        action: retry
        max: 1
      # an edge hidden (a cube beside it): the corner's location stands, measured as
      # PLACE_ERROR measures the corner on the table
      - match: {failure: perception.not_found}
        action: answer
