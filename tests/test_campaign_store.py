"""The campaign results store: rows survive, a second writer is refused."""

from __future__ import annotations

import subprocess
import sys

import pytest

from planexec.campaign.store import CampaignMeta, Store
from planexec.errors import CampaignError


def _row(key: str, idx: int) -> dict[str, object]:
    return {"key": key, "idx": idx, "campaign_id": "c", "plan": "stack", "params": {"top": "A"},
            "seed": idx, "status": "succeeded", "outcome": "a", "loops": {"feedback": 2}}


def test_rows_round_trip_in_campaign_order(tmp_path):
    with Store.open(tmp_path, write=True) as s:
        s.set_meta(CampaignMeta("c", {"plans": ["stack"]}, "2026-01-01", "0.1", 2))
        s.add(_row("k2", 1))
        s.add(_row("k1", 0))
    with Store.open(tmp_path) as r:
        assert [t["key"] for t in r.trials()] == ["k1", "k2"]
        assert r.trials()[0]["params"] == {"top": "A"}
        assert r.meta().total == 2


def test_a_second_writer_is_refused_naming_the_holder(tmp_path):
    with Store.open(tmp_path, write=True):
        code = ("import sys; from planexec.campaign.store import Store\n"
                "from planexec.errors import CampaignError\n"
                f"try:\n    Store.open({str(tmp_path)!r}, write=True)\n"
                "except CampaignError as e:\n    print(e); sys.exit(3)\n")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 3
    assert "another campaign is writing this store" in out.stdout


def test_a_committed_row_survives_a_killed_writer(tmp_path):
    code = ("import os; from planexec.campaign.store import Store\n"
            f"s = Store.open({str(tmp_path)!r}, write=True)\n"
            "s.add({'key': 'k', 'idx': 0, 'campaign_id': 'c', 'plan': 'p', 'params': {},\n"
            "       'seed': 0, 'status': 'failed'})\n"
            "os.kill(os.getpid(), 9)\n")
    subprocess.run([sys.executable, "-c", code], check=False)
    with Store.open(tmp_path) as r:
        assert r.keys() == {"k"}
    with Store.open(tmp_path, write=True):  # the dead writer's lock is gone with it
        pass


def test_reading_a_folder_with_no_store_is_a_clear_error(tmp_path):
    with pytest.raises(CampaignError, match="no campaign results here"):
        Store.open(tmp_path)


def test_a_reader_of_a_store_whose_writer_has_made_no_table_yet_sees_it_empty(tmp_path):
    import sqlite3

    sqlite3.connect(tmp_path / "results.sqlite").close()  # the file, no table yet
    with Store.open(tmp_path) as r:
        assert (r.meta(), r.count(), r.trials(), r.keys()) == (None, 0, [], set())
