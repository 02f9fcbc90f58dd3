"""One real STACK run for the viewer tests, made once per test session: the default
scene with the bundled stacking_trouble faults (lost window reads, a bumped bottom
cube), seed 1. Its trace has a guard failure at GRASP's approach (rule III: the square's
image corrections are not known) decided by the route at grasp.yaml:44, and faults."""

from __future__ import annotations

import atexit
import contextlib
import functools
import io
import json
import re
import shutil
import tempfile
from pathlib import Path
from typing import Any

from planexec.cli import main

FAULTS = Path(__file__).resolve().parents[1] / "planexec" / "data" / "faults" / \
    "stacking_trouble.yaml"


def run_cli(*argv: str) -> tuple[int, str, str]:
    """``planexec ARGV``: exit code, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


@functools.cache
def stack_run() -> dict[str, Any]:
    """``planexec run stack --faults stacking_trouble.yaml --seed 1`` with --trace,
    --html, --mcap and --record, in a folder removed when the session ends."""
    folder = Path(tempfile.mkdtemp(prefix="planexec-view-test-"))
    atexit.register(shutil.rmtree, folder, True)
    files = {"trace": folder / "run.jsonl", "html": folder / "run.html",
             "mcap": folder / "run.mcap", "record": folder / "rec"}
    # the scenario as found before item 17: the focus checks off (they change the path)
    code, out, err = run_cli("run", "stack", "--faults", str(FAULTS), "--seed", "1", "-q",
                             "-p", "focus_check=false", "-p", "focus_recheck=false",
                             "--trace", str(files["trace"]), "--html", str(files["html"]),
                             "--mcap", str(files["mcap"]), "--record", str(files["record"]))
    records = [json.loads(line) for line in
               files["trace"].read_text(encoding="utf-8").splitlines()]
    return {"code": code, "out": out, "err": err, "folder": folder, "records": records,
            **files}


def page_json(html: str) -> dict[str, Any]:
    """The data a replay page carries (its ``<script id="data">`` element)."""
    m = re.search(r'<script id="data" type="application/json">(.*?)</script>', html, re.S)
    assert m is not None, "no data element in the page"
    return json.loads(m.group(1))


def first(records: list[dict[str, Any]], kind: str, **match: Any) -> dict[str, Any]:
    """The first record of ``kind`` whose fields have the given values."""
    return next(r for r in records if r["kind"] == kind
                and all(r.get(k) == v for k, v in match.items()))
