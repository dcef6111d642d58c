"""A whole planner job against a simulator that, like a real arm, never jumps to a first
pose: the correction loop only ever starts a path where the arm is."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support.scene_job import run_scene_job


@pytest.mark.timeout(240)
def test_part_extraction_succeeds_on_a_simulator_that_never_jumps(tmp_path: Path) -> None:
    """Part extraction seed 1 gets out on a no-jump MujocoExecutor: every attempt, resend and
    re-plan started at the TCP (no path was refused for a first pose away from it)."""
    summary, events = run_scene_job(tmp_path, "part_extraction", 1, 6, no_jump=True)
    refused = [e.message for e in events if "away from the TCP" in e.message]
    assert refused == [], refused
    assert summary["success"], summary
    assert summary["corrections"] >= 1
