"""The planner's warm-up: after it, a first correction pays no compilation or cache load."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from touchpath.bench.optimizer import load_cases
from touchpath.method.contact import contacts_from_json
from touchpath.method.correction import correct
from touchpath.method.params import preset
from touchpath.planner.warmup import warm_up

CASE = "wall_n3_c1"


def test_first_correction_after_warm_up_is_fast() -> None:
    """After warm_up a stored correction runs at warm speed (compiled: ~0.001 s; a cache load
    alone is ~0.4 s, a compile ~7 s)."""
    result = warm_up()
    assert result.warm_seconds < 0.1
    case = next(c for c in load_cases() if c["name"] == CASE)
    params = preset(case["preset"], **case.get("overrides", {}))
    report = correct(
        np.array(case["X"]), np.array(case["X_init"]), contacts_from_json(case["contacts"]), params
    )
    assert report.seconds < 0.1, report.seconds


def test_warmup_module_runs_as_the_docker_build_calls_it() -> None:
    """`python -m touchpath.planner.warmup` (the Dockerfile's RUN step) prints its figures as
    JSON."""
    proc = subprocess.run(
        [sys.executable, "-m", "touchpath.planner.warmup"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    figures = json.loads(proc.stdout.strip().splitlines()[-1])
    assert figures["compiled"] + figures["loaded"] >= 2  # nelder_mead and jit_cost at least
    assert figures["warm_seconds"] < 0.1
