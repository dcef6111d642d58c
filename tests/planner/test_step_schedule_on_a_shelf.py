"""The step schedule (docs/method.md section 12) on a real cell: into_shelf's carton must enter a
bay 3 cm wider than it on each side, which the full widths' first step overshoots."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support.scene_job import run_scene_job
from touchpath.planner import job


def _run(tmp_path: Path, max_attempts: int) -> dict:
    return run_scene_job(tmp_path, "into_shelf", 0, max_attempts)[0]


def test_a_short_first_step_puts_the_carton_into_the_bay_where_the_full_step_overshoots(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With the schedule the carton is in the bay after one correction; with the full widths
    from the first correction (the schedule switched off) three attempts do not get it in."""
    short = _run(tmp_path / "short", max_attempts=3)
    assert short["success"] and short["corrections"] == 1
    monkeypatch.setattr(job, "step_scale", lambda _contacts: 1.0)
    full = _run(tmp_path / "full", max_attempts=3)
    assert not full["success"] and full["corrections"] == 3
