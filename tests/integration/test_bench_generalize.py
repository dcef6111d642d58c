"""`touchpath bench generalize` end to end: one scene, one seed, over the real two processes."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from touchpath.cli.services import touchpath_argv

pytestmark = [pytest.mark.integration, pytest.mark.slow]


@pytest.mark.timeout(900)
def test_bench_generalize_on_one_scene_prints_the_result_schema(tmp_path: Path) -> None:
    """One scene, one seed: exit 0, one JSON object of the documented shape, files in --out."""
    argv = ["--seeds", "1", "--scenes", "through_slot", "--json", "--out", str(tmp_path)]
    proc = subprocess.run(
        touchpath_argv("bench", "generalize", *argv),
        capture_output=True,
        text=True,
        timeout=800,
        start_new_session=True,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert set(result) == {"scenes", "success_rate", "noisy_success_rate"}
    assert result["noisy_success_rate"] is None
    (row,) = result["scenes"]
    assert set(row) == {
        "name", "runs", "successes", "corrections_mean", "replans_mean", "failures", "noisy",
    }  # fmt: skip
    assert row["name"] == "through_slot" and row["runs"] == 1 and row["noisy"] is None
    assert row["successes"] in (0, 1)
    assert len(row["failures"]) == 1 - row["successes"]
    assert all(isinstance(why, str) and why for why in row["failures"])
    assert result["success_rate"] == row["successes"]
    assert "through_slot seed 0" in proc.stderr  # progress on stderr
    assert json.loads((tmp_path / "generalize.json").read_text()) == result
    raw = json.loads((tmp_path / "raw_runs.json").read_text())
    assert [r["seed"] for r in raw["clean"]["through_slot"]] == [0]
