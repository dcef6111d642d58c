"""The optimiser benchmark runs end to end and reports the documented fields."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from planner import bench


def test_stored_cases_span_the_papers_sizes() -> None:
    """The stored histories cover 3 to 8 control points and 1 to 20 contacts."""
    cases = bench.load_cases()
    assert len(cases) >= 3
    sizes = [(len(c["X"]), len(c["contacts"])) for c in cases]
    assert min(n for n, _ in sizes) == 3 and max(n for n, _ in sizes) == 8
    assert min(k for _, k in sizes) == 1 and max(k for _, k in sizes) == 20


def test_bench_json_has_the_documented_fields(tmp_path: Path, capsys) -> None:
    """`touchpath bench optimizer --json` prints cases with nfev, cost, seconds, the
    reference's seconds and the speed-up, plus the median (small budget for speed)."""
    case = json.loads((bench.BENCH_DATA / "wall_n3_c1.json").read_text())
    case["overrides"] = {"maxfev_per_dof": 40}
    (tmp_path / "tiny.json").write_text(json.dumps(case))
    parser = argparse.ArgumentParser()
    bench.add_arguments(parser)
    args = parser.parse_args(["--json", "--repeats", "2", "--data", str(tmp_path)])
    assert bench.run(args) == 0
    doc = json.loads(capsys.readouterr().out)
    (row,) = doc["cases"]
    for key in ("name", "n_ctrl", "n_contacts", "nfev", "cost", "seconds"):
        assert key in row
    assert row["nfev"] == 40 and row["reference_nfev"] == 40
    assert row["reference_cost"] == pytest.approx(row["cost"], rel=1e-9)
    assert row["speedup"] == pytest.approx(row["reference_seconds"] / row["seconds"])
    assert doc["median_seconds"] == row["seconds"]
