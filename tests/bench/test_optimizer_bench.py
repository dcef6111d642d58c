"""The optimiser benchmark runs end to end and reports the documented fields."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from touchpath.bench import optimizer as bench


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


def test_bench_times_the_compiled_default_and_reports_compilation_apart(
    tmp_path: Path, capsys
) -> None:
    """`seconds` are the compiled default optimiser's (also as jit_*), SciPy's and the lean
    optimiser's figures sit beside them with CPU seconds, and the first compiled call is
    reported on its own."""
    case = json.loads((bench.BENCH_DATA / "slot_n3_c10.json").read_text())
    case["overrides"] = {"maxfev_per_dof": 30}
    (tmp_path / "tiny.json").write_text(json.dumps(case))
    parser = argparse.ArgumentParser()
    bench.add_arguments(parser)
    args = parser.parse_args(
        ["--json", "--repeats", "1", "--reference-repeats", "1", "--data", str(tmp_path)]
    )
    assert bench.run(args) == 0
    doc = json.loads(capsys.readouterr().out)
    (row,) = doc["cases"]
    assert row["seconds"] == row["jit_seconds"] and row["cpu_seconds"] == row["jit_cpu_seconds"]
    assert row["nfev"] == row["scipy_nfev"] == row["lean_nfev"] == row["reference_nfev"] == 30
    assert row["cost"] == pytest.approx(row["scipy_cost"], rel=1e-12)
    for key in ("scipy_seconds", "scipy_cpu_seconds", "lean_seconds", "reference_cpu_seconds"):
        assert row[key] > 0
    assert doc["jit_first_call_seconds"] > 0 and isinstance(doc["jit_compiled"], bool)
    assert isinstance(doc["wide_vectors"], bool)
    assert doc["median_cpu_seconds"] == row["cpu_seconds"]
