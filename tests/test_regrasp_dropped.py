"""REGRASP_DROPPED on the simulator: a cube that slipped out of the hand is found where
it fell and grasped again (docs/tuning.md, "The dropped cube looked for where it
lands")."""

from __future__ import annotations

from planexec.exec import MemorySink
from planexec.session import run_trial

CARRY_SLIP_LATE = {"faults": [{"kind": "grip_slip", "command": "move_to", "occurrence": 4}]}
"""The held cube slipping out half way through STACK's carry (the fourth planned move:
the grasp's approach, lower and the lift's transfer come first), as the fault campaign
attaches it."""


def test_a_cube_that_turned_as_it_fell_is_found_at_its_new_yaw():
    # envelope family seed 9 (tune range): A slips out half way to B, falls about 3 in
    # and lands 0.06 in from a point LOCATE_CUBE(dropped) looks at, but turned about 33
    # deg from the yaw it was looked for at (the hand's, turning towards A's old yaw).
    # The corner-finder matches a corner's form only within 20 deg, so nothing was found
    # anywhere and REGRASP_DROPPED aborted (d). Now each place on the table is looked at
    # at yaws round the quarter turn: A is found, grasped again and stacked
    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=9, faults=CARRY_SLIP_LATE, sinks=[sink])
    recovered = {r.get("plan") for r in sink.records if r.get("kind") == "recover"}
    assert "REGRASP_DROPPED" in recovered, recovered  # the slip happened on the carry
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    found = [r for r in sink.records if r.get("kind") == "step_end"
             and str(r.get("step", "")).endswith("REGRASP_DROPPED/find")]
    assert found and found[0]["outcome"] == "ok", found
    assert found[0]["result"]["on"] == "table"


LIFT_SLIP = {"faults": [{"kind": "grip_slip", "command": "lift"}]}
"""The held cube slipping out half way up the first lift that holds one (RESEAT's, in
STACK), as the fault campaign's ``grip_slip@none`` attaches it."""


def test_a_cube_fallen_back_face_on_is_confirmed_by_its_top_faces_back_vertex():
    # envelope family seed 13 (tune range): RESEAT lifts A off B, A slips out and falls
    # back onto B at its yaw, its MVVF seen face-on (0.8 deg). The top face's far vertex
    # was found, but the near one that was to confirm A stands there is where A's top,
    # its MVVF and B's top (all light) meet, and was found nowhere: the find was refused
    # and REGRASP_DROPPED aborted (d). Now the top face's back vertex, against the dark
    # table behind, confirms it too: A is grasped again and the stack is finished
    sink = MemorySink()
    trial = run_trial("stack", family="envelope", seed=13, faults=LIFT_SLIP, sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    found = [r for r in sink.records if r.get("kind") == "step_end"
             and str(r.get("step", "")).endswith("REGRASP_DROPPED/find")]
    assert found and found[0]["outcome"] == "ok", found
    assert found[0]["result"]["on"] == "B"
    confirmed = [r for r in sink.records if r.get("kind") == "measurement"
                 and r.get("what") == "top back corner of the fallen cube"]
    assert confirmed and confirmed[-1]["found"] is not None, confirmed


def test_a_cube_fallen_behind_another_is_found_by_its_top_face():
    # envelope family seed 20 (tune range): A slips out on the carry and lands 0.25 in
    # from a point looked at, turned, a corner of B (1.5 in) 0.1 in from A's near bottom
    # vertex, the one sought on the table, in front of it: A was found nowhere and
    # REGRASP_DROPPED aborted (d). Now, found nowhere, the way is looked along again for
    # the top face's far vertex, against the table behind: A is
    # found, grasped again and stacked
    sink = MemorySink()
    # the scenario as found before item 17: the focus checks off (they change the path)
    trial = run_trial("stack", family="envelope", seed=20, faults=CARRY_SLIP_LATE, sinks=[sink],
                      params={"focus_check": False, "focus_recheck": False})
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    found = [r for r in sink.records if r.get("kind") == "measurement"
             and str(r.get("step", "")).endswith("REGRASP_DROPPED/find")
             and r.get("what") == "top far corner of A" and r.get("found") is not None]
    assert found, "A was found by its near bottom vertex: the top face was not needed"
