plan: REGRASP_DROPPED
doc: >
  Recovery from a cube that slipped out of the hand during a carry
  (hardware.grip_slipped): lift the empty hand out of the way, find the cube on the
  table along the way it was carried (LOCATE_CUBE dropped: it is no longer held, it
  rests on the table), open the hand and GRASP it again with visual feedback. The
  caller then retries its carry.
params:
  cube:      {type: object}
  threshold: {type: length, default: "0.1 in"}
steps:
  - id: clear                      # the closed fingers away from the table
    skill: LIFT
    args: {height: "2 in"}
    on_failure:
      # the grip is gone (why this plan runs): LIFT feels that too, once it is up
      - match: {failure: hardware.grip_slipped}
        action: answer
  - id: find
    skill: LOCATE_CUBE
    args: {object: "${cube}", dropped: true}
  - id: regrasp
    plan: grasp
    args: {cube: "${cube}", threshold: "${threshold}"}
