"""The MuJoCo executor: follows trajectories on the simulated arm and reports contacts.

Behaviour (docs/conventions.md, "Executor behaviour every backend shares"):

* Before anything moves, a trajectory is checked, in this order, and rejected with a reason:
  non-finite values, a frame other than ``base``, a TCP position outside the workspace
  (:class:`Workspace`), a TCP speed or rotation rate over the limit, a sample unreachable by
  IK (or a branch flip), a joint speed over its limit. A rejected trajectory moves no joint.
* Then the scene is reset (the cart parked again, each attempt meets the same scene) and the
  arm placed at the IK solution of the first pose (seeded from the task's
  ``ik_seed_joints_rad``, so the same path always takes the same branch; the class docstring
  says what happens when IK from the seed fails): in simulation the arm starts every attempt
  exactly at the start pose.
* The path is followed at 1 kHz; ``should_stop()`` is polled every tick. When ``|f|`` exceeds
  the trajectory's threshold the arm stops and the contact (pose relative to R_ref as a
  rotation vector, wrench, joints, progress, time) is reported after the arm has returned to
  the start: by a reset of the simulation (``homing="reset"``, default) or by retracing the
  executed part backwards (``homing="retrace"``), as ``Result.homing`` says.
* Reaching the end of the path without contact is ``reached``; the arm stays at the goal.
* A stop request during motion ends the trajectory as ``fault`` (reason says stopped); the arm
  holds where it stopped.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any, Literal, NamedTuple

import numpy as np

from touchpath.bridge.executor import Executor
from touchpath.protocol.messages import (
    CheckReply,
    Command,
    CommandReply,
    ExecutorInfo,
    ExecutorState,
    Mode,
    Result,
    Trajectory,
    WorkspaceLimits,
)
from touchpath.simulator.arm import DOF, PAPER_ARM, ArmSpec, get_arm
from touchpath.simulator.follow import JointPlan, TrackOutcome, follow, tick_references
from touchpath.simulator.ik import IKSolver
from touchpath.simulator.model import ArmModel, build_model
from touchpath.simulator.outcomes import contact_at, rejected, stopped_in_planning
from touchpath.simulator.pose import absolute_rotations, quat_xyzw_to_matrix, relative_rotvec
from touchpath.simulator.sim import ArmSim
from touchpath.simulator.start_pose import START_CANDIDATES as START_CANDIDATES
from touchpath.simulator.start_pose import ik_start, reset_to, return_to_start, task_start_q
from touchpath.simulator.validate import (
    STOPPED_KIND,
    Verdict,
    jacobian_margins,
    validate_trajectory,
)
from touchpath.simulator.workspace import DEFAULT_WORKSPACE, Workspace

__all__ = [
    "DEFAULT_WORKSPACE",
    "HOME_Q",
    "MAX_TCP_ANGULAR_SPEED",
    "MAX_TCP_SPEED",
    "MujocoExecutor",
    "Workspace",
]

MAX_TCP_SPEED = 1.0  # m/s, the executor's own ceiling whatever the trajectory asks
MAX_TCP_ANGULAR_SPEED = 2.0  # rad/s
START_TOLERANCE_M = 0.005  # with no_jump: how far the first pose may be from the TCP
START_TOLERANCE_RAD = 0.01
# A ready pose of the paper's arm: TCP near (0.5, 0, 0.3) m in the base frame, pointing down.
HOME_Q = PAPER_ARM.home_q

HomingMode = Literal["reset", "retrace"]


class _Snapshot(NamedTuple):
    mode: Mode
    q: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    wrench: np.ndarray
    trajectory_id: str | None
    progress: float
    R_ref: np.ndarray  # (3, 3) the frame of the pose's rotation vector


class MujocoExecutor(Executor):
    """The simulated arm as an :class:`touchpath.bridge.executor.Executor`.

    ``scene``: anything ``touchpath.scenes.task.load_task`` takes: a scene name (a folder of
    ``scenes/src/touchpath/scenes/``), a folder holding ``task.json`` or a task-file path, so a
    scene outside the repository needs no listing in ``touchpath.scenes.catalog`` (None: the
    bare arm over a floor). On the paper's arm the start configuration is the IK solution of
    the task's first control point from its ``ik_seed_joints_rad`` (else from 20 random
    restarts, else the raw seed: ``touchpath.simulator.start_pose.task_start_q``), and path IK
    starts from it, so the seed chooses the arm's branch (scenes/README.md, "Writing a
    scene"); ``Result.distance_m`` is the TCP path length travelled (to the contact, if any);
    ``seed`` perturbs the scene and seeds the noise; ``noise_sigma`` (N, N m) is the wrench
    noise (None: the task's Table 3 level, 0 without a task); ``realtime`` paces motion to the
    wall clock; ``homing`` is how the arm returns after a contact. ``obstacles`` and
    ``held_geoms`` (see :func:`touchpath.simulator.model.build_model`) add test geometry. ``arm``:
    the robot (``touchpath.simulator.arm.ARMS`` name or spec; the paper's by default); ``workspace``
    defaults to that arm's reach about its shoulder.
    """

    def __init__(
        self,
        scene: str | None = None,
        *,
        seed: int = 0,
        noise_sigma: float | None = None,
        realtime: bool = False,
        homing: HomingMode = "reset",
        workspace: Workspace | None = None,
        max_tcp_speed: float = MAX_TCP_SPEED,
        obstacles: Any = (),
        held_geoms: Any = None,
        arm: str | ArmSpec = PAPER_ARM,
        no_jump: bool = False,
    ) -> None:
        if homing not in ("reset", "retrace"):
            raise ValueError(f"homing must be 'reset' or 'retrace', got {homing!r}")
        self.realtime = realtime
        self.no_jump = no_jump
        self.homing: HomingMode = homing
        self.robot = get_arm(arm) if isinstance(arm, str) else arm
        if workspace is None:
            paper = self.robot is PAPER_ARM
            robot = self.robot
            workspace = DEFAULT_WORKSPACE if paper else Workspace(robot.shoulder, robot.reach_m)
        self.workspace = workspace
        self.max_tcp_speed = float(max_tcp_speed)
        self._extra = {"obstacles": obstacles, "held_geoms": held_geoms, "arm": self.robot}
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._busy = False
        self._R_ref = np.eye(3)
        self.last_timing: dict[str, float] = {}
        """Wall times of the last accepted trajectory: ``plan_s`` (checks + IK), ``follow_s``
        (the 1 kHz loop), ``homing_s``, and ``ticks`` (physics steps of the path)."""
        self._load(scene, seed, noise_sigma)

    # --- scene --------------------------------------------------------------------------

    def _load(self, scene: str | None, seed: int, noise_sigma: float | None) -> None:
        task = None
        if scene is not None:
            from touchpath.scenes.task import load_task  # scenes is light; imported where needed

            task = load_task(scene)
        sigma = noise_sigma if noise_sigma is not None else (task.noise_sigma if task else 0.0)
        arm = build_model(task, seed, **self._extra)
        self.scene = scene
        self.task = task
        self.seed = seed
        self.noise_sigma = float(sigma)
        self.arm: ArmModel = arm
        self.sim = ArmSim(arm, noise_sigma=self.noise_sigma, seed=seed)
        self.ik = IKSolver(arm)
        self._check_ik = IKSolver(arm)  # the check thread's own: execute's is never shared
        self.home_q = task_start_q(self.task, self.robot, self.ik)
        self.start_q = self.home_q.copy()
        self._reset_to(self.home_q)
        self._snap("idle", None, 0.0, np.zeros(6))

    def _reset_to(self, q: np.ndarray) -> None:
        reset_to(self.sim, q)

    # --- Executor interface ---------------------------------------------------------------

    def info(self) -> ExecutorInfo:
        """Robot name, DOF, joint limits (rad), DH table, max TCP speed, features."""
        return ExecutorInfo(
            sender="mujoco",
            robot=self.robot.robot,
            dof=DOF,
            joint_limits=self.robot.joint_limits.tolist(),
            max_tcp_speed_m_s=self.max_tcp_speed,
            dh=[list(row) for row in self.robot.dh],
            features=["reset_scene", "noise", "check"],
            scene=self.scene,
            workspace=WorkspaceLimits(
                center=list(self.workspace.center),
                radius_m=self.workspace.radius_m,
                z_min_m=self.workspace.z_min_m,
            ),
        )

    def configure(self, cmd: Command) -> CommandReply:
        """Handle ``home``, ``stop`` and ``reset_scene`` (scene, seed, noise_sigma)."""

        def reply(ok: bool, reason: str = "") -> CommandReply:
            return CommandReply(sender="mujoco", command_id=cmd.command_id, ok=ok, reason=reason)

        if cmd.action == "stop":
            self.stop()
            return reply(True)
        if self._busy:
            return reply(False, f"busy executing; {cmd.action} refused (send stop first)")
        if cmd.action == "home":
            self.home()
            return reply(True)
        if cmd.action == "reset_scene":
            scene = cmd.scene if cmd.scene is not None else self.scene
            seed = cmd.seed if cmd.seed is not None else self.seed
            sigma = cmd.noise_sigma if cmd.noise_sigma is not None else self.noise_sigma
            try:
                with self._lock:
                    self._load(scene, seed, sigma)
            except Exception as exc:  # a bad scene name must not kill the server
                return reply(False, f"reset_scene failed: {exc}")
            return reply(True)
        return reply(False, f"unknown action {cmd.action!r}; valid: home, stop, reset_scene")

    def home(self) -> None:
        """Return to the start pose of the last trajectory (the task start before any)."""
        with self._lock:
            self._stop.clear()
            self._reset_to(self.start_q)
            self._snap("idle", None, 0.0, np.zeros(6))

    def stop(self) -> None:
        """Stop motion at the next tick (the arm holds where it is)."""
        self._stop.set()

    def state(self) -> ExecutorState:
        """Latest snapshot: mode, joints, TCP pose (rel. current R_ref), wrench, progress."""
        s = self._state
        pose = np.concatenate([s.position, relative_rotvec(s.rotation, s.R_ref)])
        return ExecutorState(
            sender="mujoco",
            mode=s.mode,
            joint_positions=s.q.tolist(),
            tcp_pose=pose.tolist(),
            wrench=s.wrench.tolist(),
            trajectory_id=s.trajectory_id,
            progress=s.progress,
        )

    def _snap(self, mode: Mode, traj_id: str | None, progress: float, wrench: np.ndarray) -> None:
        # The pose is relative to the trajectory's R_ref while one is running or stopped,
        # to the identity when idle (ExecutorState's convention).
        R_ref = self._R_ref if traj_id is not None else np.eye(3)
        pos, rot = self.sim.tcp()
        self._state = _Snapshot(mode, self.sim.joints(), pos, rot, wrench, traj_id, progress, R_ref)

    def execute(self, traj: Trajectory, should_stop: Callable[[], bool]) -> Result:
        """Check, then follow ``traj``; returns the Result (see the module docstring)."""
        with self._lock:
            self._busy = True
            self._stop.clear()
            try:
                return self._execute(traj, should_stop)
            finally:
                self._busy = False

    def _validate(
        self, traj: Trajectory, ik: IKSolver, should_stop: Callable[[], bool] | None = None
    ) -> Verdict:
        # Both after the checks of the values alone: a 1e200 rad rotation vector is refused
        # as such, before anything turns it into a matrix.
        if self.no_jump:
            # Within the tolerance the arm starts where it is: IK from its joints, its branch.
            return validate_trajectory(
                traj, ik, self.workspace, self.max_tcp_speed, MAX_TCP_ANGULAR_SPEED,
                self.sim.joints, should_stop, lambda: self._jump(traj),
            )  # fmt: skip
        return validate_trajectory(
            traj, ik, self.workspace, self.max_tcp_speed, MAX_TCP_ANGULAR_SPEED,
            lambda: ik_start(traj, self.sim, self.home_q), should_stop,
        )  # fmt: skip

    def _jump(self, traj: Trajectory) -> str:
        """With ``no_jump``: why the first pose is too far from the TCP to start at ("" when
        it is within :data:`START_TOLERANCE_M` and :data:`START_TOLERANCE_RAD`), the
        orientations compared absolute (docs/protocol.md section 6)."""
        pos, rot = self.sim.tcp()
        first = np.asarray(traj.poses[0], dtype=float)
        R_ref = quat_xyzw_to_matrix(np.asarray(traj.reference_quat_xyzw, dtype=float))
        R_first = absolute_rotations(first[3:], R_ref)[0]
        gap_m = float(np.linalg.norm(first[:3] - pos))
        gap_rad = float(np.linalg.norm(relative_rotvec(R_first, rot)))
        if gap_m <= START_TOLERANCE_M and gap_rad <= START_TOLERANCE_RAD:
            return ""
        return (
            f"first pose is {gap_m * 1000:.1f} mm, {gap_rad:.4f} rad away from the TCP "
            f"(at most {START_TOLERANCE_M * 1000:.0f} mm, {START_TOLERANCE_RAD} rad; the arm "
            "never jumps: home first, or start the trajectory where the arm is)"
        )

    def check(self, traj: Trajectory) -> CheckReply:
        """Dry run of every check :meth:`execute` makes, with the check thread's own IK
        solver (no motion, no change to the arm); margins are the smallest Jacobian singular
        value per sample."""
        ik = self._check_ik
        verdict = self._validate(traj, ik)
        times = np.asarray(traj.times, dtype=float)
        if verdict.plan is None:
            return CheckReply.failed(traj, verdict.sample, verdict.kind, verdict.reason)
        return CheckReply.passed(traj, jacobian_margins(ik, verdict.plan, times).tolist())

    def _execute(self, traj: Trajectory, should_stop: Callable[[], bool]) -> Result:
        q_now = self.sim.joints()
        times = np.asarray(traj.times, dtype=float)  # (M,)
        t_plan = time.perf_counter()

        def stop_now() -> bool:
            return self._stop.is_set() or should_stop()

        verdict = self._validate(traj, self.ik, stop_now)  # a stop ends planning too
        if verdict.kind == STOPPED_KIND or verdict.plan is None:
            return self._refusal(traj, verdict, q_now)
        plan = verdict.plan
        R_ref = quat_xyzw_to_matrix(np.asarray(traj.reference_quat_xyzw, dtype=float))
        q_ref, qd_ref = self._place_at_start(traj, plan, R_ref)
        t_follow = time.perf_counter()
        out = self._follow(traj, q_ref, qd_ref, stop_now)
        t_end = time.perf_counter()
        self.last_timing = {
            "plan_s": t_follow - t_plan,
            "follow_s": t_end - t_follow,
            "homing_s": 0.0,
            "ticks": float(out.tick + 1),
        }
        return self._ending(traj, plan, R_ref, times, out, (q_ref, qd_ref), stop_now, t_end)

    def _refusal(self, traj: Trajectory, verdict: Verdict, q_now: np.ndarray) -> Result:
        """The Result of a trajectory that does not move: stopped during planning (a fault),
        or rejected by a check."""
        if verdict.kind == STOPPED_KIND:
            self._snap("stopped", None, 0.0, np.zeros(6))
            return stopped_in_planning(traj, q_now)
        return rejected(traj, verdict.reason, q_now)

    def _place_at_start(
        self, traj: Trajectory, plan: JointPlan, R_ref: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Accepted: place the arm at the start (simulation reset); the per-tick joint
        references ``(q_ref, qd_ref)`` to follow."""
        self._R_ref = R_ref
        self.start_q = plan.q[0].copy()
        self._reset_to(self.start_q)
        self.sim.sensor.reseed(traj.attempt)
        _, q_ref, qd_ref = tick_references(plan, self.sim.dt)
        return q_ref, qd_ref

    def _follow(
        self,
        traj: Trajectory,
        q_ref: np.ndarray,
        qd_ref: np.ndarray,
        stop_now: Callable[[], bool],
    ) -> TrackOutcome:
        """Run the 1 kHz loop along the references, snapshotting the state every tick."""
        T = len(q_ref)
        tid = traj.trajectory_id

        def on_tick(k: int, wrench: np.ndarray) -> None:
            self._snap("executing", tid, min(1.0, (k + 1) / T), wrench)

        self._snap("executing", tid, 0.0, np.zeros(6))
        return follow(
            self.sim,
            q_ref,
            qd_ref,
            float(traj.contact_force_threshold_n),
            stop_now,
            realtime=self.realtime,
            on_tick=on_tick,
        )

    def _ending(
        self,
        traj: Trajectory,
        plan: JointPlan,
        R_ref: np.ndarray,
        times: np.ndarray,
        out: TrackOutcome,
        refs: tuple[np.ndarray, np.ndarray],
        stop_now: Callable[[], bool],
        t_end: float,
    ) -> Result:
        """The Result of a followed trajectory: reached, stopped (a fault), or a contact,
        reported once the arm is back at the start."""
        tid = traj.trajectory_id
        base: dict[str, Any] = {"sender": "mujoco", "distance_m": out.distance_m}
        if out.status == "reached":
            self._snap("idle", None, 0.0, out.wrench)
            return Result.ending(
                traj,
                "reached",
                final_joint_positions=self.sim.joints().tolist(),
                homing="none",
                **base,
            )
        # Times reported are the trajectory's own: map back through any slowdown.
        t_path = float(np.interp(out.time_s, plan.t, plan.t_path))
        if out.status == "stopped":
            self._snap("stopped", tid, t_path / times[-1], out.wrench)
            return Result.ending(
                traj,
                "fault",
                reason=f"stopped on request at t = {t_path:.3f} s (stop or heartbeat lost)",
                final_joint_positions=self.sim.joints().tolist(),
                homing="none",
                **base,
            )
        contact = contact_at(out, t_path, times, R_ref)
        self._snap("homing", tid, t_path / times[-1], out.wrench)
        homing = return_to_start(
            self.sim, self.homing, self.start_q, *refs, out.tick, stop_now, self.realtime
        )
        self.last_timing["homing_s"] = time.perf_counter() - t_end
        self._snap("idle", None, 0.0, np.zeros(6))
        return Result.ending(
            traj,
            "contact",
            contact=contact,
            final_joint_positions=self.sim.joints().tolist(),
            homing=homing,
            **base,
        )
