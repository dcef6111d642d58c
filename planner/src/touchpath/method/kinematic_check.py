"""A corrected path checked against the arm's own kinematics, when the executor shares them
(``ExecutorInfo.dh``; ours, docs/method.md §9).

The paper's cost knows nothing of the arm, so a correction can ask for a pose the arm reaches
only through a singularity or past a joint limit. The executor refuses such a path before
moving (its dry run ``check`` says where); with the DH table the planner can see it itself,
along the whole path and with a margin, before asking the executor. A sample counts as
infeasible where IK (damped least squares, along the path from the arm's configuration at the
start, so on the executor's branch) fails, where the smallest singular value of the
geometric Jacobian falls below ``min_sigma``, or where a joint comes within
``joint_margin_rad`` of its limit. The loop avoids such poses as it avoids the executor's
refusals (touchpath.method.guards), so where the margins are comfortable it changes nothing.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from touchpath.method.dh_ik import DHArm
from touchpath.method.errors import IKError, PlannerError
from touchpath.method.loop import Infeasible
from touchpath.method.spline import basis

Array = NDArray[np.float64]

__all__ = ["MIN_SIGMA", "KinematicCheck"]

MIN_SIGMA = 0.06
"""Smallest Jacobian singular value kept along a path: above the simulator's 0.05 at which
its IK counts a failure as a singularity, so paths keep a margin."""
JOINT_MARGIN_RAD = 0.05


class KinematicCheck:
    """``check(X, attempt) -> Infeasible | None`` from a DH table (n, 4) and joint limits
    (n, 2) rad; poses relative to ``reference_quat_xyzw`` (the task's R_ref)."""

    def __init__(
        self,
        dh: Array,
        joint_limits: Array,
        reference_quat_xyzw: Sequence[float],
        *,
        min_sigma: float = MIN_SIGMA,
        joint_margin_rad: float = JOINT_MARGIN_RAD,
        n_samples: int = 101,
    ) -> None:
        self.arm = DHArm(np.asarray(dh, dtype=float), np.asarray(reference_quat_xyzw))
        limits = np.asarray(joint_limits, dtype=float)
        if limits.shape != (self.arm.n, 2):
            raise PlannerError(f"joint limits must be ({self.arm.n}, 2), got {limits.shape}")
        self.lower, self.upper = limits[:, 0], limits[:, 1]
        self.min_sigma = min_sigma
        self.joint_margin_rad = joint_margin_rad
        self.n_samples = n_samples
        self.q_start: Array | None = None

    def set_branch(self, start_pose: Array, joint_hints: Sequence[Array]) -> bool:
        """Find the arm's joints at ``start_pose`` (6,) on the branch of the first usable
        hint (joints the executor reported, rad); False (and no check) without one."""
        for q in joint_hints:
            q = np.asarray(q, dtype=float)
            if q.shape != (self.arm.n,) or not np.isfinite(q).all():
                continue
            try:
                self.q_start = self.arm.solve_pose(np.asarray(start_pose, dtype=float), q)
                return True
            except IKError:
                continue
        return False

    def margins(self, X: Array) -> tuple[Array, NDArray[np.bool_], Array, Array]:
        """Along the spline through X (N, 6): poses (M, 6), IK success (M,), smallest
        Jacobian singular value (M,) and smallest joint-limit distance (M,) rad."""
        if self.q_start is None:
            raise PlannerError("KinematicCheck needs set_branch() before use")
        poses = basis(X.shape[0], self.n_samples) @ np.asarray(X, dtype=float)  # (M, 6)
        res = self.arm.solve_path(poses, self.q_start)
        J = self.arm.jacobian(self.arm.frames(res.q))  # (M, 6, n)
        sigma = np.linalg.svd(J, compute_uv=False)[:, -1]  # (M,)
        room = np.minimum(res.q - self.lower, self.upper - res.q).min(axis=1)  # (M,)
        return poses, res.ok, np.asarray(sigma, dtype=float), np.asarray(room, dtype=float)

    def __call__(self, X: Array, attempt: int) -> Infeasible | None:
        """The first sample of the path through X (N, 6) the arm cannot take with the margins,
        or None (also when no branch is known yet)."""
        if self.q_start is None:
            return None
        poses, ok, sigma, room = self.margins(X)
        bad = ~ok | (sigma < self.min_sigma) | (room < self.joint_margin_rad)
        if not bad.any():
            return None
        k = int(np.argmax(bad))
        if not ok[k]:
            kind, why = "ik", "no joint solution on the arm's branch"
        elif sigma[k] < self.min_sigma:
            kind, why = "singularity", f"smallest Jacobian singular value {sigma[k]:.3g}"
        else:
            kind, why = "joint_limit", f"a joint {room[k]:.3g} rad from its limit"
        where = np.round(poses[k, :3], 3).tolist()
        return Infeasible(poses[k].copy(), k, kind, f"DH kinematics: {why} at {where} m")
