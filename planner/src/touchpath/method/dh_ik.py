"""Forward and inverse kinematics of a serial arm from a standard DH table, in NumPy.

So the planner service can run the baseline (5.2), which needs joint angles for every
evaluation pose, without a simulator. Rows of a DH table are ``[theta_offset, d, a, alpha]``
and link i is ``Rot_z(theta_i + theta_offset) Trans_z(d) Trans_x(a) Rot_x(alpha)``; the TCP is
the last frame (the flange; docs/conventions.md puts the TCP there).

IK is damped least squares on the geometric Jacobian with the orientation error taken as the
axis-angle vector of R_target R^T (paper 5.1, ref [26]). It never returns an answer it has not
verified: a pose it cannot reach to tolerance is reported (``ok`` False, or ``IKError``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from touchpath.geometry.dh import PAPER_DH
from touchpath.method.errors import IKError, PlannerError

Array = NDArray[np.float64]

__all__ = ["PAPER_ARM_DH", "DHArm", "IKResult", "PathIK"]

#: Table A1 of the paper: [theta_offset (rad), d (m), a (m), alpha (rad)] per link, the rows of
#: ``touchpath.geometry.dh.PAPER_DH`` as an (6, 4) array.
PAPER_ARM_DH: Array = np.array(PAPER_DH, dtype=float)
PAPER_ARM_DH.setflags(write=False)


class IKResult(NamedTuple):
    """Joint angles q (M, n) rad, ``ok`` (M,), final position (m) and rotation (rad) errors."""

    q: Array
    ok: NDArray[np.bool_]
    pos_err: Array
    rot_err: Array
    iterations: int


class DHArm:
    """A serial arm given by a standard DH table (n, 4) and the task's reference orientation.

    Poses are ``[x, y, z, rx, ry, rz]`` in base with R_TCP = Rot(r) @ R_ref, R_ref from the
    quaternion ``reference_quat_xyzw`` ([x, y, z, w]).
    """

    def __init__(
        self,
        dh: Array = PAPER_ARM_DH,
        reference_quat_xyzw: Array | tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0),
        *,
        damping: float = 0.05,
        max_iterations: int = 200,
        tol_pos_m: float = 1e-6,
        tol_rot_rad: float = 1e-6,
        max_step_rad: float = 0.3,
    ) -> None:
        dh = np.asarray(dh, dtype=float)
        if dh.ndim != 2 or dh.shape[1] != 4 or dh.shape[0] < 1:
            raise PlannerError(
                f"a DH table is (n, 4) rows [theta_offset, d, a, alpha], got {dh.shape}"
            )
        self.dh = dh
        self.n = dh.shape[0]
        self.R_ref = Rotation.from_quat(np.asarray(reference_quat_xyzw, dtype=float)).as_matrix()
        self.damping = damping
        self.max_iterations = max_iterations
        self.tol_pos_m = tol_pos_m
        self.tol_rot_rad = tol_rot_rad
        self.max_step_rad = max_step_rad

    # --- forward kinematics --------------------------------------------------------------

    def frames(self, q: Array) -> Array:
        """Frames T_0..T_n (M, n+1, 4, 4) in base for joint angles q (M, n); T_0 = I."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        m = q.shape[0]
        th = q + self.dh[:, 0]
        ct, st = np.cos(th), np.sin(th)
        ca, sa = np.cos(self.dh[:, 3]), np.sin(self.dh[:, 3])
        d, a = self.dh[:, 1], self.dh[:, 2]
        A = np.zeros((m, self.n, 4, 4))  # link transforms
        A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * ca, st * sa, a * ct
        A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * ca, -ct * sa, a * st
        A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d
        A[..., 3, 3] = 1.0
        T = np.empty((m, self.n + 1, 4, 4))
        T[:, 0] = np.eye(4)
        for i in range(self.n):
            T[:, i + 1] = T[:, i] @ A[:, i]
        return T

    def fk(self, q: Array) -> Array:
        """TCP poses (M, 6) [p, r] for joints q (M, n), r relative to R_ref."""
        T = self.frames(q)[:, -1]
        r = Rotation.from_matrix(T[:, :3, :3] @ self.R_ref.T).as_rotvec()
        out: Array = np.hstack([T[:, :3, 3], np.atleast_2d(r)])
        return out

    def jacobian(self, T: Array) -> Array:
        """Geometric Jacobian (M, 6, n) in base, from frames T (M, n+1, 4, 4)."""
        z = T[:, :-1, :3, 2]  # (M, n, 3): joint i turns about z of frame i-1
        p = T[:, :-1, :3, 3]
        pe = T[:, -1, :3, 3][:, None, :]
        J = np.empty((T.shape[0], 6, self.n))
        J[:, :3, :] = np.cross(z, pe - p).transpose(0, 2, 1)
        J[:, 3:, :] = z.transpose(0, 2, 1)
        return J

    # --- inverse kinematics --------------------------------------------------------------

    def _targets(self, poses: Array) -> tuple[Array, Array]:
        poses = np.atleast_2d(np.asarray(poses, dtype=float))
        if poses.shape[1] != 6 or not np.all(np.isfinite(poses)):
            raise PlannerError(f"poses must be finite (M, 6), got {poses.shape}")
        R = Rotation.from_rotvec(poses[:, 3:]).as_matrix() @ self.R_ref  # (M, 3, 3)
        return poses[:, :3], R

    def _errors(self, T: Array, p_t: Array, R_t: Array) -> Array:
        """Task-space error (M, 6): position, and the axis-angle vector of R_t R^T."""
        e_p = p_t - T[:, -1, :3, 3]
        R_err = R_t @ np.swapaxes(T[:, -1, :3, :3], 1, 2)
        e_r = np.atleast_2d(Rotation.from_matrix(R_err).as_rotvec())
        out: Array = np.hstack([e_p, e_r])
        return out

    def solve(self, poses: Array, q0: Array) -> IKResult:
        """Damped-least-squares IK for poses (M, 6) from initial joints q0 (M, n) or (n,)."""
        p_t, R_t = self._targets(poses)
        m = p_t.shape[0]
        q = np.array(np.broadcast_to(np.asarray(q0, dtype=float), (m, self.n)))
        lam2 = self.damping**2
        it = 0
        for it in range(1, self.max_iterations + 1):
            T = self.frames(q)
            e = self._errors(T, p_t, R_t)
            pos_err = np.linalg.norm(e[:, :3], axis=1)
            rot_err = np.linalg.norm(e[:, 3:], axis=1)
            done = (pos_err < self.tol_pos_m) & (rot_err < self.tol_rot_rad)
            if done.all():
                return IKResult(q, done, pos_err, rot_err, it)
            J = self.jacobian(T)
            # Damping fades with the error (Levenberg-Marquardt style): robust far away,
            # Gauss-Newton's fast convergence close to the target.
            e2 = np.einsum("mi,mi->m", e, e)
            lam = lam2 * np.minimum(1.0, e2 / 0.01)
            JJt = J @ np.swapaxes(J, 1, 2) + lam[:, None, None] * np.eye(6)
            dq = np.einsum("mji,mj->mi", J, np.linalg.solve(JJt, e[..., None])[..., 0])
            # Cap the joint step so a far target cannot throw the arm to another branch.
            scale = np.minimum(1.0, self.max_step_rad / np.maximum(np.abs(dq).max(axis=1), 1e-12))
            q = q + np.where(done[:, None], 0.0, dq * scale[:, None])
        T = self.frames(q)
        e = self._errors(T, p_t, R_t)
        pos_err = np.linalg.norm(e[:, :3], axis=1)
        rot_err = np.linalg.norm(e[:, 3:], axis=1)
        ok = (pos_err < self.tol_pos_m) & (rot_err < self.tol_rot_rad)
        return IKResult(q, ok, pos_err, rot_err, it)

    def solve_pose(self, pose: Array, q0: Array) -> Array:
        """Joints (n,) reaching ``pose`` (6,) from q0 (n,); raises IKError if unreachable."""
        res = self.solve(np.asarray(pose, dtype=float)[None, :], np.asarray(q0, dtype=float))
        if not res.ok[0]:
            raise IKError(
                f"IK did not reach pose {np.round(pose, 4).tolist()}: position error "
                f"{res.pos_err[0]:.3g} m, rotation error {res.rot_err[0]:.3g} rad"
            )
        out: Array = res.q[0]
        return out

    def solve_path(self, poses: Array, q_start: Array) -> IKResult:
        """IK along a path (M, 6): each pose warm-started from the previous solution, so the
        solution stays on one branch. Poses after a failure are still attempted."""
        poses = np.atleast_2d(np.asarray(poses, dtype=float))
        q_prev = np.asarray(q_start, dtype=float)
        qs, oks, pes, res_ = [], [], [], []
        iters = 0
        for pose in poses:
            r = self.solve(pose[None, :], q_prev)
            qs.append(r.q[0])
            oks.append(r.ok[0])
            pes.append(r.pos_err[0])
            res_.append(r.rot_err[0])
            iters = max(iters, r.iterations)
            if r.ok[0]:
                q_prev = r.q[0]
        return IKResult(np.array(qs), np.array(oks), np.array(pes), np.array(res_), iters)


class PathIK:
    """``ik(poses (M, 6)) -> joints (M, n)`` for the baseline: warm-started from the last
    solution of the same size (an optimiser's consecutive paths are close), falling back to
    a path-ordered solve from ``q_seed``; raises IKError if a pose stays unreachable."""

    def __init__(self, arm: DHArm, q_seed: Array) -> None:
        self.arm = arm
        self.q_seed = np.asarray(q_seed, dtype=float)
        self._last: Array | None = None

    def __call__(self, poses: Array) -> Array:
        poses = np.atleast_2d(np.asarray(poses, dtype=float))
        if self._last is not None and self._last.shape[0] == poses.shape[0]:
            r = self.arm.solve(poses, self._last)
            if r.ok.all():
                self._last = r.q
                return r.q
        r = self.arm.solve_path(poses, self.q_seed)
        if not r.ok.all():
            bad = int(np.argmin(r.ok))
            raise IKError(f"IK failed at pose {bad} of {poses.shape[0]}")
        self._last = r.q
        return r.q
