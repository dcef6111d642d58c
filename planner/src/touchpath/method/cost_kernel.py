"""The fast objective: L of (7) over the free variables, every constant precomputed.

Same maths as :mod:`touchpath.method.cost` (held to it at 1e-9 by a test), arranged for speed; one
evaluation is a fixed sequence of about fifty NumPy operations on (K, N_q) arrays, with no
Python loop and no SciPy object:

* the evaluation poses are ``X^T @ B^T`` with a row of ones appended to X^T (the cardinal
  functions sum to one), which carries every per-contact constant through the products;
* one (3K, 7) @ (7, N_q) product gives, for every (contact, pose) pair, the offset along the
  force from the plateau's centre, s / sigma_p and the cross term of |p^q - p^c|^2;
* the relative rotation ``q^q (x) conj(q^c)`` is linear in q^q, so one (5K, 4) @ (4, N_q)
  product gives its four components and its vector part's dot with the moment axis;
* the plateau bump and the across-force Gaussian share one ``exp``; the three logistics
  (h^v, h^psi, h^p) share another;
* arrays are contact-major, so the max over contacts (9) is a reduction over rows;
* alpha_2 G2 + alpha_3 G3 is a quadratic form in z, precomputed; G4 is one product of the
  squared control-point increments with a centring matrix.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from touchpath.method.contact import Contact
from touchpath.method.cost import AXIS_UNDEFINED_BELOW_RAD, WRENCH_EPS  # the spec's floors
from touchpath.method.errors import PlannerError
from touchpath.method.params import MethodParams
from touchpath.method.spline import basis

Array = NDArray[np.float64]

__all__ = [
    "AXIS_UNDEFINED_BELOW_RAD",
    "WRENCH_EPS",
    "CostFunction",
    "build_cost",
    "quat_conj_right_matrices",
    "rotvec_to_quat",
]

# t^2 is clipped before 1/(1 - t^2) so |t| >= 1 (outside the bump) gives a finite exponent
# below -999; with the exponent floored at _EXP_FLOOR that is exp(-700) = 1e-304 where the
# bump is 0. The floor matters for speed: exp() takes a slow path for results that
# underflow, ten times slower here.
_T2_CLIP = 0.999
_EXP_FLOOR = -700.0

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


class PathCoordinates:
    """The free variables z = X[1:-1].ravel() (6 D,) of a path whose start and goal X[0],
    X[-1] stay fixed, and its evaluation poses B @ X; shared by the NumPy and the compiled
    objective."""

    def __init__(self, X_init: Array, params: MethodParams) -> None:
        X_init = np.asarray(X_init, dtype=float)
        if X_init.ndim != 2 or X_init.shape[1] != 6 or X_init.shape[0] < 3:
            raise PlannerError(
                f"X_init must be (N, 6) with N >= 3 (a via point to move), got {X_init.shape}"
            )
        if not np.all(np.isfinite(X_init)):
            raise PlannerError("X_init must be finite")
        self.params = params
        self.n_ctrl = n = X_init.shape[0]
        self.n_free = 6 * (n - 2)
        self.start = X_init[0].copy()
        self.goal = X_init[-1].copy()
        self.Z_init = X_init[1:-1].copy()  # (D, 6)
        self.B = np.ascontiguousarray(basis(n, params.n_q), dtype=float)  # (N_q, N)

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
        out: Array = self.B @ self.unpack(z)
        return out


class CostFunction(PathCoordinates):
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
        super().__init__(X_init, params)
        X_init = np.asarray(X_init, dtype=float)
        n = self.n_ctrl
        # Control points transposed with a row of ones: the cardinal functions sum to one,
        # so the evaluation poses get a ones row too, which carries every constant offset
        # through the same matrix products. Everything per pair (contact, pose) is laid out
        # contact-major, (K, N_q), so the max over contacts (9) reduces over rows, which
        # NumPy does with contiguous vector operations.
        self._BT = np.ascontiguousarray(self.B.T)  # (N, N_q)
        self._X7T = np.ones((7, n))  # control points transposed, plus the ones row
        self._X7T[:6, 0], self._X7T[:6, -1] = self.start, self.goal
        self.w6 = np.array([params.w_p] * 3 + [params.w_o] * 3)  # diag of W (21)
        self.alpha = params.alpha
        self.g1_override = g1_override
        self._setup_shape_terms(X_init)
        self._setup_contacts(list(contacts))

    def _setup_shape_terms(self, X_init: Array) -> None:
        """alpha_2 G2 + alpha_3 G3 as the quadratic z^T H z + g . z + c, and G4's map."""
        a2, a3 = self.alpha[1], self.alpha[2]
        d = self.n_ctrl - 2
        Bd = np.diff(self.B, axis=0)  # (N_q - 1, N): increments of the evaluation poses
        Bi = Bd[:, 1:-1]  # (N_q - 1, D)
        e = np.outer(Bd[:, 0], self.start) + np.outer(Bd[:, -1], self.goal)  # (N_q - 1, 6)
        W = np.diag(self.w6)
        # z is Z raveled row-major, so a per-kind weight is kron(., W) (22), (23).
        H = a2 * np.kron(np.eye(d), W) + a3 * np.kron(Bi.T @ Bi, W)
        g = -2.0 * a2 * (self.Z_init * self.w6).ravel() + 2.0 * a3 * ((Bi.T @ e) * self.w6).ravel()
        c = a2 * float(np.sum(self.Z_init**2 * self.w6)) + a3 * float(np.sum(e**2 * self.w6))
        self._H, self._g, self._c = H, g, c
        # G4 (24)-(26): control-point increments dX = Dz @ z + d0, then the centred weighted
        # squared lengths d_i - d_ave in one product with Wc.
        Dn = np.diff(np.eye(self.n_ctrl), axis=0)  # (N - 1, N)
        self._Dz = np.kron(Dn[:, 1:-1], np.eye(6))  # (6 (N - 1), 6 D)
        self._d0 = (np.outer(Dn[:, 0], self.start) + np.outer(Dn[:, -1], self.goal)).ravel()
        m = self.n_ctrl - 1
        self._Wc = np.kron(np.eye(m) - 1.0 / m, self.w6[:, None])  # (6 (N - 1), N - 1)

    def _setup_contacts(self, contacts: list[Contact]) -> None:
        p = self.params
        # A contact with neither force nor moment contributes nothing at all; leaving it out
        # keeps G1 exactly 0 when no contact has a wrench.
        contacts = [
            c
            for c in contacts
            if np.linalg.norm(c.force) >= WRENCH_EPS or np.linalg.norm(c.moment) >= WRENCH_EPS
        ]
        self.n_contacts = K = len(contacts)
        self.has_contacts = bool(contacts) and self.g1_override is None
        if not self.has_contacts:
            return
        pc = np.array([c.position for c in contacts])  # (K, 3)
        f = np.array([c.force for c in contacts])  # (K, 3)
        n = np.array([c.moment for c in contacts])  # (K, 3)
        fn = np.linalg.norm(f, axis=1)
        nn = np.linalg.norm(n, axis=1)
        has_f = fn >= WRENCH_EPS
        has_n = nn >= WRENCH_EPS
        f_hat = np.where(has_f[:, None], f / np.where(has_f, fn, 1.0)[:, None], 0.0)
        v_c = np.where(has_n[:, None], n / np.where(has_n, nn, 1.0)[:, None], 0.0)
        s_pc = np.einsum("ij,ij->i", pc, f_hat)  # p^c . f_hat
        inv_g, inv_s = 1.0 / p.gamma_p, 1.0 / p.sigma_p
        # One (3K, 7) @ (7, N_q) product gives, per pair (contact, pose):
        #   S' = (s + beta_p/2) / gamma_p: the offset along f_hat from the plateau's centre,
        #   s / sigma_p, and (|p^c|^2 - 2 p . p^c) / sigma_p^2 (|p|^2 added later).
        M = np.zeros((7, 3 * K))
        M[:3, :K] = f_hat.T * inv_g
        M[6, :K] = (-s_pc + 0.5 * p.beta_p) * inv_g
        M[:3, K : 2 * K] = f_hat.T * inv_s
        M[6, K : 2 * K] = -s_pc * inv_s
        M[:3, 2 * K :] = -2.0 * pc.T * inv_s**2
        M[6, 2 * K :] = np.einsum("ij,ij->i", pc, pc) * inv_s**2
        self.pos_mat = np.ascontiguousarray(M.T)  # (3K, 7)
        self.half_plateau = 0.5 * p.beta_p * inv_g
        self.inv_sigma2 = inv_s**2
        # w1^p folded into the exponent: w exp(x) = exp(x + ln w); a contact without a force
        # (or w1^p = 0) gets an exponent far below the floor.
        w_pos = p.w1_p * has_f.astype(float)
        self.pos_add = np.where(w_pos > 0, 1.0 + np.log(np.where(w_pos > 0, w_pos, 1.0)), -1e4)
        self.pos_add = self.pos_add[:, None]  # (K, 1)
        self.orientation = p.w1_o != 0.0 and bool(np.any(has_n))
        if self.orientation:
            q_c = rotvec_to_quat(np.array([c.rotvec for c in contacts]))
            Mq = quat_conj_right_matrices(q_c)  # (4, 4, K)
            # The dot of the relative rotation's vector part with v^c is linear in q^q too.
            A = np.einsum("ajk,kj->ak", Mq[:, :3, :], v_c)  # (4, K)
            # (4, 5K): x_1..x_K, y.., z.., w.., dot..
            rot = np.concatenate([Mq.reshape(4, -1), A], axis=1)
            self.rot_mat = np.ascontiguousarray(rot.T)  # (5K, 4)
            # w1^o folded into h^p: w / (1 + e^x) = 1 / (1/w + e^(x - ln w)); a contact
            # without a moment gets 1 / (e^x + 1e300) ~ 0.
            w_rot = p.w1_o * has_n.astype(float)
            pos_w = np.where(w_rot > 0, w_rot, 1.0)
            rot_add = np.where(w_rot > 0, 1.0 / pos_w, 1e300)
            rot_shift = np.where(w_rot > 0, -np.log(pos_w), 0.0)
            # h^v, h^psi, h^p as 1 / (1 + exp(scale * value + shift)) over one (3K, N_q)
            # block of values [theta, psi / 2, z_o / sigma_p].
            self.log_scale = np.concatenate(
                [np.full(K, -p.a_v), np.full(K, 2.0 * p.a_psi), np.full(K, p.a_p * p.sigma_p)]
            )[:, None]
            self.log_shift = np.concatenate(
                [
                    np.full(K, p.a_v * p.b_v),
                    np.full(K, -p.a_psi * p.b_psi),
                    np.full(K, -p.a_p * p.b_p) + rot_shift,
                ]
            )[:, None]
            self.log_add = np.concatenate([np.ones(2 * K), rot_add])[:, None]
            self._q = np.empty((4, p.n_q))
            self._vals = np.empty((3 * K, p.n_q))

    # --- the objective ----------------------------------------------------------------

    def _g1(self, xqT: Array) -> float:
        """G1 of (8)-(10), (20) on evaluation poses xqT (7, N_q), transposed, last row ones."""
        K = self.n_contacts
        P = self.pos_mat @ xqT  # (3K, N_q)
        Sc, Ss, d2n = P[:K], P[K : 2 * K], P[2 * K :]
        pq = xqT[:3]
        # np.add.reduce of the squares is twice as fast as einsum on these small arrays.
        d2n += np.add.reduce(pq * pq, axis=0) * self.inv_sigma2  # |d|^2 / sigma^2
        np.maximum(d2n, 0.0, out=d2n)  # rounding can leave -1e-17
        # Plateau bump: t = distance outside [-beta_p, 0] along f_hat, in units of gamma_p.
        t = np.abs(Sc)
        t -= self.half_plateau
        np.maximum(t, 0.0, out=t)
        t *= t
        np.minimum(t, _T2_CLIP, out=t)
        np.subtract(1.0, t, out=t)
        np.reciprocal(t, out=t)
        # exponent 1 + ln w1^p - 1/(1 - t^2) - rho^2/sigma^2, rho^2 = |d|^2 - s^2
        arg = Ss * Ss
        arg += self.pos_add
        arg -= d2n
        arg -= t
        np.maximum(arg, _EXP_FLOOR, out=arg)
        g = np.exp(arg, out=arg)  # (K, N_q): w1^p g1^p
        if self.orientation:
            r = xqT[3:6]
            a = np.sqrt(np.add.reduce(r * r, axis=0))
            h = 0.5 * a
            q = self._q
            # sin(a/2)/a loses nothing for small a; a == 0 only meets r == 0.
            np.multiply(r, np.sin(h) / np.maximum(a, 1e-300), out=q[:3])
            np.cos(h, out=q[3])
            rel = self.rot_mat @ q  # (5K, N_q): q^q (x) conj(q^c), and its dot with v^c
            vec2 = rel[: 3 * K] * rel[: 3 * K]
            sv = vec2[:K] + vec2[K : 2 * K]
            sv += vec2[2 * K :]
            np.sqrt(sv, out=sv)  # |vector part|
            w = rel[3 * K : 4 * K]
            vals = self._vals
            half_psi = np.arctan2(sv, np.abs(w), out=vals[K : 2 * K])  # psi / 2
            # cos theta between the axis sign(w) vec/|vec| and v^c; theta = pi (cos = -1)
            # where psi is too small for an axis.
            sv += 1e-300
            np.copysign(sv, w, out=sv)
            cos_t = rel[4 * K :] / sv
            np.putmask(cos_t, half_psi < 0.5 * AXIS_UNDEFINED_BELOW_RAD, -1.0)
            np.maximum(cos_t, -1.0, out=cos_t)
            np.minimum(cos_t, 1.0, out=cos_t)
            np.arccos(cos_t, out=vals[:K])
            np.sqrt(d2n, out=vals[2 * K :])  # z_o / sigma_p
            vals *= self.log_scale
            vals += self.log_shift
            np.exp(vals, out=vals)
            vals += self.log_add
            np.reciprocal(vals, out=vals)
            gr = vals[:K] + vals[K : 2 * K]  # h^v + h^psi
            gr *= vals[2 * K :]  # w1^o h^p
            g += gr
        return float(g.max(axis=0).sum())

    def terms(self, z: Array) -> tuple[float, float, float, float]:
        """(G1, G2, G3, G4) at free variables z, each straight from its equation."""
        X = self.unpack(z)
        xq = self.B @ X
        if self.g1_override is not None:
            g_1 = self.g1_override(xq)
        elif self.has_contacts:
            g_1 = self._g1(np.vstack([X.T, np.ones((1, X.shape[0]))]) @ self._BT)
        else:
            g_1 = 0.0
        W = np.diag(self.w6)
        dz = X[1:-1] - self.Z_init
        g_2 = float(np.einsum("ij,jk,ik->", dz, W, dz))  # (22)
        dq = np.diff(xq, axis=0)
        g_3 = float(np.einsum("ij,jk,ik->", dq, W, dq))  # (23)
        dc = np.diff(X, axis=0)
        d = np.einsum("ij,jk,ik->i", dc, W, dc)  # (25)
        g_4 = float(np.abs(d - d.mean()).sum())  # (24), (26)
        return g_1, g_2, g_3, g_4

    def __call__(self, z: Array) -> float:
        """L(z) of (7); the hot path of the optimiser."""
        X7T = self._X7T
        X7T[:6, 1:-1] = z.reshape(-1, 6).T
        if self.g1_override is not None:
            g_1 = self.g1_override(self.B @ X7T[:6].T)
        elif self.has_contacts:
            g_1 = self._g1(X7T @ self._BT)
        else:
            g_1 = 0.0
        quad = float(z @ (self._H @ z + self._g)) + self._c  # alpha_2 G2 + alpha_3 G3
        dx = self._Dz @ z
        dx += self._d0
        dx *= dx
        g_4 = float(np.abs(dx @ self._Wc).sum())
        return self.alpha[0] * g_1 + quad + self.alpha[3] * g_4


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
