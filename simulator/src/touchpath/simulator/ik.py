"""Inverse kinematics of the TCP site: damped least squares on MuJoCo's site Jacobian.

The error is ``e = [p_target - p, rotation_error(R_target, R)]`` (6,), base frame, position in
m and the orientation error as the axis-angle vector of ``R_target R^T`` (paper 5.1, ref.
[26]). The step solves ``(J^T J + lambda I) dq = J^T e`` with ``J = [jacp; jacr]`` (6, 6) from
``mj_jacSite`` and a damping ``lambda = E + w_n``, ``E = e.e / 2``: large far from the target
(robust, gradient-like steps), small near it (Gauss-Newton convergence), the
Levenberg-Marquardt rule of that reference. Joint angles are clipped to the joint limits after
every step, so a solution is never outside them. A target the solver cannot reach within
tolerance is reported with ``ok=False`` and its residual; it never returns a wrong answer as
right.

The solver owns a private ``MjData``: it never disturbs the simulation's state.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import mujoco
import numpy as np

from touchpath.simulator.arm import DOF
from touchpath.simulator.model import ArmModel
from touchpath.simulator.pose import rotation_error

__all__ = ["STOPPED", "ArmIKResult", "IKSolver", "PathIKResult"]

STOPPED = "stopped on request during planning"
"""The reason of a path solve that ``should_stop`` ended."""


class ArmIKResult(NamedTuple):
    """One IK solve of the simulated arm: joints (6,) rad, success, residual position (m) and
    angle (rad) errors (not ``touchpath.method.dh_ik.IKResult``, the method's batch solve)."""

    q: np.ndarray
    ok: bool
    pos_err: float
    rot_err: float
    iterations: int


class PathIKResult(NamedTuple):
    """IK along a path: joints (M, 6) rad; ``failed_index`` is the first bad sample or -1."""

    q: np.ndarray
    ok: bool
    failed_index: int
    pos_err: float
    rot_err: float
    reason: str


class IKSolver:
    """Damped-least-squares IK on the ``tcp`` site of an :class:`ArmModel`.

    ``pos_tol`` (m) and ``rot_tol`` (rad) are the success tolerances; ``damping_floor`` is
    ``w_n`` in the damping rule; ``max_step`` (rad) bounds one iteration's joint change.
    """

    def __init__(
        self,
        arm: ArmModel,
        *,
        pos_tol: float = 1e-6,
        rot_tol: float = 1e-5,
        max_iter: int = 100,
        damping_floor: float = 1e-6,
        max_step: float = 0.4,
    ) -> None:
        if pos_tol <= 0 or rot_tol <= 0 or max_iter < 1:
            raise ValueError("IK tolerances must be positive and max_iter at least 1")
        self.arm = arm
        self.model = arm.model
        self.data = mujoco.MjData(arm.model)
        self.pos_tol = pos_tol
        self.rot_tol = rot_tol
        self.max_iter = max_iter
        self.damping_floor = damping_floor
        self.max_step = max_step
        self.lower = arm.robot.joint_limits[:, 0].copy()  # (6,) the model's arm
        self.upper = arm.robot.joint_limits[:, 1].copy()  # (6,)
        # Joints whose range spans a full turn take any angle modulo 2 pi: a single-pose solve
        # wraps them back into range instead of stalling at the limit.
        self.full_turn = (self.upper - self.lower) >= 2 * np.pi - 1e-9  # (6,) bool
        self._jacp = np.zeros((3, self.model.nv))
        self._jacr = np.zeros((3, self.model.nv))
        self._J = np.zeros((6, DOF))

    def fk(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """TCP position (3,) m and rotation (3, 3) in the base frame at joints ``q`` (6,)."""
        self._set(q)
        site = self.arm.tcp_site
        return self.data.site_xpos[site].copy(), self.data.site_xmat[site].reshape(3, 3).copy()

    def _set(self, q: np.ndarray) -> None:
        self.data.qpos[self.arm.qpos_adr] = q
        mujoco.mj_kinematics(self.model, self.data)
        # mj_jacSite reads cdof and subtree_com, which mj_comPos computes.
        mujoco.mj_comPos(self.model, self.data)

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """TCP Jacobian (6, 6), rows [linear; angular] in the base frame, at joints ``q``."""
        self._set(q)
        return self._jac()

    def _jac(self) -> np.ndarray:
        mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self.arm.tcp_site)
        J = self._J  # (6, 6)
        J[:3] = self._jacp[:, self.arm.dof_adr]
        J[3:] = self._jacr[:, self.arm.dof_adr]
        return J.copy()

    def solve(
        self,
        p_target: np.ndarray,
        R_target: np.ndarray,
        q0: np.ndarray,
        *,
        max_iter: int | None = None,
        restarts: int = 0,
        rng: np.random.Generator | None = None,
        wrap: bool = True,
    ) -> ArmIKResult:
        """Joints reaching TCP position ``p_target`` (3,) m and rotation ``R_target`` (3, 3).

        Starts from ``q0`` (6,) rad; on failure retries from ``restarts`` random joint
        configurations (from ``rng``) and returns the best attempt. ``wrap`` lets full-turn
        joints wrap modulo 2 pi (off along a path, where it would be a jump).
        """
        best = self._solve_once(p_target, R_target, np.asarray(q0, float), max_iter, wrap)
        if best.ok or restarts <= 0:
            return best
        gen = rng if rng is not None else np.random.default_rng(0)
        for _ in range(restarts):
            start = gen.uniform(self.lower, self.upper)
            res = self._solve_once(p_target, R_target, start, max_iter, wrap)
            if res.ok:
                return res
            if res.pos_err + res.rot_err < best.pos_err + best.rot_err:
                best = res
        return best

    def _solve_once(
        self,
        p_target: np.ndarray,
        R_target: np.ndarray,
        q0: np.ndarray,
        max_iter: int | None,
        wrap: bool = True,
    ) -> ArmIKResult:
        q = np.clip(q0.astype(float), self.lower, self.upper)
        site = self.arm.tcp_site
        iters = self.max_iter if max_iter is None else max_iter
        eye = np.eye(DOF)
        e = np.zeros(6)
        for it in range(iters + 1):
            self._set(q)
            e[:3] = p_target - self.data.site_xpos[site]
            e[3:] = rotation_error(R_target, self.data.site_xmat[site].reshape(3, 3))
            pos_err = float(np.linalg.norm(e[:3]))
            rot_err = float(np.linalg.norm(e[3:]))
            if pos_err <= self.pos_tol and rot_err <= self.rot_tol:
                return ArmIKResult(q, True, pos_err, rot_err, it)
            if it == iters:
                break
            J = self._jac()
            lam = 0.5 * float(e @ e) + self.damping_floor
            # (J^T J + lam I) is symmetric positive definite: a Cholesky solve, in place.
            A = J.T @ J + lam * eye
            dq = J.T @ e
            mujoco.mju_cholFactor(A, 0.0)
            mujoco.mju_cholSolve(dq, A, dq.copy())
            step = float(np.abs(dq).max())
            if step > self.max_step:
                dq *= self.max_step / step
            q = self._limit(q + dq, wrap)
        return ArmIKResult(q, False, pos_err, rot_err, iters)

    def _limit(self, q: np.ndarray, wrap: bool) -> np.ndarray:
        if (q >= self.lower).all() and (q <= self.upper).all():
            return q
        if wrap:
            span = self.upper - self.lower
            wrapped = self.lower + np.mod(q - self.lower, span)
            q = np.where(self.full_turn, wrapped, q)
        return np.clip(q, self.lower, self.upper)

    def _singularity_note(self, q: np.ndarray, below: float = 0.05, *, wrapped: bool) -> str:
        # A path that runs into a singular configuration is the usual cause of a failure
        # right next to solved samples; say so, it tells the planner what to avoid.
        sigma = float(np.linalg.svd(self.jacobian(q), compute_uv=False)[-1])
        if sigma < below:
            return f" (near a singularity: smallest Jacobian singular value {sigma:.2g})"
        # A joint held at its limit by the clamp is the other usual cause; a full-turn joint
        # is clamped too where IK does not wrap it (along a path, where a wrap is a jump).
        clamped = ~self.full_turn if wrapped else np.ones_like(self.full_turn)
        at = np.flatnonzero(clamped & ((q <= self.lower + 1e-3) | (q >= self.upper - 1e-3)))
        if len(at):
            return f" (joint {int(at[0]) + 1} at its limit)"
        return ""

    def solve_path(
        self,
        positions: np.ndarray,
        rotations: np.ndarray,
        q0: np.ndarray,
        *,
        max_jump: float = 0.5,
        first_restarts: int = 8,
        should_stop: Callable[[], bool] | None = None,
    ) -> PathIKResult:
        """IK along samples ``positions`` (M, 3) m and ``rotations`` (M, 3, 3), warm-started.

        The first sample starts from ``q0`` (6,) (with random restarts if that fails); each
        next one from its predecessor's solution, which keeps the arm on one branch. A sample
        that does not converge, or whose solution jumps by more than ``max_jump`` rad in a joint
        from the previous one (a branch flip), fails the path. ``should_stop()`` is polled
        before every sample: when it turns True the solve ends at once with ``ok=False`` and
        the reason ``STOPPED`` (a stop command preempts planning too).
        """
        M = len(positions)
        out = np.zeros((M, DOF))
        q_prev = np.asarray(q0, float)
        worst_p = worst_r = 0.0
        for k in range(M):
            if should_stop is not None and should_stop():
                return PathIKResult(out[:k], False, k, worst_p, worst_r, STOPPED)
            if k == 0:
                res = self.solve(positions[0], rotations[0], q_prev, restarts=first_restarts)
            else:
                res = self.solve(positions[k], rotations[k], q_prev, max_iter=50, wrap=False)
            worst_p, worst_r = max(worst_p, res.pos_err), max(worst_r, res.rot_err)
            if not res.ok:
                why = (
                    f"IK failed at IK node {k}: residual {res.pos_err:.3g} m, {res.rot_err:.3g} rad"
                    + self._singularity_note(res.q, wrapped=k == 0)
                )
                return PathIKResult(out[:k], False, k, res.pos_err, res.rot_err, why)
            if k > 0 and float(np.max(np.abs(res.q - q_prev))) > max_jump:
                jump = float(np.max(np.abs(res.q - q_prev)))
                why = f"IK branch jump of {jump:.3g} rad at IK node {k}" + self._singularity_note(
                    q_prev, wrapped=False
                )
                return PathIKResult(out[:k], False, k, res.pos_err, res.rot_err, why)
            out[k] = res.q
            q_prev = res.q
        return PathIKResult(out, True, -1, worst_p, worst_r, "")
