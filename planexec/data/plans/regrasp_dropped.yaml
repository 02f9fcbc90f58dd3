plan: REGRASP_DROPPED
doc: >
  Recovery from a cube that slipped out of the hand during a carry
  (hardware.grip_slipped): lift the empty hand out of the way, find the cube where it
  fell (LOCATE_CUBE dropped: where it was lifted, on a cube under the hand, on the
  table along the way it was carried, at any yaw: it turns as it lands; it is no
  longer held), its top edges for a
  better place and yaw, open the hand and GRASP it again with visual feedback. The
  caller then retries its carry, or puts it back (RESEAT).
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
    on_failure:
      # not where it can have fallen (or it never left the hand): nothing more to try
      # here; stop safely (a cube not known to be stable is never released, rule II)
      - match: {failure: perception.not_found}
        action: abort
  - id: edges                      # its top edges: a better place and yaw (5.4 b)
    skill: LOCATE_TOP_EDGES
    args: {object: "${cube}", measure_yaw: true, yaw_search: "5 deg"}
    on_failure:
      # not found (an edge hidden by a cube beside it): grasp by the corner found
      - match: {failure: perception.not_found}
        action: answer
  # a finger that comes down on a cube the fallen one lies against fails GRASP's lower
  # (opposing force) and the run stops knowingly: the free pair of faces would turn
  # finger 2's hand-mark from the camera (docs/tuning.md)
  - id: regrasp
    plan: grasp
    args: {cube: "${cube}", threshold: "${threshold}"}
