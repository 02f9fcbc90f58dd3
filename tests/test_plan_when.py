"""`when:` conditions: a feedback loop's correction runs only while the error is
above the threshold (thesis 5.2 e), and a bad condition is a load error."""

from __future__ import annotations

from pathlib import Path

import pytest
from exec_support import kinds, load, run

from planexec.errors import PlanError

LOOP = """
plan: FEEDBACK
params:
  threshold: {type: length, default: "0.1 in"}
steps:
  - id: feedback
    loop:
      until: "err.max_abs < threshold"
      max: 6
      steps:
        - {id: measure, skill: MEASURE_TEST, args: {start: "0.5 in", factor: 0.3}, save: err}
        - {id: correct, skill: NOOP, when: "err.max_abs >= threshold"}
"""


def test_correction_is_skipped_once_the_error_is_small(tmp_path: Path) -> None:
    report, records, _ = run(load(tmp_path, LOOP))
    assert report.ok
    ran = [r["step"] for r in kinds(records, "step_start")]
    skipped = [r["step"] for r in kinds(records, "step_skipped")]
    # errors 0.5, 0.15, 0.045 in: corrections after the first two, none after the third
    assert sum(s.endswith("/correct") for s in ran) == 2
    assert len(skipped) == 1 and skipped[0].endswith("/feedback/correct")


@pytest.mark.parametrize("when, message", [
    ("erro.max_abs > 0", "erro"),
    ("err.max_abs >", "invalid expression"),
])
def test_bad_when_is_a_load_error(tmp_path: Path, when: str, message: str) -> None:
    text = LOOP.replace('"err.max_abs >= threshold"', f'"{when}"')
    with pytest.raises(PlanError) as info:
        load(tmp_path, text)
    assert info.value.line == 11
    assert message in str(info.value)
