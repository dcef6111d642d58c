"""The main job: `touchpath demo` (make demo) and the reduced paper reproduction, end to end."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from touchpath.cli.demo import PAPER_TASKS
from touchpath.cli.services import touchpath_argv

pytestmark = [pytest.mark.integration, pytest.mark.slow]


@pytest.mark.timeout(1500)
def test_demo_corrects_the_three_paper_tasks(tmp_path: Path) -> None:
    """`touchpath demo` ends with all three paper tasks collision-free and plots each run."""
    proc = subprocess.run(
        touchpath_argv("demo", "--out", str(tmp_path)),
        capture_output=True,
        text=True,
        timeout=1400,
        start_new_session=True,
    )
    rows = json.loads((tmp_path / "demo.json").read_text())
    assert [r["task"] for r in rows] == list(PAPER_TASKS)
    failed = [(r["task"], r.get("status", r.get("error"))) for r in rows if not r.get("success")]
    assert not failed, f"{failed}\n{proc.stdout}\n{proc.stderr[-3000:]}"
    assert proc.returncode == 0
    for r in rows:
        assert r["corrections"] >= 1  # every taught path collided first
        for name in ("paths.png", "cost.png", "snapshot.png"):
            assert (tmp_path / r["run_id"] / name).stat().st_size > 10_000


@pytest.mark.timeout(1500)
def test_reduced_reproduction_of_the_paper(tmp_path: Path) -> None:
    """One trial per table cell: every task succeeds noise-free, the baseline fails Fig. 9."""
    argv = ["--trials", "1", "--noise-trials", "1", "--baseline-runs", "1", "--json"]
    proc = subprocess.run(
        touchpath_argv("bench", "paper", *argv, "--out", str(tmp_path)),
        capture_output=True,
        text=True,
        timeout=1400,
        start_new_session=True,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert {r["task"] for r in result["table2"]} == set(PAPER_TASKS)
    for row in result["table2"]:
        assert row["trials"] == 1 and row["success"] == 1, (row, proc.stderr[-3000:])
    assert [r["noise"] for r in result["table3"]] == [0.1, 0.01, 0.1]
    methods = {r["method"]: r for r in result["baseline"]}
    assert methods["proposed"]["successes"] == 1
    assert methods["baseline"]["successes"] == 0
    assert (tmp_path / "tables.png").exists() and (tmp_path / "fig9.png").exists()
