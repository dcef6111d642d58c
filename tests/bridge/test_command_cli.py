"""`touchpath command home|stop`: the operator's one command to a cell's executor."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

import numpy as np

from touchpath.bridge.command_cli import add_arguments, run
from touchpath.bridge.executor_client import ExecutorClient
from touchpath.bridge.mock import KinematicMockExecutor
from touchpath.bridge.node import ExecutorNode
from touchpath.protocol.examples import straight_trajectory

Serve = Callable[..., tuple[ExecutorNode, ExecutorClient]]


def _args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    return parser.parse_args(list(argv))


def test_home_after_a_reached_run_brings_the_arm_back_to_the_first_pose(
    serve: Serve, port: int, capsys: Any
) -> None:
    """After `reached` the mock stands at the goal; `touchpath command home` answers ok,
    exit 0, and the TCP is back at the trajectory's first pose."""
    mock = KinematicMockExecutor()
    _node, client = serve(mock)
    traj = straight_trajectory(trajectory_id="t-goal")
    assert client.run(traj).outcome == "reached"
    assert not np.allclose(mock.state().tcp_pose, traj.poses[0])
    code = run(_args("home", "--cell", "test", "--port", str(port), "--timeout", "10"))
    assert code == 0 and capsys.readouterr().out.strip() == "home: ok"
    np.testing.assert_allclose(mock.state().tcp_pose, traj.poses[0], atol=1e-12)


def test_home_during_motion_is_refused_busy_and_stop_halts_it(
    serve: Serve, port: int, capsys: Any
) -> None:
    """During a 1 s move `home` is refused 'busy' (exit 1, the reason printed); `stop` is ok
    (exit 0) and the move ends as a fault."""
    _node, client = serve(KinematicMockExecutor(time_scale=1.0))
    slow = straight_trajectory(trajectory_id="t-slow", speed_m_s=0.1)
    client.send(slow)
    client.wait_state(lambda s: s.mode == "executing", 5.0)
    flags = ("--cell", "test", "--port", str(port), "--timeout", "5")
    assert run(_args("home", *flags)) == 1
    assert "home refused: busy" in capsys.readouterr().out
    assert run(_args("stop", *flags)) == 0
    assert client.wait_result("t-slow", 5.0).outcome == "fault"


def test_no_executor_on_the_cell_is_exit_2_naming_it(port: int, capsys: Any) -> None:
    """With nobody on the cell the command says so on stderr and exits 2."""
    code = run(_args("home", "--cell", "empty", "--port", str(port), "--timeout", "1"))
    assert code == 2 and "no executor on cell 'empty'" in capsys.readouterr().err
