"""Running a campaign into its folder: prepare, expand, run on an engine, commit every
finished trial at once; resume what is missing; rerun one trial.

The process that runs the campaign owns the folder: it holds the store's lock for the
whole campaign, writes every file (atomically: a temporary file renamed) and then the
trial's row, in that order, so a campaign killed at any moment has every row it
committed and the files those rows name. ``resume`` expands the campaign stored with
the results (not the campaign file, which may have changed) and runs the keys that
have no row.

Folder: ``results.sqlite`` (the store), ``campaign.yaml`` (the file as given),
``scenes/`` and ``faults/`` (what each trial ran on: ``rerun`` commands name them),
``trials/KEY/`` (report.json, trace.jsonl, crash.txt as kept).
"""

from __future__ import annotations

import datetime as dt
import json
import logging
import os
import shlex
import tempfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planexec.campaign.engines import check_engine, make_engine
from planexec.campaign.monitor import Progress, kind_of
from planexec.campaign.spec import LoadedCampaign, TrialJob, expand, load_campaign
from planexec.campaign.store import DB_NAME, CampaignMeta, Store, rows_frame
from planexec.errors import CampaignError

log = logging.getLogger(__name__)

CAMPAIGNS = Path("campaigns")
"""Where new campaign folders go by default (under the current folder)."""


@dataclass
class CampaignResult:
    """What a campaign (or a resume) did."""

    folder: Path
    campaign_id: str
    total: int
    ran: int
    """Trials run by this call (the others were finished before)."""
    counts: dict[str, int] = field(default_factory=dict)
    """Finished trials by kind (a-e, crash, timeout, -) over the whole campaign."""

    def trials(self) -> list[dict[str, Any]]:
        """Every finished trial's row, in campaign order."""
        with Store.open(self.folder) as store:
            return store.trials()

    def rows(self) -> Any:
        """The rows as a pandas DataFrame when pandas is installed, else dicts."""
        return rows_frame(self.trials())


# -------------------------------------------------------------------- files


def write_file(folder: Path, rel: str, text: str) -> None:
    """``text`` into ``folder/rel`` through a temporary file and a rename (a reader
    never sees half a file; a killed writer leaves at most a stray temporary)."""
    target = folder / rel
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _sweep(folder: Path) -> None:
    """Remove the temporary files a killed campaign may have left (``.NAME.xxxx``)."""
    for sub in ("scenes", "faults", "trials", "trials/*"):
        for tmp in folder.glob(f"{sub}/.*"):
            if tmp.is_file():
                tmp.unlink(missing_ok=True)


def new_folder(name: str, out: str | Path | None) -> Path:
    """``out`` (which must hold no campaign yet), or a new folder under ./campaigns/."""
    if out is not None:
        return Path(out)
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    base = CAMPAIGNS / f"{name}-{stamp}"
    folder, n = base, 1
    while folder.exists():
        n += 1
        folder = base.with_name(f"{base.name}-{n}")
    return folder


# -------------------------------------------------------------------- rerun commands


def rerun_command(job: TrialJob, params: Mapping[str, str], folder: Path) -> str:
    """The ``planexec run`` command that repeats the trial (paths absolute)."""
    root = folder.resolve()
    words = ["planexec"]
    for d in job.plan_dirs:
        words += ["--plans", d]
    for m in job.skills:
        words += ["--skills", m]
    from planexec.bundled import BUILTIN_PLANS

    plan = (Path(job.plan_path).stem if Path(job.plan_path).parent == BUILTIN_PLANS
            else job.plan_path)
    words += ["run", plan, "--seed", str(job.seed), "--scene", str(root / job.scene_file)]
    if job.fault_file:
        words += ["--faults", str(root / job.fault_file)]
    if job.policy:
        words += ["--policy", job.policy]
    for k, v in params.items():
        words += ["-p", f"{k}={v}"]
    return shlex.join(words)


# -------------------------------------------------------------------- running


def _engine_options(prepared: Mapping[str, Any], engine: str | None, workers: int | None,
                    address: str | None) -> tuple[str, int | None, str | None]:
    return (engine or prepared.get("engine") or "local",
            workers or prepared.get("workers"), address or prepared.get("address"))


def _finish(store: Store, folder: Path, job: TrialJob, result: Mapping[str, Any]) -> dict:
    """Write a finished trial's files, then commit its row (in that order)."""
    for rel, text in result.get("files", {}).items():
        write_file(folder, rel, text)
    row = dict(result["row"])
    row["rerun"] = rerun_command(job, row.get("params") or job.params, folder)
    row["finished_at"] = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
    store.add(row)
    return row


def _execute(store: Store, folder: Path, jobs: list[TrialJob], *, total: int, done: int,
             counts: dict[str, int], engine: str, workers: int | None,
             address: str | None, quiet: bool) -> tuple[int, dict[str, int]]:
    progress = Progress(total, done=done, quiet=quiet, counts=counts)
    ran = 0
    eng = make_engine(engine, workers=workers, address=address) if jobs else None
    try:
        if eng is not None:
            for job, result in eng.run(jobs):
                row = _finish(store, folder, job, result)
                ran += 1
                progress.update(row)
    except KeyboardInterrupt:
        progress.say(f"stopped: {progress.done} of {total} trials done; "
                     f"planexec campaign resume {folder} runs the rest")
        raise
    finally:
        progress.close()
        if eng is not None:
            eng.close()
    return ran, progress.counts


def _counts(rows: Iterable[Mapping[str, Any]]) -> dict[str, int]:
    out: dict[str, int] = {}
    for r in rows:
        k = kind_of(dict(r))
        out[k] = out.get(k, 0) + 1
    return out


def run_campaign(campaign: str | Path | Mapping[str, Any] | LoadedCampaign, *,
                 out: str | Path | None = None, workers: int | None = None,
                 engine: str | None = None, address: str | None = None,
                 quiet: bool = False) -> CampaignResult:
    """Run a campaign file (a path, the file's contents as a dict, or a loaded campaign)
    into ``out`` (default: a new folder under ./campaigns/); ``workers``, ``engine``,
    ``address`` override the campaign's."""
    from planexec import __version__

    if isinstance(campaign, Mapping):
        from planexec.campaign.spec import campaign_from_data
        from planexec.yamlio import Marks

        loaded = campaign_from_data(dict(campaign), Marks("<campaign dict>"), Path.cwd(),
                                    default_name="campaign")
    elif isinstance(campaign, LoadedCampaign):
        loaded = campaign
    else:
        loaded = load_campaign(campaign)
    prepared = json.loads(json.dumps(loaded.prepared))  # exactly what resume reads
    kind, n, addr = _engine_options(prepared, engine, workers, address)
    check_engine(kind, addr)
    folder = new_folder(loaded.name, out)
    if folder.is_dir() and any(folder.iterdir()) and not (folder / DB_NAME).exists():
        raise CampaignError("this folder is not empty and holds no campaign: use another "
                            "--out", file=str(folder))
    with Store.open(folder, write=True) as store:
        if store.meta() is not None or store.count():
            raise CampaignError("this folder already holds a campaign: planexec campaign "
                                f"resume {folder} runs what it is missing; or use another "
                                "--out", file=str(folder))
        stamp = dt.datetime.now(dt.UTC)
        campaign_id = f"{loaded.name}-{stamp.strftime('%Y%m%dT%H%M%S')}"
        for rel, text in loaded.files.items():
            write_file(folder, rel, text)
        if loaded.text is not None:
            write_file(folder, "campaign.yaml", loaded.text)
        jobs = expand(prepared, campaign_id, folder)
        store.set_meta(CampaignMeta(campaign_id, prepared,
                                    stamp.isoformat(timespec="seconds"), __version__,
                                    len(jobs)))
        ran, counts = _execute(store, folder, jobs, total=len(jobs), done=0, counts={},
                               engine=kind, workers=n, address=addr, quiet=quiet)
    return CampaignResult(folder, campaign_id, len(jobs), ran, counts)


def resume_campaign(folder: str | Path, *, workers: int | None = None,
                    engine: str | None = None, address: str | None = None,
                    retry: bool = False, quiet: bool = False) -> CampaignResult:
    """Run the trials of the campaign in ``folder`` that have no row yet (and, with
    ``retry``, again those that crashed or timed out)."""
    from planexec import __version__

    root = Path(folder)
    if engine is not None or address is not None:
        check_engine(engine or "local", address)
    if not (root / DB_NAME).is_file():
        raise CampaignError(f"no campaign here ({DB_NAME} missing)", file=str(root))
    with Store.open(root, write=True) as store:
        meta = store.meta()
        if meta is None:
            raise CampaignError("this folder's campaign never started (no campaign "
                                "recorded): run it again with planexec campaign run",
                                file=str(root))
        if meta.version != __version__:
            log.warning("%s was started by planexec %s, this is %s", root, meta.version,
                        __version__)
        _sweep(root)
        jobs = expand(meta.spec, meta.campaign_id, root)
        rows = store.trials()
        if retry:
            rows = [r for r in rows if r["status"] not in ("crash", "timeout")]
        done = {r["key"] for r in rows}
        todo = [j for j in jobs if j.key not in done]
        kind, n, addr = _engine_options(meta.spec, engine, workers, address)
        ran, counts = _execute(store, root, todo, total=len(jobs), done=len(jobs) - len(todo),
                               counts=_counts(rows), engine=kind, workers=n, address=addr,
                               quiet=quiet)
    return CampaignResult(root, meta.campaign_id, len(jobs), ran, counts)


def find_job(folder: str | Path, key: str) -> TrialJob:
    """The trial ``key`` of the campaign in ``folder`` (unique key prefixes work)."""
    with Store.open(folder) as store:
        meta = store.meta()
    if meta is None:
        raise CampaignError("no campaign recorded here", file=str(folder))
    jobs = [j for j in expand(meta.spec, meta.campaign_id, Path(folder)) if
            j.key.startswith(key)]
    if len(jobs) != 1:
        raise CampaignError(f"{'no' if not jobs else 'more than one'} trial with key {key!r}",
                            file=str(folder))
    return jobs[0]


def rerun_trial(folder: Path, key: str, *, record_dir: Path) -> dict[str, Any]:
    """Run the stored trial ``key`` of the campaign in ``folder`` again, here, recording
    the frames it looked at into ``record_dir`` (as ``planexec run --record``: one PNG
    per feedback measurement and run.gif); return its report dict.

    Same plan, parameters (the family's draws included), scene, faults and seed as the
    campaign's trial, so the same result. Nothing in ``folder`` changes.
    """
    import yaml

    from planexec.campaign.worker import _policy
    from planexec.recording import Recorder
    from planexec.session import Attachments, run_trial

    job = find_job(folder, key)
    with Store.open(folder) as store:
        row = next((r for r in store.trials() if r["key"] == job.key), None)
    params = dict(row["params"]) if row is not None and row.get("params") else dict(job.params)
    scene_path = Path(folder) / job.scene_file
    if job.family_data is not None and not scene_path.is_file():
        from planexec.campaign.worker import _family

        text = _family(json.dumps(job.family_data, sort_keys=True)).draw(
            job.scene_seed if job.scene_seed is not None else job.seed).scene_text()
    else:
        text = scene_path.read_text(encoding="utf-8") if scene_path.is_file() else (
            job.scene_text or "")
    recorder: list[Any] = []

    def attach(rig: Any) -> Attachments:
        recorder.append(Recorder(record_dir, rig.simulator.truth.frame))
        return Attachments(sinks=recorder)

    try:
        trial = run_trial(job.plan_path, scene=yaml.safe_load(text), faults=job.fault_spec,
                          seed=job.seed, params=params, policy=_policy(job.policy),
                          library_dirs=job.plan_dirs,
                          scene_label=str(Path(job.folder) / job.scene_file), attach=attach)
    except BaseException:
        for r in recorder:
            r.discard()
        raise
    return trial.data


__all__ = ["CampaignResult", "find_job", "rerun_command", "rerun_trial", "resume_campaign",
           "run_campaign"]
