"""Two real processes over tcp loopback: trajectories one way, results the other."""

from __future__ import annotations

import json
import subprocess
from collections.abc import Callable

import pytest

N = 50


@pytest.mark.integration
def test_trajectories_and_results_arrive_in_order_and_both_exit_cleanly(
    port: int, spawn: Callable[..., subprocess.Popen[str]]
) -> None:
    """Every trajectory reaches the answerer and every result the sender, in order."""
    answerer = spawn("result_answerer.py", "--port", str(port))
    sender = spawn("trajectory_sender.py", "--port", str(port), "-n", str(N))
    out, err = sender.communicate(timeout=60)
    assert sender.returncode == 0, err
    expected = [f"t{i:04d}" for i in range(N)]
    assert json.loads(out.strip().splitlines()[-1])["results"] == expected
    answerer.terminate()
    out, err = answerer.communicate(timeout=10)
    assert answerer.returncode == 0, err
    report = json.loads(out.strip().splitlines()[-1])
    assert report["received"] == expected
    assert report["consecutive_seq"]
