"""The second optimiser start (docs/method.md section 18) on the real cell: part extraction's
seed 1, whose bar the paper's single start kept rolling and pitching in the MuJoCo cubby."""

from __future__ import annotations

from pathlib import Path

from tests.support.scene_job import run_scene_job
from touchpath.method.params import MethodParams
from touchpath.planner import job
from touchpath.protocol.messages import JobEvent


def _run(tmp_path: Path, max_attempts: int) -> tuple[dict, list[JobEvent]]:
    return run_scene_job(tmp_path, "part_extraction", 1, max_attempts)


def test_the_turned_start_gets_the_bar_out_where_the_single_start_does_not(
    tmp_path: Path, monkeypatch
) -> None:
    """With the second start the bar is out of the cubby within 3 attempts, and the live
    'corrected' event says the optimum came from the turned start; with the paper's single
    start (everything else the same) 3 attempts do not get it out."""
    both, events = _run(tmp_path / "both", max_attempts=3)
    assert both["success"] and both["corrections"] <= 2
    messages = [e.message or "" for e in events if e.event == "corrected"]
    assert any("optimum from the start turned about the moment" in m for m in messages)
    real = job.task_params

    def one_start(*args, **kwargs) -> MethodParams:
        return real(*args, **kwargs).replace(moment_start=False)

    monkeypatch.setattr(job, "task_params", one_start)
    single, events = _run(tmp_path / "single", max_attempts=3)
    assert not single["success"] and single["corrections"] == 3
    assert not any("turned about the moment" in (e.message or "") for e in events)
