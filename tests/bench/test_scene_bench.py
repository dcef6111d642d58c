"""`touchpath bench scene`: a run that ends in an error prints the error, not an empty summary."""

from __future__ import annotations

import argparse

import pytest

import touchpath.planner.job as job
from touchpath.bench.scene import add_arguments, run
from touchpath.method.errors import PlannerError


def _args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    return parser.parse_args(list(argv))


def test_a_run_that_errors_prints_its_status_and_error(monkeypatch, capsys) -> None:  # type: ignore[no-untyped-def]
    """When the correction loop raises a planner error, the printed summary says "error" and
    carries the message (it used to print {})."""

    def broken(*_a, **_k):  # type: ignore[no-untyped-def]
        raise PlannerError("corridor rows are malformed")

    monkeypatch.setattr(job, "run_correction_loop", broken)
    assert run(_args("into_shelf", "--max-attempts", "1")) == 0
    out = capsys.readouterr().out
    assert "'status': 'error'" in out
    assert "corridor rows are malformed" in out


@pytest.mark.slow
def test_a_run_that_reaches_prints_its_summary(capsys) -> None:  # type: ignore[no-untyped-def]
    """into_shelf seed 0 gets through: the printed summary is the job's, with success."""
    assert run(_args("into_shelf")) == 0
    out = capsys.readouterr().out
    assert "'success': True" in out and "'status': 'reached'" in out
