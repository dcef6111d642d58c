"""Following a sampled Cartesian path at 1 kHz: checks, joint-space plan, and the tick loop.

A path is ``poses`` (M, 6) ``[x, y, z, rx, ry, rz]`` (base frame, rotation vectors relative to
``R_ref``) at ``times`` (M,) s from the start. The executor:

1. checks the Cartesian speed between samples (:func:`check_tcp_speed`);
2. resamples the path every ``ik_dt`` (linear interpolation of the pose components, the same
   space the planner's spline lives in) and solves IK along it, warm-started
   (:func:`plan_joints`), then checks joint speeds (:func:`check_joint_speed`);
3. interpolates joint references per 1 ms tick (:func:`tick_references`) and runs
   :func:`follow`, which steps the physics, senses the wrench and stops on contact.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import NamedTuple

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from touchpath.geometry.path import segment_speeds
from touchpath.simulator.arm import DOF, JOINT_VEL_LIMITS
from touchpath.simulator.ik import STOPPED, IKSolver
from touchpath.simulator.pose import absolute_rotations
from touchpath.simulator.sim import ArmSim

__all__ = [
    "JointPlan",
    "TrackOutcome",
    "check_joint_speed",
    "check_tcp_speed",
    "follow",
    "plan_joints",
    "resample",
    "retrace",
    "slow_for_joint_limits",
    "tick_references",
]

SPEED_TOLERANCE = 1.02  # 2 % over a limit is rounding in the planner's timing, not a fault


class JointPlan(NamedTuple):
    """IK nodes of a path: execution times ``t`` (K,) s, joints ``q`` (K, 6) rad, poses (K, 6)
    and ``t_path`` (K,) s, each node's time in the trajectory (equal to ``t`` unless
    :func:`slow_for_joint_limits` stretched the timing)."""

    t: np.ndarray
    q: np.ndarray
    poses: np.ndarray
    t_path: np.ndarray


class TrackOutcome(NamedTuple):
    """How :func:`follow` ended (the servo tracking one trajectory; not the method's
    ``touchpath.method.loop.FollowOutcome``, which the planner makes of a ``Result``).

    ``status`` is ``reached``, ``contact`` or ``stopped``; ``time_s`` is the path time of the
    measurement; ``q`` (6,) rad, ``position`` (3,) m and ``rotation`` (3, 3) the arm state the
    wrench (6,) was measured at; ``distance_m`` the TCP distance travelled; ``tick`` the index
    of the last tick run.
    """

    status: str
    tick: int
    time_s: float
    q: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    wrench: np.ndarray
    distance_m: float


def check_tcp_speed(
    poses: np.ndarray, times: np.ndarray, max_speed: float, max_angular_speed: float
) -> str:
    """Reason string naming the first segment whose TCP speed exceeds ``max_speed`` (m/s)
    or whose rotation rate exceeds ``max_angular_speed`` (rad/s), else ``""``.
    ``poses`` (M, 6), ``times`` (M,).

    Not the bridge kit's ``touchpath.bridge.checks.check_speed``, on purpose: that one names the
    worst segment, with a 1e-6 slack and no rotation rate; this one the first, with the 2 %
    slack of :data:`SPEED_TOLERANCE`, and the rotation rate too. Both measure the speed with
    ``touchpath.geometry.path.segment_speeds``.
    """
    dt = np.diff(times)  # (M-1,)
    lin = segment_speeds(poses, times)
    over = np.flatnonzero(lin > max_speed * SPEED_TOLERANCE)
    k = int(over[0]) if len(over) else 0
    if len(over):
        return (
            f"over speed: TCP speed {lin[k]:.3g} m/s between samples {k} and {k + 1} exceeds "
            f"the limit {max_speed:.3g} m/s"
        )
    rots = Rotation.from_rotvec(poses[:, 3:])
    # R_{k+1} R_k^T = Rot(r_{k+1}) Rot(r_k)^T: the reference orientation cancels.
    ang = (rots[1:] * rots[:-1].inv()).magnitude() / dt
    over = np.flatnonzero(ang > max_angular_speed * SPEED_TOLERANCE)
    k = int(over[0]) if len(over) else 0
    if len(over):
        return (
            f"over speed: TCP rotation rate {ang[k]:.3g} rad/s between samples {k} and {k + 1} "
            f"exceeds the limit {max_angular_speed:.3g} rad/s"
        )
    return ""


def resample(poses: np.ndarray, times: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Poses (K, 6) at times (K,) every ``dt`` s from 0 to ``times[-1]`` (end included),
    interpolated linearly per component from ``poses`` (M, 6) at ``times`` (M,)."""
    t_end = float(times[-1])
    n = max(1, int(np.ceil(t_end / dt - 1e-9)))
    t = np.minimum(np.arange(n + 1) * dt, t_end)  # (K,)
    out = np.column_stack([np.interp(t, times, poses[:, j]) for j in range(6)])
    return t, out


def plan_joints(
    ik: IKSolver,
    poses: np.ndarray,
    times: np.ndarray,
    R_ref: np.ndarray,
    q_start: np.ndarray,
    ik_dt: float = 0.02,
    should_stop: Callable[[], bool] | None = None,
) -> tuple[JointPlan | None, str]:
    """IK along the path resampled every ``ik_dt`` s, warm-started from ``q_start`` (6,).

    Returns the plan and ``""``, or None and the reason (``unreachable: ...``, or
    :data:`touchpath.simulator.ik.STOPPED` when ``should_stop()``, polled per IK node, turned True).
    """
    t, samples = resample(poses, times, ik_dt)
    rotations = absolute_rotations(samples[:, 3:], R_ref)  # (K, 3, 3)
    res = ik.solve_path(samples[:, :3], rotations, q_start, should_stop=should_stop)
    if res.reason == STOPPED:
        return None, STOPPED
    if not res.ok:
        k = res.failed_index
        where = f"at t = {t[k]:.3f} s, position {np.round(samples[k, :3], 4).tolist()}"
        return None, f"unreachable: {res.reason} ({where})"
    return JointPlan(t, res.q, samples, t.copy()), ""


def slow_for_joint_limits(
    plan: JointPlan,
    limits: np.ndarray = JOINT_VEL_LIMITS,
    *,
    margin: float = 0.95,
    max_slowdown: float = 10.0,
    window: int = 3,
) -> tuple[JointPlan, str]:
    """Stretch the timing where a joint would exceed ``margin * limits`` (6,) rad/s.

    Near a singularity a TCP path at constant speed asks for fast joint motion; a robot
    controller slows down there rather than fault. Each segment between IK nodes gets its
    duration multiplied by the factor its fastest joint needs (a moving maximum over
    ``window`` segments each side, so the speed changes gently); the path is unchanged and
    only slower. Returns the new plan and ``""``, or the plan and a reason
    (``over speed: ...``) when the slowdown would exceed ``max_slowdown`` (the path passes
    through or very near a singularity).
    """
    if len(plan.t) < 2:
        return plan, ""
    dt = np.diff(plan.t)  # (K-1,)
    need = np.max(np.abs(np.diff(plan.q, axis=0)) / (margin * limits), axis=1) / dt  # (K-1,)
    factor = np.maximum(need, 1.0)
    if window > 0 and np.any(factor > 1.0):
        padded = np.pad(factor, window, mode="edge")
        stack = np.lib.stride_tricks.sliding_window_view(padded, 2 * window + 1)
        factor = stack.max(axis=1)
    worst = int(np.argmax(factor))
    if factor[worst] > max_slowdown:
        j = int(np.argmax(np.abs(plan.q[worst + 1] - plan.q[worst]) / limits))
        return plan, (
            f"over speed: joint {j + 1} would need {factor[worst]:.3g} times its limit "
            f"{limits[j]:.3g} rad/s near t = {plan.t_path[worst]:.3f} s (near a singularity)"
        )
    t_exec = np.concatenate([[0.0], np.cumsum(dt * factor)])
    return plan._replace(t=t_exec), ""


def check_joint_speed(plan: JointPlan, limits: np.ndarray = JOINT_VEL_LIMITS) -> str:
    """Reason string if any joint's speed between IK nodes exceeds ``limits`` (6,) rad/s."""
    if len(plan.t) < 2:
        return ""
    qd = np.abs(np.diff(plan.q, axis=0)) / np.diff(plan.t)[:, None]  # (K-1, 6)
    ratio = qd / limits
    k, j = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    if ratio[k, j] > SPEED_TOLERANCE:
        return (
            f"over speed: joint {j + 1} would move at {qd[k, j]:.3g} rad/s near t = "
            f"{plan.t[k]:.3f} s, limit {limits[j]:.3g} rad/s"
        )
    return ""


def tick_references(plan: JointPlan, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-tick servo references: times (T,) s, joints (T, 6) rad and velocities (T, 6) rad/s.

    Tick ``k`` runs from ``k dt`` to ``(k+1) dt`` and aims at the plan at ``(k+1) dt``; the
    velocity reference is the slope of the joint-linear interpolation, zero on the last tick.
    """
    t_end = float(plan.t[-1])
    T = max(1, int(np.ceil(t_end / dt - 1e-9)))
    t = np.minimum((np.arange(T) + 1) * dt, t_end)  # (T,)
    q = np.column_stack([np.interp(t, plan.t, plan.q[:, j]) for j in range(DOF)])
    slopes = np.diff(plan.q, axis=0) / np.diff(plan.t)[:, None]  # (K-1, 6)
    seg = np.clip(np.searchsorted(plan.t, t - 0.5 * dt, side="right") - 1, 0, len(slopes) - 1)
    qd = slopes[seg] if len(slopes) else np.zeros((T, DOF))
    qd[-1] = 0.0
    return t, q, np.ascontiguousarray(qd)


def _pace(realtime: bool, wall0: float, sim_elapsed: float) -> None:
    if realtime:
        ahead = wall0 + sim_elapsed - time.perf_counter()
        if ahead > 0.0:
            time.sleep(ahead)


def follow(
    sim: ArmSim,
    q_ref: np.ndarray,
    qd_ref: np.ndarray,
    threshold_n: float,
    should_stop: Callable[[], bool],
    *,
    realtime: bool = False,
    on_tick: Callable[[int, np.ndarray], None] | None = None,
    tick_every: int = 20,
) -> TrackOutcome:
    """Run the servo along ``q_ref`` / ``qd_ref`` (T, 6), one row per 1 ms tick.

    After each step the wrench is measured; ``|f| > threshold_n`` (N) ends the run with
    ``contact`` and the state the wrench belongs to. ``should_stop()`` is polled every tick
    (``stopped``). ``on_tick(k, wrench)`` is called every ``tick_every`` ticks (state
    snapshots). ``realtime`` paces the loop to the wall clock.
    """
    data, sensor, dt = sim.data, sim.sensor, sim.dt
    model, dynamics = sim.model, sim.dynamics
    adr, dofs, site = sim.arm.qpos_adr, sim.arm.dof_adr, sim.arm.tcp_site
    thr2 = threshold_n * threshold_n
    noisy = sensor.noise_sigma > 0.0
    ref = np.ascontiguousarray(np.hstack([q_ref, qd_ref]))  # (T, 12): the servo's ctrl rows
    nref = ref.shape[1]
    ctrl = data.ctrl
    step = mujoco.mj_step
    T = len(ref)
    distance = 0.0
    last_pos = data.site_xpos[site].copy()
    wall0 = time.perf_counter()
    wrench = np.zeros(6)
    # The loop is the simulator's hot path (one pass per 1 ms tick): MuJoCo is called
    # directly and the noise-only case is checked on precomputed force norms.
    for k in range(T):
        if should_stop():
            pos, rot = sim.tcp()
            return TrackOutcome("stopped", k, k * dt, sim.joints(), pos, rot, wrench, distance)
        ctrl[:nref] = ref[k]
        if dynamics is not None:
            dynamics.step(model, data)
        step(model, data)
        if data.ncon:
            wrench = sensor.true_wrench(data)
            if noisy:
                wrench = wrench + sensor.next_noise()[0]
            f2 = float(wrench[0] ** 2 + wrench[1] ** 2 + wrench[2] ** 2)
        elif noisy:
            row, f2 = sensor.next_noise()
            wrench = row
        else:
            f2 = 0.0
        if f2 > thr2:
            # Kinematics and contact forces in data are of this step's start; so are these
            # joints (the integrator set qpos = q_start + dt * qvel).
            pos, rot = sim.tcp()
            q_at = data.qpos[adr] - dt * data.qvel[dofs]
            distance += float(np.linalg.norm(pos - last_pos))
            return TrackOutcome("contact", k, k * dt, q_at, pos, rot, wrench.copy(), distance)
        if k % 10 == 9:
            pos = data.site_xpos[site]
            distance += float(np.linalg.norm(pos - last_pos))
            last_pos = pos.copy()
            if realtime:
                _pace(realtime, wall0, (k + 1) * dt)
        if on_tick is not None and k % tick_every == 0:
            on_tick(k, wrench)
    sim.hold(1)  # one more step so the kinematics in data are of the final state
    pos, rot = sim.tcp()
    distance += float(np.linalg.norm(pos - last_pos))
    return TrackOutcome("reached", T - 1, T * dt, sim.joints(), pos, rot, wrench, distance)


def retrace(
    sim: ArmSim,
    q_ref: np.ndarray,
    qd_ref: np.ndarray,
    upto: int,
    q_start: np.ndarray,
    should_stop: Callable[[], bool],
    *,
    realtime: bool = False,
) -> bool:
    """Drive back along ticks ``upto .. 0`` of ``q_ref`` (the executed part, reversed), no
    contact check (the way back is the only motion known to be free), then settle at
    ``q_start`` (6,). Returns False if ``should_stop()`` interrupted it."""
    wall0 = time.perf_counter()
    for n, k in enumerate(range(upto, -1, -1)):
        if should_stop():
            return False
        # Tick k aimed at the plan at (k+1) dt; going back, aim at k dt.
        target = q_ref[k - 1] if k > 0 else q_start
        sim.step(target, -qd_ref[k])
        if n % 10 == 9:
            _pace(realtime, wall0, (n + 1) * sim.dt)
    zero = np.zeros(DOF)
    for _ in range(200):  # settle: 0.2 s at the start pose
        sim.step(q_start, zero)
    return True
