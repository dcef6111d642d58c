"""Fixtures for protocol tests: free loopback ports and child processes in their own group."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PROGRAMS = Path(__file__).resolve().parent / "programs"


@pytest.fixture
def spawn(
    process_group: Callable[[Sequence[str]], subprocess.Popen[str]],
) -> Callable[..., subprocess.Popen[str]]:
    """Start ``python programs/<name> args...`` in a new session; kill its group at the end."""

    def start(name: str, *args: str) -> subprocess.Popen[str]:
        return process_group([sys.executable, str(PROGRAMS / name), *args])

    return start
