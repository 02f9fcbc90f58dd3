"""A campaign's results store: one SQLite database in the campaign's folder.

Every finished trial is one row, committed the moment it is written (WAL journal), so
a campaign killed at any moment (even SIGKILL) keeps every trial it finished and
``resume`` runs only the keys that are missing. One writer at a time: :meth:`Store.open`
for writing takes an advisory lock on ``DIR/store.lock`` and a second writer gets a
:class:`~planexec.errors.CampaignError` naming the process that holds it; readers
(reports, compare) need no lock.

SQLite rather than DuckDB: it is in the standard library, commits a row in well under
a millisecond with WAL, and survives a killed writer by design; the report reads a few
thousand rows, where a columnar engine buys nothing.
"""

from __future__ import annotations

import json
import os
import sqlite3
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planexec.errors import CampaignError

DB_NAME = "results.sqlite"
LOCK_NAME = "store.lock"
SCHEMA_VERSION = 1

_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("key", "TEXT PRIMARY KEY", "a stable id of the trial (plan, params, scene or family "
     "and scene seed, faults, seed): what resume compares"),
    ("idx", "INTEGER NOT NULL", "the trial's position in the campaign's expansion (0, 1...)"),
    ("campaign_id", "TEXT NOT NULL", "the campaign's id"),
    ("plan", "TEXT NOT NULL", "the plan as the campaign names it (bundled name or path)"),
    ("params", "TEXT NOT NULL", "JSON object of the -p values"),
    ("scene", "TEXT", "the scene file, when the trial ran on a file (else NULL)"),
    ("family", "TEXT", "the scene family, when the scene was drawn (else NULL)"),
    ("scene_seed", "INTEGER", "the seed the family drew the scene from"),
    ("faults", "TEXT", "the fault set's name (a file, or template x trigger); NULL: none"),
    ("fault_spec", "TEXT", "JSON of the fault file the trial ran with (NULL: none)"),
    ("seed", "INTEGER NOT NULL", "the run's --seed"),
    ("status", "TEXT NOT NULL", "succeeded / failed / aborted / crash / timeout"),
    ("outcome", "TEXT", "a-e, the evaluator's result kind; NULL when none (crash, no goal)"),
    ("outcome_reason", "TEXT", "the evaluator's one-line reason"),
    ("true_error_in", "REAL", "max(|dx|, |dy|) of the true final error, inches"),
    ("true_error_x_in", "REAL", "the true final error along table x, inches"),
    ("true_error_y_in", "REAL", "the true final error along table y, inches"),
    ("believed_error_in", "REAL", "max(|dx|, |dy|) of the plan's last measurement, inches"),
    ("loops", "TEXT", "JSON object: feedback loop (step path) -> iterations of its last run"),
    ("loop_iterations", "INTEGER", "all feedback-loop iterations of the run"),
    ("skill_calls", "INTEGER", "skill calls the run made"),
    ("sim_s", "REAL", "simulated seconds"),
    ("wall_s", "REAL", "wall seconds of the trial (the only timing column)"),
    ("faults_injected", "TEXT", "JSON list of the faults that fired (kind, command, time...)"),
    ("root_code", "TEXT", "the failure chain's root cause code; NULL when it succeeded"),
    ("root_message", "TEXT", "the root cause's message"),
    ("report_path", "TEXT", "the trial's report JSON, relative to the campaign folder"),
    ("trace_path", "TEXT", "the trial's trace, relative to the campaign folder"),
    ("rerun", "TEXT", "the planexec run command that repeats this trial"),
    ("finished_at", "TEXT", "ISO time the row was written (wall clock)"),
)
"""The ``trials`` table: (name, SQL type, what it holds)."""

TRIAL_COLUMNS: dict[str, str] = {n: t for n, t, _ in _COLUMNS}
COLUMN_DOCS: dict[str, str] = {n: d for n, _, d in _COLUMNS}

JSON_COLUMNS = frozenset({"params", "fault_spec", "loops", "faults_injected"})


@dataclass(frozen=True)
class CampaignMeta:
    """The ``campaign`` table's one row: what was asked for."""

    campaign_id: str
    spec: dict[str, Any]
    """The campaign file as validated (JSON), expanded trials are derived from it."""
    created: str
    version: str
    total: int
    """How many trials the campaign expands to."""


class Store:
    """One campaign's results: ``Store.open(dir, write=True)`` to add trials."""

    def __init__(self, folder: Path, conn: sqlite3.Connection, lock_fd: int | None) -> None:
        self.folder = folder
        self._conn = conn
        self._lock_fd = lock_fd

    # ------------------------------------------------------------ opening
    @classmethod
    def open(cls, folder: str | Path, *, write: bool = False) -> Store:
        """The store in ``folder`` (created when writing). Writing takes the lock; a
        second writer is refused with the holder's pid."""
        root = Path(folder)
        db = root / DB_NAME
        lock_fd = None
        if write:
            root.mkdir(parents=True, exist_ok=True)
            lock_fd = _lock(root / LOCK_NAME)
        elif not db.exists():
            raise CampaignError(f"no campaign results here ({DB_NAME} missing)",
                                file=str(root))
        try:
            conn = sqlite3.connect(db, timeout=30.0, isolation_level=None)
            conn.row_factory = sqlite3.Row
            if write:
                conn.execute("PRAGMA journal_mode=WAL")
                conn.execute("PRAGMA synchronous=NORMAL")
                _create(conn)
        except sqlite3.DatabaseError as exc:
            if lock_fd is not None:
                os.close(lock_fd)
            raise CampaignError(f"not a campaign results store: {exc}", file=str(db)) from None
        return cls(root, conn, lock_fd)

    def close(self) -> None:
        self._conn.close()
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------ the campaign
    def set_meta(self, meta: CampaignMeta) -> None:
        """Record what the campaign asks for (once; a resume checks it is the same)."""
        self._conn.execute(
            "INSERT OR REPLACE INTO campaign (id, spec, created, version, total) "
            "VALUES (?, ?, ?, ?, ?)",
            (meta.campaign_id, json.dumps(meta.spec, sort_keys=True), meta.created,
             meta.version, meta.total))

    def meta(self) -> CampaignMeta | None:
        rows = self._read("SELECT * FROM campaign LIMIT 1")
        row = rows[0] if rows else None
        if row is None:
            return None
        return CampaignMeta(row["id"], json.loads(row["spec"]), row["created"],
                            row["version"], row["total"])

    # ------------------------------------------------------------ trials
    def add(self, row: Mapping[str, Any]) -> None:
        """Commit one finished trial (JSON columns given as Python values)."""
        unknown = set(row) - set(TRIAL_COLUMNS)
        if unknown:
            raise ValueError(f"unknown trial columns: {', '.join(sorted(unknown))}")
        names = list(row)
        values = [json.dumps(row[n], sort_keys=True) if n in JSON_COLUMNS
                  and row[n] is not None else row[n] for n in names]
        self._conn.execute(
            f"INSERT OR REPLACE INTO trials ({', '.join(names)}) "
            f"VALUES ({', '.join('?' for _ in names)})", values)

    def keys(self) -> set[str]:
        """Keys of the trials already finished (what ``resume`` skips)."""
        return {r[0] for r in self._read("SELECT key FROM trials")}

    def trials(self) -> list[dict[str, Any]]:
        """Every finished trial as a dict, in campaign order (JSON columns decoded)."""
        rows = self._read("SELECT * FROM trials ORDER BY idx")
        return [_decode(r) for r in rows]

    def count(self) -> int:
        rows = self._read("SELECT COUNT(*) FROM trials")
        return int(rows[0][0]) if rows else 0

    def _read(self, sql: str) -> list[sqlite3.Row]:
        """Rows of a query; none while a writer that just created the file has not made
        its tables yet (a reader polling a campaign that is starting)."""
        try:
            return self._conn.execute(sql).fetchall()
        except sqlite3.OperationalError as exc:
            if "no such table" in str(exc):
                return []
            raise


def _decode(row: sqlite3.Row) -> dict[str, Any]:
    out = dict(row)
    for n in JSON_COLUMNS:
        if out.get(n) is not None:
            out[n] = json.loads(out[n])
    return out


def _create(conn: sqlite3.Connection) -> None:
    cols = ", ".join(f"{n} {t}" for n, t in TRIAL_COLUMNS.items())
    conn.execute(f"CREATE TABLE IF NOT EXISTS trials ({cols})")
    conn.execute("CREATE TABLE IF NOT EXISTS campaign (id TEXT PRIMARY KEY, spec TEXT, "
                 "created TEXT, version TEXT, total INTEGER)")
    conn.execute(f"PRAGMA user_version={SCHEMA_VERSION}")


def _lock(path: Path) -> int:
    """An exclusive advisory lock on ``path`` held while the fd is open; refuses at once
    when another process holds it."""
    import fcntl

    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "another process"
        os.close(fd)
        raise CampaignError(f"another campaign is writing this store (pid {holder}); "
                            "wait for it or use another --out", file=str(path.parent)) from None
    os.ftruncate(fd, 0)
    os.pwrite(fd, str(os.getpid()).encode(), 0)
    return fd


def rows_frame(rows: Iterable[Mapping[str, Any]]) -> Any:
    """The rows as a pandas DataFrame if pandas is installed, else a list of dicts."""
    rows = list(rows)
    try:
        import pandas as pd
    except ImportError:
        return rows
    return pd.DataFrame(rows)


__all__ = ["COLUMN_DOCS", "DB_NAME", "LOCK_NAME", "TRIAL_COLUMNS", "CampaignMeta", "Store",
           "rows_frame"]
