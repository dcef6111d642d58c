"""`touchpath up` (make up): both services in the foreground, Ctrl-C stops both."""

from __future__ import annotations

import os
import signal
import subprocess
from pathlib import Path

import pytest

from touchpath.cli.demo import wait_for_cell
from touchpath.cli.services import touchpath_argv
from touchpath.protocol.session import free_loopback_port

pytestmark = [pytest.mark.integration, pytest.mark.timeout(120)]


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True)
    return [int(x) for x in out.stdout.split()]


def test_ctrl_c_stops_both_services(tmp_path: Path) -> None:
    """SIGINT to `touchpath up` ends the simulator and the planner and exits 0."""
    port, cell = free_loopback_port(), "up" + str(free_loopback_port())
    argv = touchpath_argv(
        "up", "--scene", "part_extraction", "--cell", cell, "--port", str(port),
        "--store", str(tmp_path / "s.sqlite3"),
    )  # fmt: skip
    proc = subprocess.Popen(argv, start_new_session=True, stderr=subprocess.PIPE, text=True)
    try:
        assert wait_for_cell(cell, port, timeout_s=60.0) == []
        children = _children(proc.pid)
        assert len(children) == 2
        os.kill(proc.pid, signal.SIGINT)
        assert proc.wait(timeout=30) == 0
        for child in children:
            with pytest.raises(ProcessLookupError):
                os.kill(child, 0)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)
