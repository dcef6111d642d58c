"""Fixtures shared by every test folder."""

from __future__ import annotations

import contextlib
import importlib.util
import os
import signal
import subprocess
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import pytest

from touchpath.protocol.session import free_loopback_port

REPO = Path(__file__).resolve().parents[1]

_HAS_PLANNER = all(importlib.util.find_spec(m) for m in ("numba", "touchpath.method"))
if _HAS_PLANNER:
    from touchpath.method import jit_target

    # Before any test module imports the compiled objective (it refuses otherwise).
    jit_target.configure()


@pytest.fixture
def port() -> int:
    """A free loopback port for this test's Zenoh hub."""
    return free_loopback_port()


@pytest.fixture
def process_group() -> Iterator[Callable[[Sequence[str]], subprocess.Popen[str]]]:
    """Start ``argv`` in a new session from the repo root (text pipes, no ZENOH_CONFIG);
    at the end, thaw and kill each process group and collect its output."""
    procs: list[subprocess.Popen[str]] = []

    def start(argv: Sequence[str]) -> subprocess.Popen[str]:
        env = {**os.environ, "PYTHONPATH": str(REPO), "PYTHONUNBUFFERED": "1"}
        env.pop("ZENOH_CONFIG", None)
        proc = subprocess.Popen(
            list(argv),
            cwd=REPO,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
        )
        procs.append(proc)
        return proc

    try:
        yield start
    finally:
        for proc in procs:
            if proc.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGCONT)
                    os.killpg(proc.pid, signal.SIGKILL)
            with contextlib.suppress(subprocess.TimeoutExpired):
                proc.communicate(timeout=10)
