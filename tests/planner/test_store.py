"""Run store: durability, idempotency and resume lookups."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from touchpath.planner.store import RunStore, StoreError


def _new_run(store: RunStore, run_id: str = "r1") -> None:
    store.create_run(
        run_id,
        cell="c",
        task="part_extraction",
        method="proposed",
        seed=3,
        noise_sigma=0.0,
        max_attempts=20,
        job={"task": "part_extraction"},
    )


def test_records_survive_sigkill_of_the_writer(tmp_path: Path) -> None:
    """Every record committed before a SIGKILL of the writing process is there afterwards."""
    db = tmp_path / "s.sqlite3"
    script = textwrap.dedent(
        f"""
        import os, signal
        from touchpath.planner.store import RunStore
        s = RunStore({str(db)!r})
        s.create_run("r1", cell="c", task="t", method="proposed", seed=1, noise_sigma=0.0,
                     max_attempts=20, job={{}})
        for k in range(1, 51):
            s.record_trajectory("r1", k, f"r1-{{k}}", {{"attempt": k}})
            s.record_result("r1", k, f"r1-{{k}}", "contact", {{"attempt": k}})
            s.save_state("r1", k, {{"attempt": k}})
        print("written", flush=True)
        os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert b"written" in proc.stdout
    with RunStore(db) as store:
        assert len(store.trajectories("r1")) == 50
        assert len(store.results("r1")) == 50
        assert store.latest_state("r1") == {"attempt": 50}
        assert store.get_run("r1").status == "running"


def test_duplicate_result_keeps_the_first(tmp_path: Path) -> None:
    """Results are idempotent by trajectory id: a re-delivered result does not overwrite."""
    with RunStore(tmp_path / "s.sqlite3") as store:
        _new_run(store)
        store.record_trajectory("r1", 1, "t1", {"a": 1})
        store.record_result("r1", 1, "t1", "contact", {"first": True})
        store.record_result("r1", 1, "t1", "reached", {"first": False})
        assert store.get_result("t1") == {"first": True}
        assert len(store.results("r1")) == 1


def test_unknown_run_error_lists_recent_runs(tmp_path: Path) -> None:
    """Asking for a run that does not exist names the store and the runs it does hold."""
    with RunStore(tmp_path / "s.sqlite3") as store:
        _new_run(store, "abc123")
        with pytest.raises(StoreError, match="abc123"):
            store.get_run("zzz")
        assert store.get_run("abc").run_id == "abc123"


def test_creating_an_existing_run_fails(tmp_path: Path) -> None:
    """A run id is never reused silently."""
    with RunStore(tmp_path / "s.sqlite3") as store:
        _new_run(store)
        with pytest.raises(StoreError, match="already exists"):
            _new_run(store)


def test_contacts_view_holds_only_contact_results(tmp_path: Path) -> None:
    """The contacts view is derived from results with outcome 'contact'."""
    with RunStore(tmp_path / "s.sqlite3") as store:
        _new_run(store)
        for k, outcome in enumerate(["contact", "contact", "reached"], start=1):
            store.record_trajectory("r1", k, f"t{k}", {})
            store.record_result("r1", k, f"t{k}", outcome, {})
        rows = store._db.execute("SELECT attempt FROM contacts ORDER BY attempt").fetchall()
        assert [r[0] for r in rows] == [1, 2]


def test_nan_is_refused_by_the_store(tmp_path: Path) -> None:
    """A NaN in a payload raises instead of being written as invalid JSON."""
    with RunStore(tmp_path / "s.sqlite3") as store:
        _new_run(store)
        with pytest.raises(ValueError):
            store.save_state("r1", 1, {"x": float("nan")})


def test_store_path_follows_the_environment(tmp_path: Path, monkeypatch) -> None:
    """TOUCHPATH_STORE selects the store file."""
    monkeypatch.setenv("TOUCHPATH_STORE", str(tmp_path / "x" / "y.sqlite3"))
    with RunStore() as store:
        assert store.path == tmp_path / "x" / "y.sqlite3"
    assert os.path.exists(tmp_path / "x" / "y.sqlite3")
