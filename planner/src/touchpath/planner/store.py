"""Durable run store: every job, trajectory, result and loop state, in SQLite (WAL).

The planner writes each record *before* it acts on it, so a planner killed at any point can
be restarted and resume the run from here. Payloads are stored as JSON text so that the store
can be read with the plain ``sqlite3`` shell. Contacts are not stored twice: they are the
results whose outcome is ``contact`` (view ``contacts``).

One ``RunStore`` belongs to one thread (sqlite3 connections are not shared across threads);
open another for another thread.
"""

from __future__ import annotations

import json
import os
import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import quote

DEFAULT_STORE = Path("runs") / "touchpath.sqlite3"
STORE_ENV = "TOUCHPATH_STORE"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    run_id       TEXT PRIMARY KEY,
    created_ns   INTEGER NOT NULL,
    updated_ns   INTEGER NOT NULL,
    cell         TEXT NOT NULL,
    task         TEXT NOT NULL,
    method       TEXT NOT NULL,
    seed         INTEGER NOT NULL,
    noise_sigma  REAL NOT NULL,
    max_attempts INTEGER NOT NULL,
    status       TEXT NOT NULL,
    job_json     TEXT NOT NULL,
    summary_json TEXT
);
CREATE TABLE IF NOT EXISTS trajectories (
    trajectory_id TEXT PRIMARY KEY,
    run_id        TEXT NOT NULL REFERENCES runs(run_id),
    attempt       INTEGER NOT NULL,
    sent_ns       INTEGER NOT NULL,
    message_json  TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS results (
    trajectory_id TEXT PRIMARY KEY REFERENCES trajectories(trajectory_id),
    run_id        TEXT NOT NULL REFERENCES runs(run_id),
    attempt       INTEGER NOT NULL,
    outcome       TEXT NOT NULL,
    received_ns   INTEGER NOT NULL,
    message_json  TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS loop_states (
    run_id     TEXT NOT NULL REFERENCES runs(run_id),
    step       INTEGER NOT NULL,
    stamp_ns   INTEGER NOT NULL,
    state_json TEXT NOT NULL,
    PRIMARY KEY (run_id, step)
);
CREATE TABLE IF NOT EXISTS events (
    run_id     TEXT NOT NULL REFERENCES runs(run_id),
    seq        INTEGER NOT NULL,
    stamp_ns   INTEGER NOT NULL,
    event_json TEXT NOT NULL,
    PRIMARY KEY (run_id, seq)
);
CREATE VIEW IF NOT EXISTS contacts AS
    SELECT run_id, attempt, trajectory_id, received_ns, message_json
    FROM results WHERE outcome = 'contact';
CREATE INDEX IF NOT EXISTS trajectories_by_run ON trajectories(run_id, attempt);
CREATE INDEX IF NOT EXISTS results_by_run ON results(run_id, attempt);
"""


class StoreError(RuntimeError):
    """A run store operation failed: unknown run, or a record that contradicts the store."""


@dataclass(frozen=True)
class RunRow:
    """One row of ``runs``: what was asked and how it ended (``summary`` once finished)."""

    run_id: str
    created_ns: int
    updated_ns: int
    cell: str
    task: str
    method: str
    seed: int
    noise_sigma: float
    max_attempts: int
    status: str
    job: dict[str, Any]
    summary: dict[str, Any] | None


def default_store_path() -> Path:
    """The store file: ``$TOUCHPATH_STORE`` if set, else ``runs/touchpath.sqlite3`` under cwd."""
    return Path(os.environ.get(STORE_ENV, str(DEFAULT_STORE)))


def _now() -> int:
    return time.time_ns()


def _dumps(obj: Any) -> str:
    # allow_nan=False: a NaN must never reach the store unnoticed (the protocol rejects them).
    return json.dumps(obj, allow_nan=False, separators=(",", ":"))


class RunStore:
    """SQLite run store in WAL mode with synchronous=FULL (a committed record survives a crash)."""

    def __init__(self, path: str | Path | None = None, *, readonly: bool = False) -> None:
        """Open (or create) the store at ``path``; ``readonly`` opens an existing one to read.

        Raises :class:`StoreError`, naming the file, when it cannot be used: a directory, not
        a SQLite database (garbage, truncated), not a run store, or read-only when writing.
        """
        self.path = Path(path) if path is not None else default_store_path()
        self.readonly = readonly
        if self.path.is_dir():
            raise StoreError(f"run store {self.path} is a directory, not a file")
        if readonly and not self.path.is_file():
            raise StoreError(f"no run store at {self.path}")
        try:
            self._db = self._open()
        except sqlite3.DatabaseError as exc:
            if "readonly" in str(exc):
                raise StoreError(f"run store {self.path} is read-only ({exc})") from exc
            raise StoreError(f"run store {self.path} is unusable: {exc}") from exc
        except OSError as exc:  # its folder cannot be made
            folder = exc.filename or self.path.parent
            raise StoreError(
                f"run store {self.path}: cannot create its folder {folder}: {exc.strerror or exc}"
            ) from exc

    def _open(self) -> sqlite3.Connection:
        if self.readonly:
            uri = f"file:{quote(str(self.path.resolve()))}?mode=ro"
            db = sqlite3.connect(uri, uri=True, timeout=10.0, isolation_level=None)
            try:
                found = db.execute(
                    "SELECT count(*) FROM sqlite_master WHERE type='table' AND name='runs'"
                ).fetchone()
                if not found[0]:
                    raise StoreError(f"{self.path} is not a touchpath run store (no runs table)")
            except BaseException:
                db.close()
                raise
            return db
        self.path.parent.mkdir(parents=True, exist_ok=True)
        db = sqlite3.connect(self.path, timeout=10.0, isolation_level=None)
        try:
            db.execute("PRAGMA journal_mode=WAL")
            db.execute("PRAGMA synchronous=FULL")
            db.execute("PRAGMA foreign_keys=ON")
            db.executescript(_SCHEMA)
            # An existing store opened from a read-only file only fails at its first write:
            # probe one now (rolled back), so a planner refuses to start instead.
            version = int(db.execute("PRAGMA user_version").fetchone()[0])
            db.execute("BEGIN IMMEDIATE")
            try:
                db.execute(f"PRAGMA user_version={version}")
            finally:
                db.execute("ROLLBACK")
        except BaseException:
            db.close()
            raise
        return db

    def close(self) -> None:
        """Close the connection; every record written so far is already durable."""
        self._db.close()

    def __enter__(self) -> RunStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- runs ---------------------------------------------------------------------------

    def create_run(
        self,
        run_id: str,
        *,
        cell: str,
        task: str,
        method: str,
        seed: int,
        noise_sigma: float,
        max_attempts: int,
        job: dict[str, Any],
    ) -> None:
        """Record a new job as run ``run_id`` with status ``running``; fails if it exists."""
        now = _now()
        try:
            self._db.execute(
                "INSERT INTO runs VALUES (?,?,?,?,?,?,?,?,?,?,?,NULL)",
                (
                    run_id,
                    now,
                    now,
                    cell,
                    task,
                    method,
                    seed,
                    noise_sigma,
                    max_attempts,
                    "running",
                    _dumps(job),
                ),
            )
        except sqlite3.IntegrityError as exc:
            raise StoreError(f"run {run_id!r} already exists in {self.path}") from exc

    def set_status(self, run_id: str, status: str, summary: dict[str, Any] | None = None) -> None:
        """Set a run's status (running/reached/failed/error/interrupted) and final summary."""
        cur = self._db.execute(
            "UPDATE runs SET status=?, updated_ns=?, summary_json=COALESCE(?, summary_json) "
            "WHERE run_id=?",
            (status, _now(), None if summary is None else _dumps(summary), run_id),
        )
        if cur.rowcount != 1:
            raise StoreError(self._unknown(run_id))

    def get_run(self, run_id: str) -> RunRow:
        """The run ``run_id``; a unique prefix of the id is accepted too."""
        rows = self._db.execute(
            "SELECT * FROM runs WHERE run_id=? OR run_id LIKE ? ORDER BY run_id=? DESC",
            (run_id, run_id.replace("%", "") + "%", run_id),
        ).fetchall()
        if not rows:
            raise StoreError(self._unknown(run_id))
        if len(rows) > 1 and rows[0][0] != run_id:
            ids = ", ".join(r[0] for r in rows[:5])
            raise StoreError(f"run id prefix {run_id!r} is ambiguous: {ids}")
        return _run_row(rows[0])

    def list_runs(self, limit: int = 50) -> list[RunRow]:
        """The newest ``limit`` runs, newest first."""
        rows = self._db.execute(
            "SELECT * FROM runs ORDER BY created_ns DESC LIMIT ?", (limit,)
        ).fetchall()
        return [_run_row(r) for r in rows]

    def _unknown(self, run_id: str) -> str:
        recent = [r.run_id for r in self.list_runs(5)]
        hint = f"; recent runs: {', '.join(recent)}" if recent else "; the store holds no runs"
        return f"no run {run_id!r} in {self.path}{hint}"

    # -- trajectories and results --------------------------------------------------------

    def record_trajectory(
        self, run_id: str, attempt: int, trajectory_id: str, message: dict[str, Any]
    ) -> None:
        """Store a trajectory before it is sent; re-recording the same id is a no-op."""
        self._db.execute(
            "INSERT OR IGNORE INTO trajectories VALUES (?,?,?,?,?)",
            (trajectory_id, run_id, attempt, _now(), _dumps(message)),
        )

    def record_result(
        self, run_id: str, attempt: int, trajectory_id: str, outcome: str, message: dict[str, Any]
    ) -> None:
        """Store a result before the planner acts on it; a duplicate for the same id is ignored.

        Results are idempotent by trajectory id: the first one recorded is the one that counts.
        """
        self._db.execute(
            "INSERT OR IGNORE INTO results VALUES (?,?,?,?,?,?)",
            (trajectory_id, run_id, attempt, outcome, _now(), _dumps(message)),
        )

    def get_result(self, trajectory_id: str) -> dict[str, Any] | None:
        """The stored result message for ``trajectory_id``, or None if none arrived yet."""
        row = self._db.execute(
            "SELECT message_json FROM results WHERE trajectory_id=?", (trajectory_id,)
        ).fetchone()
        return None if row is None else dict(json.loads(row[0]))

    def trajectories(self, run_id: str) -> list[dict[str, Any]]:
        """All trajectory messages of a run, in attempt order."""
        rows = self._db.execute(
            "SELECT message_json FROM trajectories WHERE run_id=? ORDER BY attempt", (run_id,)
        ).fetchall()
        return [dict(json.loads(r[0])) for r in rows]

    def results(self, run_id: str) -> list[dict[str, Any]]:
        """All result messages of a run, in attempt order."""
        rows = self._db.execute(
            "SELECT message_json FROM results WHERE run_id=? ORDER BY attempt", (run_id,)
        ).fetchall()
        return [dict(json.loads(r[0])) for r in rows]

    # -- loop state and events -----------------------------------------------------------

    def save_state(self, run_id: str, step: int, state: dict[str, Any]) -> None:
        """Store the correction loop's state after ``step``; the latest step is the resume point."""
        self._db.execute(
            "INSERT OR REPLACE INTO loop_states VALUES (?,?,?,?)",
            (run_id, step, _now(), _dumps(state)),
        )
        self._db.execute("UPDATE runs SET updated_ns=? WHERE run_id=?", (_now(), run_id))

    def latest_state(self, run_id: str) -> dict[str, Any] | None:
        """The newest saved loop state of a run, or None if the run never got that far."""
        row = self._db.execute(
            "SELECT state_json FROM loop_states WHERE run_id=? ORDER BY step DESC LIMIT 1",
            (run_id,),
        ).fetchone()
        return None if row is None else dict(json.loads(row[0]))

    def states(self, run_id: str) -> list[dict[str, Any]]:
        """Every saved loop state of a run, oldest first."""
        rows = self._db.execute(
            "SELECT state_json FROM loop_states WHERE run_id=? ORDER BY step", (run_id,)
        ).fetchall()
        return [dict(json.loads(r[0])) for r in rows]

    def append_event(self, run_id: str, event: dict[str, Any]) -> int:
        """Append a progress event to the run's journal; returns its sequence number."""
        row = self._db.execute(
            "SELECT COALESCE(MAX(seq), -1) + 1 FROM events WHERE run_id=?", (run_id,)
        ).fetchone()
        seq = int(row[0])
        self._db.execute(
            "INSERT INTO events VALUES (?,?,?,?)", (run_id, seq, _now(), _dumps(event))
        )
        return seq

    def events(self, run_id: str) -> list[dict[str, Any]]:
        """The run's progress events, oldest first."""
        rows = self._db.execute(
            "SELECT event_json FROM events WHERE run_id=? ORDER BY seq", (run_id,)
        ).fetchall()
        return [dict(json.loads(r[0])) for r in rows]


def _run_row(row: tuple[Any, ...]) -> RunRow:
    return RunRow(
        run_id=row[0],
        created_ns=row[1],
        updated_ns=row[2],
        cell=row[3],
        task=row[4],
        method=row[5],
        seed=row[6],
        noise_sigma=row[7],
        max_attempts=row[8],
        status=row[9],
        job=json.loads(row[10]),
        summary=None if row[11] is None else json.loads(row[11]),
    )
