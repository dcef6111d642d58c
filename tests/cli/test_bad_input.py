"""Bad input to the `touchpath` commands: one clear line on stderr, exit code 2, no traceback.

Each row runs the real command in a process of its own, from a scratch folder holding the
files below (relative paths are resolved there, on the user's side). None of the rows needs a
planner or a simulator: each one must be refused before anything goes on the bus.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import stat
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from touchpath.planner.store import RunStore

REPO = Path(__file__).resolve().parents[2]
WALL = REPO / "tests" / "integration" / "data" / "wall"


@dataclass(frozen=True)
class Row:
    """One bad input: the arguments after `touchpath` and a word the line must contain."""

    name: str
    argv: tuple[str, ...]
    says: str


ROWS = [
    Row("run: nonexistent scene", ("run", "no_such_scene"), "unknown scene"),
    Row("run: nonexistent task file", ("run", "missing/task.json"), "does not exist"),
    Row("run: invalid JSON", ("run", "bad_json.json"), "not valid JSON"),
    Row("run: missing field", ("run", "no_control_points.json"), "control_points: Field required"),
    Row("run: NaN in a pose", ("run", "nan_pose.json"), "finite"),
    Row("run: 1e300 coordinate", ("run", "huge_coordinate.json"), "out of range"),
    Row("run: non-unit quaternion", ("run", "long_quaternion.json"), "unit norm"),
    Row("run: --noise -1", ("run", "good.json", "--noise", "-1"), "--noise: must be >= 0"),
    Row("run: --noise nan", ("run", "good.json", "--noise", "nan"), "--noise: must be a finite"),
    Row("run: --noise word", ("run", "good.json", "--noise", "loud"), "not a number"),
    Row("run: --max-attempts 0", ("run", "good.json", "--max-attempts", "0"), "must be >= 1"),
    Row("run: --seed -3", ("run", "good.json", "--seed", "-3"), "--seed: must be >= 0"),
    Row("run: --timeout 0", ("run", "good.json", "--timeout", "0"), "--timeout: must be > 0"),
    Row("run: --timeout inf", ("run", "good.json", "--timeout", "inf"), "finite"),
    Row("run: --wait 0", ("run", "good.json", "--wait", "0"), "--wait: must be > 0"),
    Row("run: --wait nan", ("run", "good.json", "--wait", "nan"), "finite"),
    Row("run: --method other", ("run", "good.json", "--method", "magic"), "invalid choice"),
    Row("run: bad cell name", ("run", "good.json", "--cell", "a/b"), "cell name"),
    Row("run: port out of range", ("run", "good.json", "--port", "70000"), "port number"),
    Row("run: bad endpoint", ("run", "good.json", "--connect", "nonsense"), "zenoh"),
    Row("run: task and --resume", ("run", "good.json", "--resume", "r1"), "not both"),
    Row("runs: no store", ("runs", "--store", "none.sqlite3"), "no run store"),
    Row("runs: corrupted store", ("runs", "--store", "garbage.sqlite3"), "not a database"),
    Row("runs: truncated store", ("runs", "--store", "truncated.sqlite3"), "malformed"),
    Row("runs: directory as store", ("runs", "--store", "."), "is a directory"),
    Row("runs: --limit 0", ("runs", "--store", "good.sqlite3", "--limit", "0"), "must be >= 1"),
    Row("report: unknown run id", ("report", "nope", "--store", "good.sqlite3"), "no run 'nope'"),
    Row("report: no loop state", ("report", "r1", "--store", "good.sqlite3"), "no loop state"),
    Row("report: corrupted store", ("report", "r1", "--store", "garbage.sqlite3"), "a database"),
    Row("report: truncated store", ("report", "r1", "--store", "truncated.sqlite3"), "malformed"),
    Row("report: directory as store", ("report", "r1", "--store", "."), "is a directory"),
    Row("planner: corrupted store", ("planner", "--store", "garbage.sqlite3"), "not a database"),
    Row("planner: truncated store", ("planner", "--store", "truncated.sqlite3"), "malformed"),
    Row("planner: directory as store", ("planner", "--store", "."), "is a directory"),
    Row("planner: store under a file", ("planner", "--store", "good.json/s"), "cannot create"),
    Row("planner: --log-level", ("planner", "--log-level", "loud"), "invalid choice"),
    Row("planner: port out of range", ("planner", "--port", "70000"), "port number"),
    Row("sim: --noise nan", ("sim", "--noise", "nan"), "--noise: must be a finite"),
    Row("sim: --seed word", ("sim", "--seed", "x"), "invalid int value"),
    Row("sim: --planner-timeout nan", ("sim", "--planner-timeout", "nan"), "finite"),
]

READ_ONLY_ROW = Row("planner: read-only store", ("planner", "--store", "ro.sqlite3"), "read-only")


def _write_stores(folder: Path) -> None:
    with RunStore(folder / "good.sqlite3") as store:
        for k in range(40):  # several pages, so that half of the file is a broken database
            store.create_run(
                f"r{k}", cell="c", task="wall", method="proposed", seed=k, noise_sigma=0.0,
                max_attempts=20, job={"task": "wall", "pad": "x" * 400},
            )  # fmt: skip
        store.save_state("r2", 1, {"X": [[0.0] * 6] * 3, "history": []})
    # Move the WAL into the main file, so a byte copy is the whole store.
    with RunStore(folder / "good.sqlite3") as store:
        store._db.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    data = (folder / "good.sqlite3").read_bytes()
    (folder / "truncated.sqlite3").write_bytes(data[: len(data) // 2])
    (folder / "garbage.sqlite3").write_bytes(bytes(range(256)) * 16)
    shutil.copy(folder / "good.sqlite3", folder / "ro.sqlite3")


def _write_tasks(folder: Path) -> None:
    good = json.loads((WALL / "task.json").read_text())
    shutil.copy(WALL / "scene.xml", folder / "scene.xml")
    shutil.copytree(WALL, folder / "wall_dir")
    (folder / "good.json").write_text(json.dumps(good))
    (folder / "bad_json.json").write_text('{"name": "wall", ')
    missing = {k: v for k, v in good.items() if k != "control_points"}
    (folder / "no_control_points.json").write_text(json.dumps(missing))
    variants = {
        "nan_pose.json": ("control_points", 1, 0, float("nan")),
        "huge_coordinate.json": ("control_points", 1, 0, 1e300),
    }
    for name, (key, i, j, value) in variants.items():
        task = json.loads(json.dumps(good))
        task[key][i][j] = value
        (folder / name).write_text(json.dumps(task))  # NaN is written as the literal NaN
    quat = json.loads(json.dumps(good))
    quat["reference_quat_xyzw"] = [0.0, 0.0, 0.0, 2.0]
    (folder / "long_quaternion.json").write_text(json.dumps(quat))


def _make_read_only(path: Path) -> bool:
    """Make ``path`` unwritable even for root (chattr +i); False if that is not possible."""
    path.chmod(stat.S_IRUSR | stat.S_IRGRP | stat.S_IROTH)
    if os.geteuid() != 0:
        return True
    chattr = shutil.which("chattr")
    if chattr is None:
        return False
    done = subprocess.run([chattr, "+i", str(path)], capture_output=True, check=False)
    return done.returncode == 0


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Path]:
    """The scratch folder every row runs in."""
    d = tmp_path_factory.mktemp("bad_input")
    _write_tasks(d)
    _write_stores(d)
    read_only = _make_read_only(d / "ro.sqlite3")
    (d / ".read_only").write_text("yes" if read_only else "no")
    try:
        yield d
    finally:
        if read_only and os.geteuid() == 0:
            with contextlib.suppress(OSError):
                subprocess.run(["chattr", "-i", str(d / "ro.sqlite3")], check=False)


def touchpath(folder: Path, *argv: str, timeout_s: float = 60.0) -> subprocess.CompletedProcess:
    """Run `touchpath ARGV` in ``folder`` (no Zenoh config from the environment)."""
    env = {**os.environ, "PYTHONPATH": str(REPO), "PYTHONUNBUFFERED": "1"}
    env.pop("ZENOH_CONFIG", None)
    env.pop("TOUCHPATH_STORE", None)
    return subprocess.run(
        [sys.executable, "-m", "touchpath.cli", *argv],
        cwd=folder,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout_s,
        stdin=subprocess.DEVNULL,
    )


def _assert_one_line_exit_2(row: Row, done: subprocess.CompletedProcess[str]) -> str:
    err = done.stderr
    assert "Traceback" not in err, err
    lines = err.splitlines()
    assert done.returncode == 2, (done.returncode, err)
    assert len(lines) == 1, lines
    command = row.argv[0]
    assert lines[0].startswith(f"touchpath {command}: "), lines[0]
    assert row.says in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("row", ROWS, ids=[r.name for r in ROWS])
def test_bad_input_is_one_line_and_exit_2(folder: Path, row: Row) -> None:
    """The row's command exits 2 with one line `touchpath CMD: reason` and nothing else."""
    started = time.monotonic()
    done = touchpath(folder, *row.argv)
    line = _assert_one_line_exit_2(row, done)
    # Refused before any network wait (the client's presence wait alone is 1.8 s).
    assert time.monotonic() - started < 15.0
    print(f"{row.name}: exit {done.returncode}: {line}")


def test_run_looks_for_the_planner_as_long_as_wait_says(folder: Path) -> None:
    """With no planner on the cell, `touchpath run --wait 3` looks for one for 3 s (not the
    default 1.8 s), then exits 3 saying so."""
    from touchpath.protocol.session import free_loopback_port

    started = time.monotonic()
    port = str(free_loopback_port())
    done = touchpath(folder, "run", "good.json", "--wait", "3", "--port", port, "--cell", "lone")
    took = time.monotonic() - started
    assert done.returncode == 3, (done.returncode, done.stderr)
    assert "no planner on cell 'lone'" in done.stderr
    assert took >= 3.0, took


def test_read_only_store_is_refused_by_the_planner_and_listed_by_runs(folder: Path) -> None:
    """The planner refuses a store it cannot write; `touchpath runs` still lists it."""
    if (folder / ".read_only").read_text() != "yes":
        pytest.skip("cannot make a file read-only for root here (no chattr +i)")
    done = touchpath(folder, *READ_ONLY_ROW.argv)
    line = _assert_one_line_exit_2(READ_ONLY_ROW, done)
    print(f"{READ_ONLY_ROW.name}: exit {done.returncode}: {line}")
    listed = touchpath(folder, "runs", "--store", "ro.sqlite3", "--json")
    assert listed.returncode == 0, listed.stderr
    assert len(listed.stdout.splitlines()) == 30  # the default --limit


def test_relative_task_path_is_sent_absolute(folder: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A task file named relative to the user's folder goes to the planner as an absolute
    path; a scene name goes as it is."""
    from touchpath.planner.run_client import prepare_task

    monkeypatch.chdir(folder)
    assert prepare_task("good.json") == str(folder.resolve() / "good.json")
    assert prepare_task("wall_dir") == str(folder.resolve() / "wall_dir")
    assert prepare_task("part_extraction") == "part_extraction"


def test_a_bug_keeps_its_traceback() -> None:
    """Only input errors become one line; anything else is a bug and is re-raised."""
    import sqlite3

    from touchpath.cli.main import describe_input_error
    from touchpath.planner.store import StoreError

    assert describe_input_error(KeyError("x")) is None
    assert describe_input_error(OSError("no file named")) is None
    assert describe_input_error(ZeroDivisionError()) is None
    missing = FileNotFoundError(2, "No such file or directory", "out/x.png")
    assert describe_input_error(missing) == "out/x.png: No such file or directory"
    assert describe_input_error(StoreError("a\n  b")) == "a; b"
    assert describe_input_error(sqlite3.DatabaseError("boom")) == "run store: boom"
