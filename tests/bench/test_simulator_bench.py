"""Tests of touchpath.bench.simulator: the figures `touchpath bench sim --json` prints."""

from touchpath.bench.simulator import run_bench


def test_bench_reports_realtime_factor_steps_and_ik_time():
    """A short bench path completes and yields positive realtime, step-rate and IK figures."""
    figures = run_bench(length_m=0.2, repeat=1)
    assert {"realtime_factor", "steps_per_second", "ik_ms_per_tick"} <= set(figures)
    assert figures["realtime_factor"] > 1.0
    assert figures["steps_per_second"] > 1000.0
    assert figures["ik_ms_per_tick"] > 0.0
    assert abs(figures["distance_m"] - 0.2) < 0.01
