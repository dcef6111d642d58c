"""Fixtures for protocol tests: free loopback ports and child processes in their own group."""

from __future__ import annotations

import socket
import subprocess
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PROGRAMS = Path(__file__).resolve().parent / "programs"


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago (bind to port 0)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


@pytest.fixture
def port() -> int:
    """A free loopback port for this test's Zenoh hub."""
    return free_port()


@pytest.fixture
def spawn(
    process_group: Callable[[Sequence[str]], subprocess.Popen[str]],
) -> Callable[..., subprocess.Popen[str]]:
    """Start ``python programs/<name> args...`` in a new session; kill its group at the end."""

    def start(name: str, *args: str) -> subprocess.Popen[str]:
        return process_group([sys.executable, str(PROGRAMS / name), *args])

    return start
