"""`touchpath bench contacts`: its two histories and the documented fields."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from touchpath.bench import contacts as bench_contacts
from touchpath.bench.optimizer import BENCH_DATA
from touchpath.method.contact import contacts_from_json


def _base():
    case = json.loads((BENCH_DATA / "slot_n5_c6.json").read_text())
    return contacts_from_json(case["contacts"])


@pytest.mark.parametrize("kind", bench_contacts.HISTORIES)
def test_histories_start_from_the_recorded_one_and_are_seeded(kind: str) -> None:
    """Both histories begin with the recorded contacts, copy their wrenches and rotations,
    and are the same on every call."""
    base = _base()
    a = bench_contacts.history(kind, base, 100)
    b = bench_contacts.history(kind, base, 100)
    assert len(a) == 100
    assert all(np.array_equal(c.pose, d.pose) for c, d in zip(a, b, strict=True))
    for i, c in enumerate(a):
        src = base[i % len(base)]
        np.testing.assert_array_equal(c.wrench, src.wrench)
        np.testing.assert_array_equal(c.rotvec, src.rotvec)
        if i < len(base):
            np.testing.assert_array_equal(c.pose, src.pose)
    assert len(bench_contacts.history(kind, base, 3)) == 3


def test_spread_copies_move_across_the_force_and_clustered_ones_stay_close() -> None:
    """Spread copies move about ACROSS_M perpendicular to their force and JITTER_M along
    it; clustered copies about JITTER_M per axis."""
    base = _base()
    for kind, across, along in (
        ("spread", bench_contacts.ACROSS_M, bench_contacts.JITTER_M),
        ("clustered", bench_contacts.JITTER_M, bench_contacts.JITTER_M),
    ):
        offsets_along, offsets_across = [], []
        for i, c in enumerate(bench_contacts.history(kind, base, 600)[len(base) :], len(base)):
            src = base[i % len(base)]
            d = c.position - src.position
            f = src.force / np.linalg.norm(src.force)
            offsets_along.append(d @ f)
            offsets_across.append(np.linalg.norm(d - (d @ f) * f) / np.sqrt(2.0))
        assert np.std(offsets_along) == pytest.approx(along, rel=0.15)
        assert np.sqrt(np.mean(np.square(offsets_across))) == pytest.approx(across, rel=0.15)


def test_bench_contacts_json_has_the_documented_fields(capsys) -> None:
    """--json prints one row per history and size with the correction's and the
    evaluation's times (one small size, one repeat, for speed)."""
    parser = argparse.ArgumentParser()
    bench_contacts.add_arguments(parser)
    args = parser.parse_args(["--json", "--repeats", "1", "--sizes", "8"])
    assert bench_contacts.run(args) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["case"] == "slot_n5_c6"
    assert [r["history"] for r in doc["rows"]] == list(bench_contacts.HISTORIES)
    for row in doc["rows"]:
        assert row["n_contacts"] == 8
        assert row["nfev"] > 0 and row["eval_points"] == row["nfev"]
        for key in ("seconds", "cpu_seconds", "us_per_evaluation", "eval_us", "eval_cpu_us"):
            assert row[key] > 0.0
    assert doc["eval_ratio_100_10"] == {}
    assert doc["target_eval_ratio"] == bench_contacts.TARGET_EVAL_RATIO


def test_eval_ratio_is_100_over_10_per_history() -> None:
    """eval_ratio_100_10: eval_us at 100 contacts over that at 10, per history run."""
    rows = [
        {"history": "spread", "n_contacts": 10, "eval_us": 10.0},
        {"history": "spread", "n_contacts": 100, "eval_us": 25.0},
        {"history": "clustered", "n_contacts": 100, "eval_us": 60.0},
    ]
    assert bench_contacts.eval_ratios(rows) == {"spread": 2.5}
