"""One executor per cell, with real processes: a second `touchpath sim` on a cell refuses to
serve within a second and names the cell and the first executor, and the planner service
refuses to send to a cell where two executors answer (docs/protocol.md section 8)."""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from tests.support.doc_cell import doc_cell, write_task
from touchpath.bridge.executor_client import ExecutorClient
from touchpath.bridge.mock import KinematicMockExecutor
from touchpath.bridge.node import ExecutorNode
from touchpath.bridge.serve import EXIT_CELL_TAKEN
from touchpath.protocol.session import make_config, open_session

CELL = "solo"

Spawn = Callable[..., subprocess.Popen[str]]


@pytest.mark.integration
def test_a_second_simulator_on_a_cell_refuses_within_1_s_naming_the_first(
    port: int, spawn: Spawn
) -> None:
    """The first `touchpath sim` serves; the second exits with EXIT_CELL_TAKEN and one line
    naming the cell and the robot already serving it; the first keeps serving."""
    flags = ("--cell", CELL, "--port", str(port))
    first = spawn("-m", "touchpath.cli", "sim", "--scene", "part_extraction", *flags)
    with (
        open_session(make_config(port=port)) as session,
        ExecutorClient(session, CELL, heartbeat=False) as client,
    ):
        assert client.wait_executor(60.0), "the first simulator never came up"
        t0 = time.monotonic()
        second = spawn("-m", "touchpath.cli", "sim", *flags)
        _out, err = second.communicate(timeout=30)
        took = time.monotonic() - t0
        assert second.returncode == EXIT_CELL_TAKEN, err
        line = err.strip().splitlines()[-1]
        assert line.startswith("touchpath sim: cell 'solo' already has an executor"), err
        assert "robot touchpath-paper-6dof" in line and "scene part_extraction" in line
        print(f"second simulator refused {took:.2f} s after its start: {line}")
        assert took < 1.0 + _python_start_s(), took
        assert client.info().scene == "part_extraction"  # the first is untouched
    assert first.poll() is None


def _python_start_s() -> float:
    """This machine's interpreter start-up plus the imports of `touchpath sim` before its
    session opens (measured, so the 1 s target is on the refusal itself)."""
    t0 = time.monotonic()
    subprocess.run(
        [
            sys.executable,
            "-c",
            "import zenoh, touchpath.cli.main, touchpath.bridge.serve, touchpath.simulator.server",
        ],
        check=True,
        capture_output=True,
    )
    return time.monotonic() - t0


@pytest.mark.integration
def test_the_planner_service_refuses_to_send_to_a_cell_with_two_executors(
    port: int, tmp_path: Path
) -> None:
    """The planner service and the doc executor as processes, and a second executor that
    skips the check (in this process): `touchpath run` ends in error, the message naming both
    executors, and neither moved."""
    scene = {"boxes": [], "start": [0.4, -0.3, 0.3, 0.0, 0.0, 0.0]}
    path = [[0.4, -0.3, 0.3, 0, 0, 0], [0.4, 0.0, 0.3, 0, 0, 0], [0.4, 0.3, 0.3, 0, 0, 0]]
    task = write_task(tmp_path, "two_executors", path, (0.0, 0.0, 0.0, 1.0))
    rogue = KinematicMockExecutor(scene="rogue")
    with (
        doc_cell(tmp_path / "cell", port, scene, ["--time-scale", "0"]) as cell,
        open_session(make_config(port=port)) as session,
        ExecutorNode(rogue, cell.name, session, exclusive=False),
    ):
        t0 = time.monotonic()
        code, summary = cell.run(task, timeout_s=120)
        took = time.monotonic() - t0
        log = (cell.folder / "client.log").read_text()
    error = str(summary.get("error", "")) + log
    assert code != 0 and not summary.get("success"), (summary, log)
    assert "has 2 executors" in error and "robot doc-executor" in error, error
    assert "robot kinematic-mock" in error, error
    assert rogue.executions == 0
    print(f"run refused after {took:.2f} s: {summary.get('error')}")
