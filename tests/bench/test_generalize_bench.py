"""Tests of `touchpath bench generalize`'s aggregation and table (pure functions, no processes)."""

import argparse
import json

import pytest

from touchpath.bench.generalize import (
    add_arguments,
    aggregate,
    chosen_scenes,
    format_table,
    run,
    scene_figures,
)
from touchpath.scenes.catalog import GENERALIZATION_SCENES, HELDOUT_SCENES


def _summary(seed: int, success: bool, corrections: int, **extra) -> dict:
    # The shape of `touchpath run --json`'s summary (touchpath.planner.job.summarise), as the bench
    # stamps it (task, seed, noise).
    status = "reached" if success else "gave_up"
    return {"success": success, "status": status, "corrections": corrections, "seed": seed, **extra}


def test_scene_figures_count_successes_and_average_corrections_and_replans():
    """Means are over the runs that returned a summary; replans default to 0 when absent."""
    runs = [
        _summary(0, True, 1, replans=2),
        _summary(1, True, 3),  # no "replans" key: counts 0
        _summary(2, False, 20, replans=1),
        {"success": False, "error": "client exit 2: job refused", "seed": 3},  # no summary
    ]
    fig = scene_figures(runs)
    assert fig["runs"] == 4 and fig["successes"] == 2
    assert fig["corrections_mean"] == pytest.approx(8.0)
    assert fig["replans_mean"] == pytest.approx(1.0)
    assert fig["failures"] == ["seed 2: gave_up", "seed 3: client exit 2: job refused"]


def test_failure_reason_prefers_the_error_over_the_status():
    """A run that ended in an error reports the error, not the bare status."""
    run = _summary(4, False, 0, status="error", error="executor refused reset_scene")
    assert scene_figures([run])["failures"] == ["seed 4: executor refused reset_scene"]


def test_aggregate_without_noise_has_null_noisy_fields():
    """Per-scene rows in the given order, an overall rate, the noisy fields null."""
    clean = {
        "under_beam": [_summary(0, True, 1), _summary(1, False, 20)],
        "peg_out": [_summary(0, True, 2), _summary(1, True, 4)],
    }
    result = aggregate(clean)
    assert [s["name"] for s in result["scenes"]] == ["under_beam", "peg_out"]
    assert result["success_rate"] == pytest.approx(0.75)
    assert result["noisy_success_rate"] is None
    assert all(s["noisy"] is None for s in result["scenes"])
    assert set(result["scenes"][0]) == {
        "name", "runs", "successes", "corrections_mean", "replans_mean", "failures", "noisy",
    }  # fmt: skip
    json.dumps(result)  # JSON-ready


def test_aggregate_with_noise_reports_each_scene_at_its_sigma():
    """With noisy runs each scene gets a noisy block with its sigma, and an overall noisy rate."""
    clean = {"bin_rim": [_summary(0, True, 1)], "slot_nose_up": [_summary(0, False, 20)]}
    noisy = {"bin_rim": [_summary(0, False, 20)], "slot_nose_up": [_summary(0, True, 5)]}
    result = aggregate(clean, noisy, {"bin_rim": 0.1, "slot_nose_up": 0.05})
    rows = {s["name"]: s for s in result["scenes"]}
    assert rows["bin_rim"]["noisy"]["noise_sigma"] == 0.1
    assert rows["bin_rim"]["noisy"]["successes"] == 0
    assert rows["slot_nose_up"]["noisy"]["corrections_mean"] == 5.0
    assert result["success_rate"] == 0.5 and result["noisy_success_rate"] == 0.5
    table = format_table(result)
    assert "bin_rim" in table and "slot_nose_up noisy seed 0: gave_up" not in table
    assert "bin_rim noisy seed 0: gave_up" in table and "slot_nose_up seed 0: gave_up" in table


def test_aggregate_of_no_runs_has_no_rate():
    """A scene without runs gives None means and rates, not a division by zero."""
    result = aggregate({"under_beam": []})
    assert result["success_rate"] is None
    assert result["scenes"][0]["corrections_mean"] is None


def test_the_bench_defaults_to_every_generalization_scene():
    """Without --scenes the bench runs the catalogue's generalization scenes, in its order."""
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    args = parser.parse_args([])
    assert chosen_scenes(args) == list(GENERALIZATION_SCENES)
    assert args.seeds == 5 and not args.noise and args.out is None


def test_heldout_runs_the_heldout_scenes_and_scenes_picks_any():
    """--heldout runs the catalogue's held-out scenes; --scenes names any scenes; both at once
    is refused with exit 2 before anything starts."""
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    assert chosen_scenes(parser.parse_args(["--heldout"])) == list(HELDOUT_SCENES)
    assert chosen_scenes(parser.parse_args(["--scenes", "door_frame"])) == ["door_frame"]
    assert run(parser.parse_args(["--heldout", "--scenes", "door_frame"])) == 2


def test_a_scene_given_by_path_keeps_its_logs_under_the_output_folder(tmp_path, monkeypatch):
    """A scene named by an absolute folder path logs to OUT/logs/<task name>, not into the
    scene's own folder (a path joined to OUT would replace it)."""
    import touchpath.bench.generalize as gen
    from touchpath.scenes.task import scene_xml_path

    folder = scene_xml_path("door_frame").parent.resolve()
    seen = {}

    class StartedError(Exception):
        pass

    def fake_start_cell(**kwargs):
        seen.update(kwargs)
        raise StartedError

    monkeypatch.setattr(gen, "start_cell", fake_start_cell)
    with pytest.raises(StartedError):
        gen._run_scene(str(folder), 1, None, tmp_path)
    assert seen["log_dir"] == tmp_path / "logs" / "door_frame"
    assert seen["scene"] == str(folder)
