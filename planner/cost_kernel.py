"""The fast objective: L of (7) over the free variables, every constant precomputed.

Same maths as :mod:`planner.cost` (held to it at 1e-9 by a test), arranged for speed:

* the path is ``C0 + B_int @ Z`` with the fixed start and goal folded into ``C0``;
* offsets along each contact's force, and squared distances to each contact, are two small
  matrix products ``P @ F^T`` and ``P @ Pc^T`` over all (pose, contact) pairs;
* the relative rotation ``q^q (x) conj(q^c)`` is linear in q^q, so one (N_q, 4) @ (4, 5 N_c)
  product gives, for every pair, the four quaternion components and the dot product of the
  rotation-vector part with the moment axis;
* the plateau bump and the across-force Gaussian share one ``exp``; the three logistics
  (h^v, h^psi, h^p) share another.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from planner.contact import Contact
from planner.errors import PlannerError
from planner.params import MethodParams
from planner.spline import basis

Array = NDArray[np.float64]

__all__ = [
    "AXIS_UNDEFINED_BELOW_RAD",
    "WRENCH_EPS",
    "CostFunction",
    "build_cost",
    "quat_conj_right_matrices",
    "rotvec_to_quat",
]

#: Below this force (N) or moment (N·m) a contact gives no position (orientation) term.
WRENCH_EPS = 1e-9
#: Below this relative angle psi (rad) the rotation axis is undefined; theta is taken as pi.
AXIS_UNDEFINED_BELOW_RAD = 1e-6
# t^2 is clipped here before 1/(1 - t^2): exp(1 - 1/(1 - 0.999)) = exp(-999) underflows to
# exactly 0.0, so the clip reproduces the bump's zero outside |t| < 1 without a mask.
_T2_CLIP = 0.999

G1Override = Callable[[Array], float]


def rotvec_to_quat(r: Array) -> Array:
    """Unit quaternions [x, y, z, w] (M, 4) of rotation vectors r (M, 3), rad."""
    angle = np.sqrt(np.einsum("ij,ij->i", r, r))
    half = 0.5 * angle
    small = angle < 1e-4
    # sin(angle/2)/angle by its Taylor series where the division would lose precision.
    safe = np.where(small, 1.0, angle)
    k = np.where(small, 0.5 - angle * angle / 48.0, np.sin(half) / safe)
    q = np.empty((r.shape[0], 4))
    q[:, :3] = r * k[:, None]
    q[:, 3] = np.cos(half)
    return q


def quat_conj_right_matrices(q_c: Array) -> Array:
    """M (4, 4, K) with ``q @ M[:, :, i] == q (x) conj(q_c[i])`` for row quaternions q.

    q_c (K, 4) as [x, y, z, w]; output columns ordered x, y, z, w.
    """
    bx, by, bz, bw = -q_c[:, 0], -q_c[:, 1], -q_c[:, 2], q_c[:, 3]
    M = np.empty((4, 4, q_c.shape[0]))
    M[:, 0] = [bw, bz, -by, bx]
    M[:, 1] = [-bz, bw, bx, by]
    M[:, 2] = [by, -bx, bw, bz]
    M[:, 3] = [-bx, -by, -bz, bw]
    return M


class CostFunction:
    """L(z) of (7) over the free variables z = X[1:-1].ravel() (6 D,), start/goal fixed.

    Build with :func:`build_cost`. ``pack``/``unpack`` convert between z and X (N, 6).
    """

    def __init__(
        self,
        X_init: Array,
        contacts: Sequence[Contact],
        params: MethodParams,
        g1_override: G1Override | None = None,
    ) -> None:
        X_init = np.asarray(X_init, dtype=float)
        if X_init.ndim != 2 or X_init.shape[1] != 6 or X_init.shape[0] < 3:
            raise PlannerError(
                f"X_init must be (N, 6) with N >= 3 (a via point to move), got {X_init.shape}"
            )
        if not np.all(np.isfinite(X_init)):
            raise PlannerError("X_init must be finite")
        self.params = params
        self.n_ctrl = X_init.shape[0]
        self.n_free = 6 * (self.n_ctrl - 2)
        self.start = X_init[0].copy()
        self.goal = X_init[-1].copy()
        self.Z_init = X_init[1:-1].copy()  # (D, 6)
        B = basis(self.n_ctrl, params.n_q)  # (N_q, N)
        self.B_int = np.ascontiguousarray(B[:, 1:-1])  # (N_q, D)
        self.C0 = np.outer(B[:, 0], self.start) + np.outer(B[:, -1], self.goal)  # (N_q, 6)
        self.w6 = np.array([params.w_p] * 3 + [params.w_o] * 3)  # diag of W (21)
        self.alpha = params.alpha
        self.g1_override = g1_override
        self._setup_contacts(list(contacts))

    def _setup_contacts(self, contacts: list[Contact]) -> None:
        p = self.params
        self.n_contacts = len(contacts)
        if not contacts or g1_override_active(self):
            self.has_contacts = False
            return
        self.has_contacts = True
        pc = np.array([c.position for c in contacts])  # (K, 3)
        f = np.array([c.force for c in contacts])  # (K, 3)
        n = np.array([c.moment for c in contacts])  # (K, 3)
        fn = np.linalg.norm(f, axis=1)
        nn = np.linalg.norm(n, axis=1)
        has_f = fn >= WRENCH_EPS
        has_n = nn >= WRENCH_EPS
        f_hat = np.where(has_f[:, None], f / np.where(has_f, fn, 1.0)[:, None], 0.0)
        v_c = np.where(has_n[:, None], n / np.where(has_n, nn, 1.0)[:, None], 0.0)
        # [f_hat | -2 p^c] stacked so one product gives s + p.f and the cross term of |d|^2.
        self.pos_mat = np.ascontiguousarray(np.hstack([f_hat.T, -2.0 * pc.T]))  # (3, 2K)
        self.pc_dot_f = np.einsum("ij,ij->i", pc, f_hat)  # (K,)
        self.pc_sq = np.einsum("ij,ij->i", pc, pc)  # (K,)
        self.inv_gamma = 1.0 / p.gamma_p
        self.inv_sigma2 = 1.0 / p.sigma_p**2
        self.w_pos = p.w1_p * has_f.astype(float)  # (K,)
        self.orientation = p.w1_o != 0.0 and bool(np.any(has_n))
        if self.orientation:
            q_c = rotvec_to_quat(np.array([c.rotvec for c in contacts]))
            M = quat_conj_right_matrices(q_c)  # (4, 4, K)
            # Dot of the relative rotation's vector part with v^c: also linear in q^q.
            A = np.einsum("ajk,kj->ak", M[:, :3, :], v_c)  # (4, K)
            self.rot_mat = np.ascontiguousarray(
                np.concatenate([M.reshape(4, -1), A], axis=1)
            )  # (4, 5K): x_1..x_K, y.., z.., w.., dot..
            self.w_rot = p.w1_o * has_n.astype(float)  # (K,)
            # The three logistics as 1/(1 + exp(c1 * value + c0)), one exp over (N_q, 3K).
            K = len(contacts)
            self.log_scale = np.concatenate(
                [np.full(K, -p.a_v), np.full(K, p.a_psi), np.full(K, p.a_p)]
            )
            self.log_shift = np.concatenate(
                [
                    np.full(K, p.a_v * p.b_v),
                    np.full(K, -p.a_psi * p.b_psi),
                    np.full(K, -p.a_p * p.b_p),
                ]
            )

    # --- conversions ------------------------------------------------------------------

    def pack(self, X: Array) -> Array:
        """Free variables z (6 D,) of control points X (N, 6)."""
        X = np.asarray(X, dtype=float)
        if X.shape != (self.n_ctrl, 6):
            raise PlannerError(f"X must be ({self.n_ctrl}, 6), got {X.shape}")
        out: Array = X[1:-1].ravel().copy()
        return out

    def unpack(self, z: Array) -> Array:
        """Control points X (N, 6) of free variables z, with the fixed start and goal."""
        return np.vstack([self.start, np.asarray(z, dtype=float).reshape(-1, 6), self.goal])

    def poses(self, z: Array) -> Array:
        """Evaluation poses x^q (N_q, 6) of free variables z."""
        out: Array = self.C0 + self.B_int @ np.asarray(z, dtype=float).reshape(-1, 6)
        return out

    # --- the objective ----------------------------------------------------------------

    def _g1(self, xq: Array) -> float:
        """G1 of (8)-(10), (20) on evaluation poses xq (N_q, 6)."""
        K = self.n_contacts
        pq = xq[:, :3]
        prod = pq @ self.pos_mat  # (N_q, 2K)
        s = prod[:, :K] - self.pc_dot_f  # offset along f_hat
        d2 = np.einsum("ij,ij->i", pq, pq)[:, None] + prod[:, K:] + self.pc_sq  # |p^q - p^c|^2
        np.maximum(d2, 0.0, out=d2)
        rho2 = d2 - s * s
        np.maximum(rho2, 0.0, out=rho2)
        t = np.maximum(np.maximum(s, -self.params.beta_p - s), 0.0) * self.inv_gamma
        t2 = np.minimum(t * t, _T2_CLIP)
        g = np.exp(1.0 - 1.0 / (1.0 - t2) - rho2 * self.inv_sigma2) * self.w_pos  # (N_q, K)
        if self.orientation:
            qq = rotvec_to_quat(xq[:, 3:])  # (N_q, 4)
            rel = qq @ self.rot_mat  # (N_q, 5K)
            vx, vy, vz = rel[:, :K], rel[:, K : 2 * K], rel[:, 2 * K : 3 * K]
            w = rel[:, 3 * K : 4 * K]
            dot = rel[:, 4 * K :]
            sv = np.sqrt(vx * vx + vy * vy + vz * vz)
            aw = np.abs(w)
            psi = 2.0 * np.arctan2(sv, aw)
            defined = psi >= AXIS_UNDEFINED_BELOW_RAD
            cos_t = np.where(w < 0, -dot, dot) / np.where(defined, sv, 1.0)
            theta = np.where(defined, np.arccos(np.clip(cos_t, -1.0, 1.0)), np.pi)
            vals = np.concatenate([theta, psi, np.sqrt(d2)], axis=1)  # (N_q, 3K)
            logi = 1.0 / (1.0 + np.exp(vals * self.log_scale + self.log_shift))
            hv, hpsi, hp = logi[:, :K], logi[:, K : 2 * K], logi[:, 2 * K :]
            g = g + hp * (hv + hpsi) * self.w_rot
        return float(g.max(axis=1).sum())

    def terms(self, z: Array) -> tuple[float, float, float, float]:
        """(G1, G2, G3, G4) at free variables z."""
        Z = np.asarray(z, dtype=float).reshape(-1, 6)
        xq = self.C0 + self.B_int @ Z
        if self.g1_override is not None:
            g_1 = self.g1_override(xq)
        elif self.has_contacts:
            g_1 = self._g1(xq)
        else:
            g_1 = 0.0
        w6 = self.w6
        dz = Z - self.Z_init
        g_2 = float(np.einsum("ij,ij->j", dz, dz) @ w6)  # (22)
        dq = xq[1:] - xq[:-1]
        g_3 = float(np.einsum("ij,ij->j", dq, dq) @ w6)  # (23)
        full = np.vstack([self.start, Z, self.goal])
        dc = full[1:] - full[:-1]
        d = (dc * dc) @ w6  # (25)
        g_4 = float(np.abs(d - d.mean()).sum())  # (24), (26)
        return g_1, g_2, g_3, g_4

    def __call__(self, z: Array) -> float:
        a1, a2, a3, a4 = self.alpha
        g_1, g_2, g_3, g_4 = self.terms(z)
        return a1 * g_1 + a2 * g_2 + a3 * g_3 + a4 * g_4


def g1_override_active(cf: CostFunction) -> bool:
    return cf.g1_override is not None


def build_cost(
    X_init: Array,
    contacts: Sequence[Contact],
    params: MethodParams,
    *,
    g1_override: G1Override | None = None,
) -> CostFunction:
    """Pure builder of L(X, C) of (7) over the interior control points.

    ``X_init`` (N, 6): the taught control points (start and goal are kept fixed; G2 pulls
    towards the interior ones). ``contacts``: the history C of (5). ``g1_override`` replaces
    G1 of (8) by a function of the evaluation poses (N_q, 6) -> float (the baseline's (29)).
    """
    return CostFunction(X_init, contacts, params, g1_override)
