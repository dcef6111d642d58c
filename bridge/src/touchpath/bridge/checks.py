"""Pre-motion checks every executor should run on a trajectory before moving.

Each check returns ``None`` when the trajectory passes or a :class:`Failure`: the first
failing sample, the ``CheckReply.reason_kind`` and a one-line reason for a ``rejected``
Result. :func:`first_failure` runs them in order, and :func:`check_reply` turns its answer
into the reply of the dry-run ``check`` queryable. NaN/Inf, lengths and timing order are
already guaranteed by the message schema; these are the checks that need the robot's own limits.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from touchpath.geometry.path import segment_speeds as geometry_segment_speeds
from touchpath.protocol.messages import CheckReply, Trajectory

SPEED_TOLERANCE = 1e-6
"""Relative slack on speed checks, so a path timed exactly at the limit passes."""


class Failure(NamedTuple):
    """Why a trajectory fails a check: the ``sample`` index, ``kind`` (ik, singularity,
    joint_limit, workspace, speed, invalid) and the human ``reason``."""

    sample: int
    kind: str
    reason: str


def segment_speeds(traj: Trajectory) -> np.ndarray:
    """(M-1,) TCP speed of each segment between consecutive samples, m/s
    (``touchpath.geometry.path.segment_speeds`` of its poses and times)."""
    return geometry_segment_speeds(traj.poses, traj.times)


def segment_turn_rates(traj: Trajectory) -> np.ndarray:
    """Per segment, the angle the tool turns between consecutive samples over their time
    step (M-1,), rad/s. The samples share one R_ref, so the turn is that of
    ``Rot(r[i+1]) Rot(r[i])^T``; its angle comes from the trace."""
    r = np.asarray(traj.poses, dtype=float)[:, 3:]  # (M, 3)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        theta = np.linalg.norm(r, axis=1)  # (M,)
        k = np.where(theta[:, None] > 1e-12, r / theta[:, None], 0.0)  # (M, 3) unit axes
        K = np.zeros((len(r), 3, 3))
        K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
        K -= K.transpose(0, 2, 1)  # skew(k)
        s, c = np.sin(theta)[:, None, None], np.cos(theta)[:, None, None]
        R = np.eye(3) + s * K + (1.0 - c) * (K @ K)  # Rodrigues, (M, 3, 3)
        cos = (np.einsum("mij,mij->m", R[1:], R[:-1]) - 1.0) / 2.0  # trace(R1 R0^T)
        angles = np.arccos(np.clip(np.nan_to_num(cos, nan=-1.0), -1.0, 1.0))
    dt = np.diff(np.asarray(traj.times, dtype=float))
    return np.asarray(angles / dt)


def worst_over(values: np.ndarray, limit: float) -> int | None:
    """The index of the largest of ``values`` (per segment) when it is over ``limit`` beyond
    :data:`SPEED_TOLERANCE`, else None."""
    worst = int(np.argmax(values))
    return worst if values[worst] > limit * (1 + SPEED_TOLERANCE) else None


def check_speed(traj: Trajectory, robot_limit_m_s: float) -> Failure | None:
    """Refuse a path faster than its own limit or the robot's (position part only)."""
    limit = min(traj.max_tcp_speed_m_s, robot_limit_m_s)
    speeds = segment_speeds(traj)
    worst = worst_over(speeds, limit)
    if worst is not None:
        return Failure(
            worst,
            "speed",
            f"segment {worst} moves at {speeds[worst]:.3f} m/s, over the speed limit "
            f"{limit:.3f} m/s",
        )
    return None


def check_workspace(
    traj: Trajectory, lower: np.ndarray | list[float], upper: np.ndarray | list[float]
) -> Failure | None:
    """Refuse a path whose TCP position leaves the box ``[lower, upper]`` (m, base frame)."""
    p = np.asarray(traj.poses)[:, :3]
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    outside = np.any((p < lo) | (p > hi), axis=1)
    if outside.any():
        i = int(np.argmax(outside))
        return Failure(
            i,
            "workspace",
            f"pose {i} at {p[i].round(4).tolist()} m is outside the workspace "
            f"{lo.tolist()}..{hi.tolist()} m",
        )
    return None


def check_rotation(traj: Trajectory, max_angle_rad: float = np.pi) -> Failure | None:
    """Refuse relative rotations beyond ``max_angle_rad`` (rotation vectors past pi are
    ambiguous and usually a planner bug)."""
    r = np.asarray(traj.poses)[:, 3:]
    angles = np.linalg.norm(r, axis=1)
    i = int(np.argmax(angles))
    # 1e-9 over: a half turn (tool down from an identity R_ref) comes out at pi + ulp.
    if angles[i] > max_angle_rad + 1e-9:
        return Failure(
            i,
            "invalid",
            f"pose {i} rotates {angles[i]:.3f} rad from the reference, "
            f"over {max_angle_rad:.3f} rad",
        )
    return None


def first_failure(
    traj: Trajectory,
    lower: np.ndarray | list[float],
    upper: np.ndarray | list[float],
    robot_limit_m_s: float,
) -> Failure | None:
    """The kit's checks in order (workspace box, speed, rotation range); None if all pass."""
    return (
        check_workspace(traj, lower, upper)
        or check_speed(traj, robot_limit_m_s)
        or check_rotation(traj)
    )


def check_reply(traj: Trajectory, failure: Failure | None) -> CheckReply:
    """The ``check`` queryable's reply for ``traj`` given the first failure (None: passed)."""
    if failure is None:
        return CheckReply.passed(traj)
    return CheckReply.failed(traj, failure.sample, failure.kind, failure.reason)
