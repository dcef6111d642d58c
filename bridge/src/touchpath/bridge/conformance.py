"""Conformance check a bridge author runs against a running executor on a cell.

    touchpath conformance --cell cell1 [--connect tcp/127.0.0.1:7447]
    python -m touchpath.bridge.conformance --cell cell1          (the same, without the CLI)

It plays the planner (token + heartbeat as role ``planner``) and checks, in order, one rule
of docs/protocol.md per line: presence and heartbeat, one executor on the cell, ``info``
(and that its query is finalised at once), the state stream, a harmless trajectory (a 2 mm
up-and-down move at the current TCP pose, 4 mm/s), idempotent resend of that trajectory id,
rejection of a NaN-free but invalid trajectory (too fast), the dry run when offered, that
junk on the trajectory key is ignored and a command without payload answered with an error,
a stop during a slow harmless move (a fault, not cached: after ``home`` the same id runs
again; the conformance stops and faults the arm on purpose here, and in the watchdog rule),
a second trajectory during a slow move (rejected ``busy``), the watchdog (the planner's
heartbeat stops during a slow move, its token kept: the arm must stop with a fault within
``--planner-timeout`` + 1 s), and the ``stop`` command. The three rules that act during a
slow (4 s) move say "not tested" when the executor reached its end before they could act
(faster than real time), and the summary line counts them. It prints ``PASS``/``FAIL`` per
rule; exit code 0 when every rule passes, 1 otherwise.

On a real arm: clear the workspace, keep the e-stop at hand, and check the harmless move is
harmless for your cell (``--up-m`` sets its size). Its orientation is the current TCP pose's
rotation vector relative to ``--ref-quat`` (default identity, i.e. the state's tcp_pose is
taken as given).
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import time
import uuid
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass

import zenoh

from touchpath.bridge.executor_client import PLANNER_ROLE, ExecutorClient
from touchpath.bridge.node import describe_executors
from touchpath.protocol import keys
from touchpath.protocol.errors import ProtocolError
from touchpath.protocol.liveliness import Presence
from touchpath.protocol.messages import PROTOCOL_VERSION, ExecutorState, Result, Trajectory
from touchpath.protocol.session import add_session_arguments, config_from_args, open_session

log = logging.getLogger(__name__)

WATCHDOG_MARGIN_S = 1.0
"""How soon after the executor's planner timeout (0.5 s by default, docs/protocol.md section
8) the arm must have stopped once the heartbeat stops, s: its 0.1 s period and a loaded
machine."""


@dataclass(frozen=True)
class Check:
    """Outcome of one conformance check."""

    name: str
    passed: bool
    detail: str


def harmless_trajectory(
    state: ExecutorState,
    ref_quat_xyzw: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
    up_m: float = 0.002,
    speed_m_s: float = 0.004,
) -> Trajectory:
    """Up ``up_m`` along base z and back down, from the current TCP pose, at ``speed_m_s``."""
    p = list(state.tcp_pose)
    top = [p[0], p[1], p[2] + up_m, *p[3:]]
    leg = up_m / speed_m_s
    n = 5  # samples per leg
    poses = [
        [p[0], p[1], p[2] + up_m * (i / n if i <= n else (2 * n - i) / n), *p[3:]]
        for i in range(2 * n + 1)
    ]
    times = [leg * i / n for i in range(2 * n + 1)]
    return Trajectory(
        trajectory_id=f"conformance-{uuid.uuid4().hex[:8]}",
        run_id="conformance",
        attempt=1,
        reference_quat_xyzw=list(ref_quat_xyzw),
        poses=poses,
        times=times,
        control_points=[p, top, p],
        max_tcp_speed_m_s=2 * speed_m_s,
        contact_force_threshold_n=20.0,
    )


def too_fast_trajectory(base: Trajectory) -> Trajectory:
    """Same start, but 1 m along x in 1 ms: finite, well-formed, and 1000 m/s."""
    p = base.poses[0]
    far = [p[0] + 1.0, *p[1:]]
    return base.model_copy(
        update={
            "trajectory_id": f"conformance-invalid-{uuid.uuid4().hex[:8]}",
            "poses": [p, far],
            "times": [0.0, 0.001],
            "control_points": [p, far],
            "max_tcp_speed_m_s": 1000.0,
        }
    )


class _Rules:
    """The conformance rules, one method each, against the executor of ``cell`` through
    ``client``; each returns a detail line or raises (see :func:`run_checks`)."""

    def __init__(
        self,
        session: zenoh.Session,
        cell: str,
        client: ExecutorClient,
        timeout_s: float,
        ref_quat_xyzw: Sequence[float],
        up_m: float,
        planner_timeout_s: float = 0.5,
    ) -> None:
        self.planner_timeout_s = planner_timeout_s
        self.session = session
        self.cell = cell
        self.client = client
        self.timeout_s = timeout_s
        self.ref_quat_xyzw = ref_quat_xyzw
        self.up_m = up_m
        self.harmless: list[Trajectory] = []
        """The harmless trajectory once it has run (later rules resend or reuse it)."""
        self.harmless_from: ExecutorState | None = None
        """The state it was built from."""

    def presence(self) -> str:
        if not self.client.wait_executor(self.timeout_s):
            raise AssertionError("no alive/executor token with heartbeat and trajectory subscriber")
        age = self.client.executor.heartbeat_age()
        return f"token present, heartbeat age {age:.3f} s"

    def one_executor(self) -> str:
        seen = describe_executors(self.session, self.cell, self.timeout_s)
        assert len(seen) == 1, f"{len(seen)} executors answer on the cell: {seen}"
        return seen[0]

    def info(self) -> str:
        i = self.client.info(self.timeout_s)
        assert i.protocol_version == PROTOCOL_VERSION
        assert len(i.joint_limits) == i.dof
        return f"{i.robot}, dof {i.dof}, {i.max_tcp_speed_m_s} m/s, features {i.features}"

    def finalised(self) -> str:
        # A get ends with the replier's final message, sent when it drops the query; one
        # kept alive (e.g. queued after replying) leaves every client waiting its timeout.
        t0 = time.monotonic()
        replies = list(self.session.get(keys.info(self.cell), timeout=self.timeout_s))
        took = time.monotonic() - t0
        assert replies, "no reply"
        assert took < min(1.0, self.timeout_s / 2), (
            f"the info query ended after {took:.2f} s: the executor does not drop "
            "(finalise) queries after replying"
        )
        return f"info query finished in {took * 1000:.0f} ms"

    def state_stream(self) -> str:
        first = self.client.latest_state(self.timeout_s)
        t0 = time.monotonic()
        n0 = self.client.states_received
        self.client.wait_state(lambda s: s.seq >= first.seq + 10, self.timeout_s)
        rate = (self.client.states_received - n0) / max(time.monotonic() - t0, 1e-6)
        assert first.mode in ("idle", "stopped"), f"executor not idle: {first.mode}"
        return f"mode {first.mode}, about {rate:.0f} Hz"

    def _frame_hint(self, state: ExecutorState) -> str:
        """Why a harmless move may start a rotation away from the arm, when the state says."""
        tid = state.trajectory_id
        if tid is None or tid.startswith(("conformance-", "conf-")):
            return ""
        return (
            f" (the state names trajectory {tid!r}: its tcp_pose rotation is relative to that "
            f"trajectory's R_ref, and the harmless move took --ref-quat {list(self.ref_quat_xyzw)}"
            "; pass that trajectory's reference_quat_xyzw as --ref-quat)"
        )

    def harmless_run(self) -> str:
        state = self.client.latest_state(self.timeout_s)
        traj = harmless_trajectory(state, self.ref_quat_xyzw, self.up_m)
        self.harmless.append(traj)
        self.harmless_from = state
        result = self.client.run(traj, self.timeout_s + traj.times[-1])
        assert result.trajectory_id == traj.trajectory_id
        assert (result.run_id, result.attempt) == (traj.run_id, traj.attempt)
        assert result.outcome in ("reached", "contact"), (
            f"{result.outcome}: {result.reason}{self._frame_hint(state)}"
        )
        return f"outcome {result.outcome}, distance {result.distance_m:.4f} m"

    def resend(self) -> str:
        assert self.harmless, "no harmless trajectory ran"
        t0 = time.monotonic()
        again = self.client.run(self.harmless[0], self.timeout_s)
        took = time.monotonic() - t0
        assert again.trajectory_id == self.harmless[0].trajectory_id
        assert took < self.harmless[0].times[-1], f"took {took:.2f} s: did it move again?"
        return f"cached result in {took * 1000:.0f} ms"

    def invalid(self) -> str:
        base = (
            self.harmless[0] if self.harmless else harmless_trajectory(self.client.latest_state())
        )
        bad = too_fast_trajectory(base)
        result = self.client.run(bad, self.timeout_s)
        assert result.outcome == "rejected", f"outcome {result.outcome}, expected rejected"
        assert result.reason, "rejection without a reason"
        assert result.distance_m == 0.0, f"moved {result.distance_m} m before rejecting"
        return f"rejected: {result.reason}"

    def _settled_joints(self, tol_rad: float = 2e-5, span: int = 10) -> list[float]:
        """The joints once the arm is at rest: two states ``span`` apart in the stream within
        ``tol_rad`` of each other. A simulated arm is still settling for a while after the
        previous rule's motion ended (3 mrad were seen), which is not the check's doing; a
        real arm holding position moves far less than the rule's 1e-4 rad. After
        ``timeout_s`` the last joints are taken, and the rule judges them."""
        deadline = time.monotonic() + self.timeout_s
        prev = self.client.latest_state(self.timeout_s)
        while time.monotonic() < deadline:
            later = prev.seq + span
            now = self.client.wait_state(lambda s, later=later: s.seq >= later, self.timeout_s)
            pairs = zip(prev.joint_positions, now.joint_positions, strict=True)
            moved = max(abs(a - b) for a, b in pairs)
            prev = now
            if moved < tol_rad:
                break
        return list(prev.joint_positions)

    def dry_run(self) -> str:
        features = self.client.info(self.timeout_s).features
        if "check" not in features:
            return "no 'check' in features: dry run not offered (optional)"
        base = (
            self.harmless[0] if self.harmless else harmless_trajectory(self.client.latest_state())
        )
        before = self._settled_joints()
        bad = too_fast_trajectory(base).model_copy(update={"trajectory_id": "conf-check-bad"})
        reply = self.client.check(bad, self.timeout_s)
        assert reply.trajectory_id == bad.trajectory_id, "reply for another trajectory"
        assert not reply.ok, "a too-fast trajectory passed the check"
        kind = reply.reason_kind
        assert kind in ("speed", "workspace"), f"reason_kind {kind}: 1 m in 1 ms is speed"
        assert reply.sample_index is not None and reply.pose is not None
        good = base.model_copy(update={"trajectory_id": "conf-check-good"})
        ok = self.client.check(good, self.timeout_s)
        hint = self._frame_hint(self.harmless_from or self.client.latest_state())
        assert ok.ok, f"the harmless trajectory failed the check: {ok.reason}{hint}"
        after = self.client.latest_state(self.timeout_s).joint_positions
        moved = max(abs(a - b) for a, b in zip(before, after, strict=True))
        assert moved < 1e-4, f"joints moved {moved:.2g} rad during check"
        return f"too fast: {kind} at sample {reply.sample_index}; harmless: ok"

    def junk(self) -> str:
        self.client.send_raw(b"\xc1 not msgpack")
        self.client.send_raw(json.dumps({"kind": "trajectory"}).encode())
        self.client.info(self.timeout_s)
        return "still answering after junk"

    def empty_command(self) -> str:
        t0 = time.monotonic()
        replies = list(self.session.get(keys.command(self.cell), timeout=self.timeout_s))
        took = time.monotonic() - t0
        assert replies, f"no reply within {took:.1f} s"
        assert replies[0].err is not None, "answered as if it were a command"
        return "reply error: " + replies[0].err.payload.to_bytes().decode(errors="replace")

    def _slow_move(self, what: str) -> tuple[Trajectory, float] | str:
        """Send a slow harmless move (4 s for 2 mm, so ``what`` lands while it runs) and wait
        until the state shows it executing: the trajectory and its send time, or, when the
        move ended first (an executor faster than real time), the "not tested" detail."""
        state = self.client.latest_state(self.timeout_s)
        # At the harmless move's 1 s, a loaded machine once answered a stop after the move
        # had reached.
        slow = self.up_m / 2.0
        traj = harmless_trajectory(state, self.ref_quat_xyzw, self.up_m, speed_m_s=slow)
        sent = time.monotonic()
        self.client.send(traj)
        deadline = sent + self.timeout_s
        while True:  # until the move is seen executing (or has already ended)
            st = self.client.latest_state(self.timeout_s)
            if st.mode == "executing" and st.trajectory_id == traj.trajectory_id:
                return traj, sent
            try:
                done = self.client.wait_result(traj.trajectory_id, 0.01)
            except TimeoutError:
                assert time.monotonic() < deadline, "the harmless move was never executing"
                continue
            assert done.outcome == "reached", (
                f"the slow harmless move ended {done.outcome} before {what} could be sent: "
                f"{done.reason}{self._frame_hint(state)}"
            )
            return (
                f"not tested: the move ended ({done.outcome}) before {what} could be sent "
                "(an executor faster than real time); run it in real time to test this"
            )

    @staticmethod
    def _outran(first: Result, traj: Trajectory, sent: float) -> str:
        """The "not tested" detail when ``first`` reached sooner than the move lasts (the
        executor outran the wall clock, so what was sent came after the end), else ""."""
        took = time.monotonic() - sent
        if first.outcome == "reached" and took < traj.times[-1]:
            return (
                f"not tested: the move reached after {took:.2f} s of its {traj.times[-1]:.1f} s "
                "(an executor faster than real time); run it in real time to test this"
            )
        return ""

    def _home_to_idle(self, traj: Trajectory) -> None:
        home = self.client.command("home", self.timeout_s + 2 * traj.times[-1])
        assert home.ok, f"home refused: {home.reason}"
        try:
            self.client.wait_state(lambda st: st.mode == "idle", self.timeout_s)
        except TimeoutError:
            mode = self.client.latest_state(self.timeout_s).mode
            raise AssertionError(f"mode {mode} after home, expected idle") from None

    def fault_not_cached(self) -> str:
        running = self._slow_move("a stop")
        if isinstance(running, str):
            return running
        traj, sent = running
        stopped = self.client.command("stop", self.timeout_s)
        assert stopped.ok, stopped.reason
        first = self.client.wait_result(traj.trajectory_id, self.timeout_s + traj.times[-1])
        outran = self._outran(first, traj, sent)
        if outran:
            return outran
        assert first.outcome == "fault", f"stop during motion gave {first.outcome}"
        self._home_to_idle(traj)
        again = self.client.run(traj, self.timeout_s + traj.times[-1])
        assert again.outcome in ("reached", "contact"), (
            f"resend after home gave {again.outcome} ({again.reason}): a fault must not be cached"
        )
        return f"fault ({first.reason}); home; the same id then {again.outcome}"

    def busy(self) -> str:
        running = self._slow_move("a second trajectory")
        if isinstance(running, str):
            return running
        traj, sent = running
        second = traj.model_copy(update={"trajectory_id": f"{traj.trajectory_id}-second"})
        answer = self.client.run(second, self.timeout_s)
        first = self.client.wait_result(traj.trajectory_id, self.timeout_s + traj.times[-1])
        busy = answer.outcome == "rejected" and answer.reason == "busy"
        outran = "" if busy else self._outran(first, traj, sent)
        if outran:
            return outran
        assert busy, (
            f"a trajectory during another's motion gave {answer.outcome} ({answer.reason!r}); "
            "expected rejected, reason 'busy'"
        )
        assert first.outcome in ("reached", "contact"), (
            f"the move under way gave {first.outcome} ({first.reason}) after the busy answer"
        )
        return f"rejected 'busy'; the move under way then {first.outcome}"

    def watchdog(self) -> str:
        presence = self.client.presence
        assert presence is not None, "conformance runs as the planner"
        running = self._slow_move("the heartbeat's silence")
        if isinstance(running, str):
            return running
        traj, sent = running
        silent = time.monotonic()
        presence.stop_heartbeat()  # a frozen planner: the token stays, the beats stop
        try:
            first = self.client.wait_result(traj.trajectory_id, self.timeout_s + traj.times[-1])
            halted = time.monotonic() - silent
        finally:
            # Back as a planner that beats again (a fresh token: the old one is closed).
            presence.close()
            self.client.presence = Presence(
                self.session, self.cell, PLANNER_ROLE, sender="conformance"
            )
        outran = self._outran(first, traj, sent)
        if outran:
            return outran
        assert first.outcome == "fault", (
            f"motion went on without the planner's heartbeat: {first.outcome} after "
            f"{halted:.2f} s ({first.reason}); expected fault, 'planner heartbeat lost'"
        )
        limit = self.planner_timeout_s + WATCHDOG_MARGIN_S
        assert halted < limit, (
            f"the arm stopped {halted:.2f} s after the last beat, over {limit:g} s "
            f"(--planner-timeout {self.planner_timeout_s:g} s + {WATCHDOG_MARGIN_S:g} s)"
        )
        time.sleep(0.3)  # two heartbeat periods: the executor hears the planner again
        self._home_to_idle(traj)
        return f"fault ({first.reason}) {halted:.2f} s after the heartbeat stopped; home; idle"

    def stop(self) -> str:
        reply = self.client.command("stop", self.timeout_s, command_id="conformance-stop")
        assert reply.command_id == "conformance-stop"
        assert reply.ok, reply.reason
        return "stop acknowledged"


def run_checks(
    session: zenoh.Session,
    cell: str,
    timeout_s: float = 10.0,
    ref_quat_xyzw: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
    up_m: float = 0.002,
    planner_timeout_s: float = 0.5,
) -> list[Check]:
    """Run every check against the executor of ``cell``; stops early if it is absent.
    ``planner_timeout_s``: the executor's own planner timeout (its ``--planner-timeout``)."""
    checks: list[Check] = []

    def check(name: str, fn: Callable[[], str]) -> bool:
        try:
            detail = fn()
            checks.append(Check(name, True, detail))
            return True
        except Exception as exc:  # a failed check is a report line, not a crash
            checks.append(Check(name, False, f"{type(exc).__name__}: {exc}"))
            return False

    with ExecutorClient(session, cell, sender="conformance") as client:
        rules = _Rules(session, cell, client, timeout_s, ref_quat_xyzw, up_m, planner_timeout_s)
        if not check("presence and heartbeat", rules.presence):
            return checks
        # The executor must hear our planner heartbeat before it moves.
        time.sleep(0.3)  # two heartbeat periods: let it see us (there is no ack to wait on)
        for name, fn in (
            ("one executor on the cell", rules.one_executor),
            ("info answers", rules.info),
            ("queries are finalised after the reply", rules.finalised),
            ("state streams", rules.state_stream),
            ("harmless trajectory gets its result", rules.harmless_run),
            ("resent trajectory id gives the cached result", rules.resend),
            ("invalid trajectory is rejected without motion", rules.invalid),
            ("check answers without motion", rules.dry_run),
            ("junk on the trajectory key is ignored", rules.junk),
            ("a command without payload gets an error reply", rules.empty_command),
            ("a fault is not cached: after home the same id runs", rules.fault_not_cached),
            ("a trajectory during another's motion is rejected 'busy'", rules.busy),
            ("the arm stops when the planner's heartbeat stops", rules.watchdog),
            ("stop command is answered", rules.stop),
        ):
            check(name, fn)
    return checks


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags: timeout, harmless-move size, reference quaternion, --json, session flags."""
    parser.add_argument("--timeout", type=float, default=10.0, help="per-check timeout, s")
    parser.add_argument("--up-m", type=float, default=0.002, help="harmless move height, m")
    parser.add_argument(
        "--ref-quat",
        default="0,0,0,1",
        metavar="X,Y,Z,W",
        help="reference orientation of the harmless move",
    )
    parser.add_argument(
        "--planner-timeout",
        type=float,
        default=0.5,
        metavar="S",
        help="the executor's planner heartbeat timeout, s (its own --planner-timeout): the "
        "watchdog rule wants the arm stopped within S + 1 s of the last beat",
    )
    parser.add_argument("--json", action="store_true", help="print the checks as JSON")
    add_session_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Run the checks and print them; 0 if all passed, 1 otherwise."""
    ref = [float(v) for v in args.ref_quat.split(",")]
    try:
        config = config_from_args(args)
    except ProtocolError as exc:  # an unusable --secure folder, another cell's certificates
        print(f"conformance: {exc}", file=sys.stderr)
        return 2
    with open_session(config) as session:
        checks = run_checks(session, args.cell, args.timeout, ref, args.up_m, args.planner_timeout)
    passed = sum(c.passed for c in checks)
    untested = sum(c.passed and c.detail.startswith("not tested") for c in checks)
    if args.json:
        print(json.dumps([asdict(c) for c in checks], indent=2))
    else:
        print(f"conformance of the executor on cell {args.cell!r} (docs/protocol.md):")
        for c in checks:
            print(f"{'PASS' if c.passed else 'FAIL'}  {c.name}: {c.detail}")
        skipped = f" ({untested} not tested: see their lines)" if untested else ""
        print(f"{passed} of {len(checks)} rules passed{skipped}")
    return 0 if checks and passed == len(checks) else 1


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m touchpath.bridge.conformance``."""
    parser = argparse.ArgumentParser(
        prog="python -m touchpath.bridge.conformance", description=__doc__
    )
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
