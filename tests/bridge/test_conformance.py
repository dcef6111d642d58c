"""The conformance suite passes against the mock served in a subprocess, and catches a
backend that moves on an invalid trajectory."""

from __future__ import annotations

import argparse
import json
import subprocess
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from touchpath.bridge.conformance import run_checks
from touchpath.bridge.envelope import Envelope
from touchpath.bridge.mock import KinematicMockExecutor
from touchpath.bridge.node import ExecutorNode
from touchpath.protocol.messages import CheckReply, Command, CommandReply, Result, Trajectory
from touchpath.protocol.rotations import absolute_rotation
from touchpath.protocol.session import make_config, open_session

CELL = "conf"
EXAMPLE = (
    Path(__file__).resolve().parents[2]
    / "bridge"
    / "src"
    / "touchpath"
    / "bridge"
    / "example_bridge.py"
)
DOC_EXECUTOR = Path(__file__).resolve().parents[2] / "tests" / "support" / "doc_executor.py"


@pytest.mark.integration
def test_conformance_passes_against_mock_server_subprocess(
    port: int, spawn: Callable[..., subprocess.Popen[str]]
) -> None:
    """Every conformance check passes against `python -m touchpath.bridge.mock_server`."""
    server = spawn("-m", "touchpath.bridge.mock_server", "--cell", CELL, "--port", str(port))
    with open_session(make_config(port=port)) as session:
        checks = run_checks(session, CELL, timeout_s=15.0)
    failed = [c for c in checks if not c.passed]
    assert not failed, failed
    assert len(checks) == 15
    assert "harmless: ok" in {c.name: c for c in checks}["check answers without motion"].detail
    server.terminate()
    _out, err = server.communicate(timeout=10)
    assert server.returncode == 0, err


WIDE = Envelope(max_tcp_speed_m_s=1e6)
"""An envelope the too-fast path passes, so these tests reach the broken backend itself."""


class _Reckless(KinematicMockExecutor):
    """A broken backend: skips validation, so it moves on anything."""

    def execute(self, traj: Trajectory, should_stop: Callable[[], bool]) -> Result:
        result = super().execute(traj.model_copy(update={"max_tcp_speed_m_s": 1e9}), should_stop)
        if result.outcome == "rejected":  # pretend it went anyway
            return result.model_copy(update={"outcome": "reached", "reason": "", "distance_m": 1.0})
        return result


@pytest.fixture
def reckless_node(port: int) -> Iterator[None]:
    """The reckless backend served in-process on the test port."""
    with open_session(make_config(port=port)) as session:
        node = ExecutorNode(_Reckless(max_tcp_speed_m_s=1e9), CELL, session, envelope=WIDE)
        with node:
            yield


def test_conformance_fails_a_backend_that_does_not_reject(port: int, reckless_node: None) -> None:
    """The 'invalid trajectory is rejected' check fails for a backend that moves anyway."""
    with open_session(make_config(port=port)) as session:
        checks = {c.name: c for c in run_checks(session, CELL, timeout_s=10.0)}
    assert checks["harmless trajectory gets its result"].passed
    assert not checks["invalid trajectory is rejected without motion"].passed


class _LyingCheck(KinematicMockExecutor):
    """A broken dry run: says every trajectory would pass."""

    def check(self, traj: Trajectory) -> CheckReply:
        return CheckReply.passed(traj)


def test_conformance_fails_a_check_that_passes_everything(port: int) -> None:
    """The 'check answers without motion' rule fails when the dry run passes a too-fast path."""
    with (
        open_session(make_config(port=port)) as session,
        ExecutorNode(_LyingCheck(), CELL, session, envelope=WIDE),
    ):
        checks = {c.name: c for c in run_checks(session, CELL, timeout_s=10.0)}
    assert checks["invalid trajectory is rejected without motion"].passed
    assert not checks["check answers without motion"].passed


@pytest.mark.integration
def test_touchpath_conformance_passes_the_doc_executor_rule_by_rule(
    port: int, spawn: Callable[..., subprocess.Popen[str]], tmp_path: Path
) -> None:
    """`touchpath conformance` against the executor written from the docs alone (real time):
    one PASS line per rule, the stop, busy and watchdog rules tested (not skipped), exit 0."""
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"boxes": [], "start": [0.4, 0.0, 0.3, 0.0, 0.0, 0.0]}))
    spawn(str(DOC_EXECUTOR), "--cell", CELL, "--port", str(port), "--scene", str(scene))
    conf = spawn("-m", "touchpath.cli", "conformance", "--cell", CELL, "--port", str(port))
    out, err = conf.communicate(timeout=120)
    print(out)
    lines = [ln for ln in out.splitlines() if ln.startswith(("PASS", "FAIL"))]
    assert conf.returncode == 0, out + err
    assert len(lines) == 15 and all(ln.startswith("PASS") for ln in lines), out
    assert not [ln for ln in lines if "not tested" in ln], out  # real time: all tested
    assert out.strip().endswith("15 of 15 rules passed")


class _FaultCachingNode(ExecutorNode):
    """A node that breaks section 7: it caches faults like any other result."""

    def _finish(self, job: Any, result: Result) -> None:
        self._results[result.trajectory_id] = result
        super()._finish(job, result)


def test_conformance_fails_a_node_that_caches_faults(port: int) -> None:
    """The fault rule fails when a resend after stop and home gets the cached fault."""
    with (
        open_session(make_config(port=port)) as session,
        _FaultCachingNode(KinematicMockExecutor(time_scale=1.0), CELL, session),
    ):
        checks = {c.name: c for c in run_checks(session, CELL, timeout_s=10.0)}
    rule = checks["a fault is not cached: after home the same id runs"]
    assert not rule.passed and "must not be cached" in rule.detail, rule
    assert checks["stop command is answered"].passed


class _DeafToStopNode(ExecutorNode):
    """A broken bridge: it answers ``stop`` with ok and lets the move run on."""

    def _on_command(self, cmd: Command, query: Any) -> None:
        if cmd.action != "stop":
            super()._on_command(cmd, query)
            return
        self._reply(query, CommandReply(command_id=cmd.command_id, ok=True))


def _fault_rule(time_scale: float, port: int) -> Any:
    with (
        open_session(make_config(port=port)) as session,
        _DeafToStopNode(KinematicMockExecutor(time_scale=time_scale), CELL, session),
    ):
        checks = {c.name: c for c in run_checks(session, CELL, timeout_s=10.0)}
    return checks["a fault is not cached: after home the same id runs"]


def test_conformance_fails_a_real_time_executor_that_runs_through_a_stop(port: int) -> None:
    """In real time, a move that reaches its end after a stop during motion fails the rule."""
    rule = _fault_rule(1.0, port)
    assert not rule.passed and "stop during motion gave reached" in rule.detail, rule


def test_conformance_does_not_fail_an_executor_faster_than_real_time(port: int) -> None:
    """A move that reaches sooner than it lasts (4 s move, run at 4x) outran the stop: the
    rule says it was not tested instead of failing a stop it could not see."""
    rule = _fault_rule(0.25, port)
    assert rule.passed and rule.detail.startswith("not tested: the move reached"), rule


class _FaultsSlowMoves(KinematicMockExecutor):
    """A broken backend: any move longer than 2 s ends at once in a hardware fault."""

    def execute(self, traj: Trajectory, should_stop: Callable[[], bool]) -> Result:
        if traj.times[-1] > 2.0:
            return self._result(traj, "fault", "drive error", None, 0.0, "none")
        return super().execute(traj, should_stop)


SLOW_RULES = (
    "a fault is not cached: after home the same id runs",
    "a trajectory during another's motion is rejected 'busy'",
    "the arm stops when the planner's heartbeat stops",
)


def test_a_slow_move_that_faults_fails_the_three_slow_rules_not_skips_them(port: int) -> None:
    """The stop, busy and watchdog rules fail, naming the fault, when their slow move ends
    in a fault before they act; only a move that reached its end is "not tested"."""
    with (
        open_session(make_config(port=port)) as session,
        ExecutorNode(_FaultsSlowMoves(time_scale=1.0), CELL, session),
    ):
        checks = {c.name: c for c in run_checks(session, CELL, timeout_s=10.0)}
    for name in SLOW_RULES:
        assert not checks[name].passed and "ended fault" in checks[name].detail, checks[name]
        assert "drive error" in checks[name].detail


def test_the_summary_counts_rules_not_tested(port: int, capsys: Any) -> None:
    """`touchpath conformance` against an executor with no pacing at all passes every
    rule but says in its last line that the three slow-move rules were not tested."""
    from touchpath.bridge.conformance import add_arguments, run

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    args = parser.parse_args(["--cell", CELL, "--port", str(port)])
    with (
        open_session(make_config(port=port)) as session,
        ExecutorNode(KinematicMockExecutor(time_scale=0.0), CELL, session),
    ):
        code = run(args)
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert code == 0 and last == "15 of 15 rules passed (3 not tested: see their lines)", last


class _NoJumpMock(KinematicMockExecutor):
    """A mock that, like a real arm, refuses a first pose turned away from its TCP."""

    def execute(self, traj: Trajectory, should_stop: Callable[[], bool]) -> Result:
        now = absolute_rotation(self._pose[3:], self._ref)
        first = absolute_rotation(traj.poses[0][3:], traj.reference_quat_xyzw)
        turn = float(np.linalg.norm(Rotation.from_matrix(first @ now.T).as_rotvec()))
        if turn > 0.01:
            why = f"first pose is {turn:.4f} rad away from the TCP"
            return self._result(traj, "rejected", why, None, 0.0, "none")
        return super().execute(traj, should_stop)


@pytest.mark.parametrize("pass_ref", [False, True])
def test_conformance_names_the_frame_of_a_state_after_a_turned_reference(
    port: int, pass_ref: bool
) -> None:
    """After a run whose R_ref is 90 deg about z, tcp_pose's rotation is relative to it: the
    harmless move built on the identity starts a quarter turn away and is refused, and the
    rule names the trajectory and --ref-quat; given that R_ref, every rule passes."""
    ref = [0.0, 0.0, float(np.sin(np.pi / 4)), float(np.cos(np.pi / 4))]
    mock = _NoJumpMock(time_scale=1.0)
    level = [0.0, 0.0, -np.pi / 2]  # R_abs = Rot(r) R_ref = identity: the arm as it stands
    run = Trajectory(
        trajectory_id="planner-run-1",
        run_id="r",
        attempt=1,
        reference_quat_xyzw=ref,
        poses=[[0.0, 0.0, 0.0, *level], [0.01, 0.0, 0.0, *level]],
        times=[0.0, 0.5],
        control_points=[[0.0, 0.0, 0.0, *level], [0.01, 0.0, 0.0, *level]],
        max_tcp_speed_m_s=0.1,
        contact_force_threshold_n=20.0,
    )
    assert mock.execute(run, lambda: False).outcome == "reached"
    with open_session(make_config(port=port)) as session, ExecutorNode(mock, CELL, session):
        given = ref if pass_ref else [0.0, 0.0, 0.0, 1.0]
        checks = {c.name: c for c in run_checks(session, CELL, 10.0, given)}
    rule = checks["harmless trajectory gets its result"]
    if pass_ref:
        assert all(c.passed for c in checks.values()), checks
    else:
        assert not rule.passed and "1.5708 rad away" in rule.detail, rule
        assert "'planner-run-1'" in rule.detail and "--ref-quat" in rule.detail, rule


class _NoWatchdogNode(ExecutorNode):
    """A broken bridge: it never checks the planner's heartbeat during motion."""

    def _watchdog(self) -> None:
        pass


class _SilentWhenBusyNode(ExecutorNode):
    """A broken bridge: a trajectory arriving during motion gets no answer at all."""

    def _on_trajectory(self, traj: Trajectory) -> None:
        if self._current is None:
            super()._on_trajectory(traj)


@pytest.mark.parametrize(
    ("node", "rule", "why"),
    [
        (_NoWatchdogNode, "the arm stops when the planner's heartbeat stops", "motion went on"),
        (
            _SilentWhenBusyNode,
            "a trajectory during another's motion is rejected 'busy'",
            "no result",
        ),
    ],
)
def test_conformance_fails_a_bridge_without_watchdog_or_busy_answer(
    port: int, node: type[ExecutorNode], rule: str, why: str
) -> None:
    """In real time, a bridge that moves on when the planner's heartbeat stops, or that
    leaves a trajectory during motion unanswered, fails that rule and passes the others."""
    with (
        open_session(make_config(port=port)) as session,
        node(KinematicMockExecutor(time_scale=1.0), CELL, session),
    ):
        checks = {c.name: c for c in run_checks(session, CELL, timeout_s=5.0)}
    assert not checks[rule].passed and why in checks[rule].detail, checks[rule]
    assert [name for name, c in checks.items() if not c.passed] == [rule], checks


def test_conformance_fails_a_cell_with_two_executors(port: int) -> None:
    """'one executor on the cell' fails, naming both, when two answer."""
    with (
        open_session(make_config(port=port)) as session,
        ExecutorNode(KinematicMockExecutor(scene="a"), CELL, session),
        ExecutorNode(KinematicMockExecutor(scene="b"), CELL, session, exclusive=False),
    ):
        checks = {c.name: c for c in run_checks(session, CELL, timeout_s=5.0)}
    rule = checks["one executor on the cell"]
    assert not rule.passed and "scene a" in rule.detail and "scene b" in rule.detail, rule


@pytest.mark.integration
def test_the_example_bridge_passes_touchpath_conformance(
    port: int, spawn: Callable[..., subprocess.Popen[str]]
) -> None:
    """docs/bridge.md's example (touchpath.bridge.example_bridge, a vendor-controlled arm in real
    time) passes every rule, the stop, busy and watchdog rules tested; at most about 150
    lines."""
    assert len(EXAMPLE.read_text().splitlines()) <= 160
    spawn("-m", "touchpath.bridge.example_bridge", "--cell", CELL, "--port", str(port))
    conf = spawn("-m", "touchpath.cli", "conformance", "--cell", CELL, "--port", str(port))
    out, err = conf.communicate(timeout=120)
    print(out)
    assert conf.returncode == 0, out + err
    lines = [ln for ln in out.splitlines() if ln.startswith(("PASS", "FAIL"))]
    assert len(lines) == 15 and not [ln for ln in lines if "not tested" in ln], out


def test_the_example_bridge_reports_a_contact_in_the_protocols_convention(port: int) -> None:
    """The fake vendor's F/T sensor gives what the tool exerts, in the tool frame; the bridge
    turns it into the force on the object in base (out of the block: -x) and the moment
    (p - p_tcp) x f about the TCP (probe tip 5 cm below it: about +y); it retraced home."""
    from touchpath.bridge.example_bridge import ExampleBridge
    from touchpath.bridge.executor_client import ExecutorClient
    from touchpath.bridge.fake_vendor import FakeVendorArm
    from touchpath.protocol.examples import straight_trajectory

    arm = FakeVendorArm(boxes=[((0.55, -0.5, 0.0), (0.7, 0.5, 0.4))])
    with (
        open_session(make_config(port=port)) as session,
        ExecutorNode(ExampleBridge(arm), CELL, session),
        ExecutorClient(session, CELL) as client,
    ):
        assert client.wait_executor(10.0)
        time.sleep(0.3)  # the node hears the planner heartbeat
        start = client.latest_state().tcp_pose
        traj = straight_trajectory("t-block", start=(0.4, 0.0, 0.3), goal=(0.6, 0.0, 0.3),
                                   speed_m_s=0.2)  # fmt: skip
        traj = traj.model_copy(update={"poses": [[*p[:3], *start[3:]] for p in traj.poses]})
        result = client.run(traj, timeout_s=20.0)
    assert result.outcome == "contact" and result.homing == "retrace", result
    assert result.contact is not None
    f, n = np.array(result.contact.wrench[:3]), np.array(result.contact.wrench[3:])
    assert f[0] < -2.0 and abs(f[1]) < 1e-9 and abs(f[2]) < 1e-9, f
    np.testing.assert_allclose(n, np.cross([0.0, 0.0, -0.05], f), atol=1e-9)
    assert 0.54 < result.contact.pose[0] < 0.56
    np.testing.assert_allclose(arm.read_pose()[0], [0.4, 0.0, 0.3], atol=1e-6)
