"""Every check the MuJoCo executor makes before motion, as one function shared by ``execute``
and the dry-run ``check`` (docs/protocol.md, "check").

Order (the first failure wins): non-finite values or a malformed trajectory (``invalid``), a
TCP position outside the workspace (``workspace``), a TCP speed or rotation rate over the
limit (``speed``), a sample IK cannot reach (``ik``; ``singularity`` when the arm is near a
singular configuration there or the solution flips branch; ``joint_limit`` when a joint sits
at its limit), a joint speed the controller could only meet by slowing more than tenfold
(``singularity``: the path passes near one) or over its limit (``speed``).

Failures name the **trajectory** sample (index into ``poses``) where they occur, mapped back
from the IK nodes' times.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from touchpath.geometry.workspace import Workspace
from touchpath.protocol.messages import Trajectory
from touchpath.simulator.follow import (
    JointPlan,
    check_joint_speed,
    check_tcp_speed,
    plan_joints,
    slow_for_joint_limits,
)
from touchpath.simulator.ik import STOPPED, IKSolver
from touchpath.simulator.pose import quat_xyzw_to_matrix

__all__ = ["SINGULAR_BELOW", "STOPPED_KIND", "Verdict", "jacobian_margins", "validate_trajectory"]

SINGULAR_BELOW = 0.05
STOPPED_KIND = "stopped"
"""``Verdict.kind`` of a validation that a stop request ended (not a CheckReply kind: the
trajectory was not found wanting, the executor was told to stop)."""
"""Smallest Jacobian singular value under which an IK failure counts as a singularity."""


class Verdict(NamedTuple):
    """``plan`` when the trajectory passes, else None with the failing trajectory
    ``sample``, the check ``kind`` (a ``CheckReply.reason_kind``) and the human ``reason``."""

    plan: JointPlan | None
    sample: int
    kind: str
    reason: str


def _fail(index: int, kind: str, reason: str) -> Verdict:
    return Verdict(None, int(index), kind, reason)


def _sample_at(times: np.ndarray, t: float) -> int:
    """The trajectory sample (index into ``times``) whose segment contains path time t."""
    return int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 1))


def _ik_kind(reason: str) -> str:
    if "singularity" in reason or "branch jump" in reason:
        return "singularity"
    if "at its limit" in reason:
        return "joint_limit"
    return "ik"


MAX_ROTATION_RAD = 2.0 * np.pi
"""The largest rotation-vector norm (rad, relative to R_ref) the simulator accepts."""


def validate_trajectory(
    traj: Trajectory,
    ik: IKSolver,
    workspace: Workspace,
    max_tcp_speed: float,
    max_tcp_angular_speed: float,
    q_start: np.ndarray | Callable[[], np.ndarray],
    should_stop: Callable[[], bool] | None = None,
    start_check: Callable[[], str] | None = None,
) -> Verdict:
    """Check ``traj`` as the executor does before motion; IK warm-started from ``q_start`` (6,),
    or from what ``q_start()`` gives once the values are known sane. ``start_check()``, run
    after the checks of the values alone, returns why the arm cannot start at the first
    pose ("" when it can): an ``invalid`` at sample 0.

    ``workspace`` is a :class:`touchpath.geometry.workspace.Workspace`; ``max_tcp_speed`` (m/s) the
    executor's own ceiling (the trajectory's ``max_tcp_speed_m_s`` may only lower it).
    ``should_stop()`` is polled along the IK (the long part): when it turns True the verdict
    has kind :data:`STOPPED_KIND` at once.
    """
    poses = np.asarray(traj.poses, dtype=float)  # (M, 6)
    times = np.asarray(traj.times, dtype=float)  # (M,)
    quat = np.asarray(traj.reference_quat_xyzw, dtype=float)
    # The protocol refuses these on decode; an executor checks again before moving.
    if not (np.isfinite(poses).all() and np.isfinite(times).all() and np.isfinite(quat).all()):
        return _fail(0, "invalid", "non-finite value (NaN or Inf) in poses, times or reference")
    if poses.ndim != 2 or poses.shape[1] != 6 or times.shape != (len(poses),):
        return _fail(0, "invalid", f"poses must be (M, 6) with M times, got {poses.shape}")
    if traj.frame != "base":
        return _fail(0, "invalid", f"frame must be 'base', got {traj.frame!r}")
    if len(times) < 2 or np.any(np.diff(times) <= 0.0):
        return _fail(0, "invalid", "times must be strictly increasing")
    with np.errstate(over="ignore"):  # 1e200 squared is inf, still over the bound
        angles = np.linalg.norm(poses[:, 3:], axis=1)  # (M,)
    k = int(np.argmax(angles))
    if angles[k] > MAX_ROTATION_RAD:
        # Finite but absurd (1e20 rad): IK would work on an alias of it, or overflow.
        return _fail(
            k,
            "invalid",
            f"pose {k} rotates {angles[k]:.6g} rad from the reference, over 2 pi "
            f"({MAX_ROTATION_RAD:.4f} rad): no planner means that",
        )
    if start_check is not None:
        why = start_check()
        if why:
            return _fail(0, "invalid", why)
    k = workspace.first_outside(poses[:, :3])
    if k >= 0:
        why = workspace.violation(poses[:, :3])
        return _fail(k, "workspace", why)
    limit = min(float(traj.max_tcp_speed_m_s), max_tcp_speed)
    why = check_tcp_speed(poses, times, limit, max_tcp_angular_speed)
    if why:
        return _fail(_speed_sample(why), "speed", why)
    R_ref = quat_xyzw_to_matrix(quat)
    q0 = q_start() if callable(q_start) else q_start
    plan, why = plan_joints(ik, poses, times, R_ref, q0, should_stop=should_stop)
    if why == STOPPED:
        return _fail(0, STOPPED_KIND, why)
    if plan is None:
        return _fail(_sample_at(times, _time_in(why)), _ik_kind(why), why)
    slowed, why = slow_for_joint_limits(plan)
    if why:
        return _fail(_sample_at(times, _time_in(why)), "singularity", why)
    why = check_joint_speed(slowed)  # a safeguard: the slowed plan must pass
    if why:
        return _fail(_sample_at(times, _time_in(why)), "speed", why)
    return Verdict(slowed, -1, "", "")


def _time_in(reason: str) -> float:
    """The ``t = ... s`` a follow-module reason names (0 if none)."""
    mark = "t = "
    i = reason.find(mark)
    if i < 0:
        return 0.0
    tail = reason[i + len(mark) :].split(" ", 1)[0]
    try:
        return float(tail)
    except ValueError:
        return 0.0


def _speed_sample(reason: str) -> int:
    """The first sample of the segment a TCP speed reason names (0 if none)."""
    mark = "between samples "
    i = reason.find(mark)
    if i < 0:
        return 0
    try:
        return int(reason[i + len(mark) :].split(" ", 1)[0])
    except ValueError:
        return 0


def jacobian_margins(ik: IKSolver, plan: JointPlan, times: np.ndarray) -> np.ndarray:
    """Per trajectory sample (times (M,) s), the smallest singular value of the TCP Jacobian
    at the plan's nearest IK node (the executor's singularity measure)."""
    sig = np.array([np.linalg.svd(ik.jacobian(q), compute_uv=False)[-1] for q in plan.q])
    idx = np.clip(np.searchsorted(plan.t_path, times), 0, len(plan.q) - 1)  # (M,)
    return sig[idx]
