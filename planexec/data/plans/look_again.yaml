plan: LOOK_AGAIN
doc: >
  A cube's top edges were not found, again and again. In a bright light its faces may
  all saturate the vidicon (the top face as light as the face below it), and a cube held
  or fallen at a slight angle has its edges farther from the believed yaw than the
  edge-finder allows. Look once more through the green filter of the filter wheel
  (2.1.3), which passes about half the light (LOCATE_TOP_EDGES turns back to clear
  after), for edges at the believed yaw and 5 degrees either way. The caller resumes
  after its look.
params:
  cube: {type: object}
steps:
  - id: look
    skill: LOCATE_TOP_EDGES
    args: {object: "${cube}", filter: green, yaw_search: "5 deg"}
