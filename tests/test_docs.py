"""Docs that are tested: every YAML snippet in README.md and docs/*.md is extracted and
checked: a plan (``plan:`` and ``steps:``) is loaded as ``planexec validate`` would, a
campaign file as ``planexec campaign run`` would; a line ``<!-- check: stubs a b -->``
before the block writes trivial plans ``a`` and ``b`` beside it first (for an example
that calls plans it does not show), and ``<!-- check: run ARGS -->`` also runs it on test
doubles (``planexec run FILE --hardware none ARGS``) and expects exit 0. A YAML block that
is none of these is a failure: every example must be one a user can try."""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import pytest

from planexec.cli import main
from planexec.yamlio import load_yaml

ROOT = Path(__file__).resolve().parent.parent
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
MARK = re.compile(r"<!--\s*check:\s*(\w+)\s*(.*?)\s*-->")


@dataclass(frozen=True)
class Snippet:
    doc: Path
    line: int
    text: str
    mark: tuple[str, str] | None

    @property
    def id(self) -> str:
        return f"{self.doc.name}:{self.line}"


def snippets() -> list[Snippet]:
    """Every ```yaml block of the docs, with the check mark on the line before it."""
    out = []
    for doc in DOCS:
        lines = doc.read_text(encoding="utf-8").splitlines()
        i = 0
        while i < len(lines):
            if lines[i].strip() == "```yaml":
                end = next(j for j in range(i + 1, len(lines)) if lines[j].strip() == "```")
                m = MARK.search(lines[i - 1]) if i else None
                out.append(Snippet(doc, i + 2, "\n".join(lines[i + 1:end]) + "\n",
                                   (m.group(1), m.group(2)) if m else None))
                i = end
            i += 1
    return out


SNIPPETS = snippets()


def test_the_docs_have_yaml_examples():
    assert len(SNIPPETS) >= 5 and {s.doc.name for s in SNIPPETS} >= {"README.md", "plans.md"}


@pytest.mark.parametrize("snippet", SNIPPETS, ids=lambda s: s.id)
def test_every_yaml_example_in_the_docs_is_valid(snippet, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "example.yaml"
    path.write_text(snippet.text, encoding="utf-8")
    data, _ = load_yaml(path)
    kind, args = snippet.mark or ("", "")
    if kind == "stubs":
        for name in args.split():
            (tmp_path / f"{name}.yaml").write_text(
                f"plan: {name.upper()}\nsteps:\n  - skill: NOOP\n", encoding="utf-8")
    if isinstance(data, dict) and "plan" in data and "steps" in data:
        assert main(["validate", str(path)]) == 0, capsys.readouterr().err
        if kind == "run":
            code = main(["run", "-q", str(path), "--hardware", "none", *shlex.split(args)])
            assert code == 0, capsys.readouterr()
    elif isinstance(data, dict) and "plans" in data:
        from planexec.campaign.spec import load_campaign

        load_campaign(path)
    else:
        pytest.fail(f"{snippet.id}: a YAML example that is neither a plan nor a campaign "
                    "file (make it one a user can try)")


def _readme_sample() -> tuple[str, list[list[str]]]:
    """The command of the README's first section and its sample output, cut into the
    runs of lines between the ``...`` that elide the rest."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    head = re.search(r"^## What `(planexec run [^`]+)` shows$", text, re.M)
    assert head is not None, "README.md lost its sample-run section"
    block = text[head.end():].split("```\n", 2)[1]
    chunks: list[list[str]] = [[]]
    for line in block.splitlines():
        if line.strip() == "...":
            chunks.append([])
        else:
            chunks[-1].append(line)
    return head.group(1), chunks


def _wall(line: str) -> str:
    return re.sub(r"\d+\.\d s wall", "N s wall", line)  # the one figure a run may change


def test_the_readme_sample_output_is_what_the_command_prints(tmp_path, monkeypatch, capsys):
    """The README's sample is this run's own output (stderr's progress, then stdout's
    summary): the first and last lines exactly, and each run of lines between ``...`` as
    it comes, in order. A run that prints otherwise means the README must be updated."""
    command, chunks = _readme_sample()
    monkeypatch.chdir(tmp_path)  # the bundled plan is found from any folder
    assert main(shlex.split(command)[1:]) == 0
    cap = capsys.readouterr()
    printed = [_wall(line) for line in (cap.err + cap.out).splitlines()]
    assert printed[0] == chunks[0][0] and printed[-1] == _wall(chunks[-1][-1])
    at = 0
    for chunk in chunks:
        want = [_wall(line) for line in chunk]
        found = next((i for i in range(at, len(printed) - len(want) + 1)
                      if printed[i:i + len(want)] == want), None)
        assert found is not None, f"not printed (in this order): {want}\nprinted: {printed}"
        at = found + len(want)
