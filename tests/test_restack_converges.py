"""RESTACK converging (docs/tuning.md "RESTACK's convergence"): a tower of the tune
range (tower family seed 75) whose second storey ran RESTACK out: three restacks, the
last released with the held check at 0.093 in (under the goal's 0.1 in, over STACK's
aim), the final check 0.068 in against 0.066 in. With the held check inside RESTACK at
STACK's aim and the grip's push undone, the tower is built; the simulator's truth
judges it."""

from __future__ import annotations

from planexec.exec import MemorySink
from planexec.session import run_trial
from planexec.units import INCH

AIM = 0.1 * INCH - 0.045 * INCH / 2
"""STACK's loop aim (threshold - margin / 2), which RESTACK's check now uses too."""


def test_a_tower_restack_releases_only_inside_the_aim_and_the_tower_is_built() -> None:
    sink = MemorySink()
    trial = run_trial("tower", family="tower", seed=75, sinks=[sink])
    assert trial.data["outcome"] == "a", trial.data.get("outcome_reason")
    records = sink.records
    restacks = [r for r in records if r.get("kind") == "recover" and r.get("plan") == "RESTACK"]
    assert restacks, "the scene no longer needs a restack: it tests nothing"
    # every restack's last held check before its release is inside STACK's aim
    checks = [r for r in records if r.get("kind") == "step_end" and r.get("outcome") == "ok"
              and r["step"].endswith("SHIFT_ON/check/STACK_CHECK/check/measure")]
    releases = [r["seq"] for r in records if r.get("kind") == "step_start"
                and r["step"].endswith("RESTACK/release")]
    assert len(releases) == len(restacks)
    for seq in releases:
        last = max((c for c in checks if c["seq"] < seq), key=lambda c: c["seq"])
        assert last["result"]["max_abs"] < AIM
    # the grip's push was undone by each restack's correction, from what GRASP_ERROR measured
    pushes = [r for r in records if r.get("kind") == "grip_push"]
    assert len(pushes) == len(restacks)
    assert any(abs(p) > 0.01 * INCH for r in pushes for p in r["push"])
