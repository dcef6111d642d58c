"""The compiled objective: L of (7) as numba functions over plain float64 arrays.

The same function as :mod:`touchpath.method.cost_kernel` (a test holds the two to 1e-12 relative),
written as loops that numba compiles once (``cache=True``: the machine code is kept
in ``__pycache__`` and reloaded by later processes). Everything constant during one
optimisation is precomputed by :func:`build_jit_cost` into a few arrays:

* ``BT`` (N, N_q): the spline basis, transposed; ``X`` (N, 6): a work copy of the control
  points whose first and last rows hold the fixed start and goal;
* ``z_init`` (6 D,): the taught interior points (G2);
* ``C`` (K, 16): per contact, position, unit force, unit moment, conjugate quaternion, the
  position weight (w1^p, or 0 without a force) and the orientation weight (w1^o, or 0
  without a moment) — see the ``_C_*`` column indices;
* ``prm``: the scalar parameters (the ``_P_*`` indices).

One evaluation computes the evaluation poses ``B @ X`` as rows, then, contact by contact,
runs branch-free, vectorised loops over the poses that raise each pose's running max of g1
over contacts (9). The compiled code is spread over modules of this package, one stamp for
numba's cache of them all (:mod:`touchpath.method.jit_cache`):

* :mod:`touchpath.method.fastmath`: branch-free exp, sine, cosine and arctangents;
* :mod:`touchpath.method.jit_layout`: the columns of ``C``, ``prm``, the guards and the work
  arrays, and the kernel's floors;
* :mod:`touchpath.method.pairs_jit`: the poses and the pair loops of (10), (20);
* :mod:`touchpath.method.bounds_jit`, :mod:`touchpath.method.skip_jit`: from
  _SKIP_MIN_CONTACTS contacts on, the pairs that cannot raise the max are skipped, with G1
  the same to the last bit;
* :mod:`touchpath.method.objective_jit`: G1 .. G4, the guards and L (:func:`jit_cost`);
* :mod:`touchpath.method.nelder_mead_jit`: SciPy's Nelder-Mead on it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from touchpath.method.contact import Contact
from touchpath.method.cost_kernel import WRENCH_EPS, PathCoordinates, rotvec_to_quat
from touchpath.method.errors import PlannerError
from touchpath.method.guards import check_guards
from touchpath.method.jit_layout import (
    _BLOCK,
    _C_COLS,
    _C_F,
    _C_LNWP,
    _C_P,
    _C_Q,
    _C_V,
    _C_WO,
    _C_WP,
    _G_COLS,
    _P_A1,
    _P_A2,
    _P_A3,
    _P_A4,
    _P_AP,
    _P_APSI,
    _P_AV,
    _P_BETA,
    _P_BP,
    _P_BPSI,
    _P_BV,
    _P_GAMMA,
    _P_HALF,
    _P_INV_G,
    _P_INV_S2,
    _P_LEN,
    _P_ORIENT,
    _P_SIGMA,
    _P_SKIP,
    _P_WO,
    _P_WP,
    _R_COLS,
    _R_R2,
    _S_ROWS,
    _SKIP_MODES,
    _T_ROWS,
)
from touchpath.method.objective_jit import guard_total, jit_cost, jit_cost_many, jit_terms
from touchpath.method.params import MethodParams

Array = NDArray[np.float64]

__all__ = ["JitCost", "build_jit_cost"]


class JitCost(PathCoordinates):
    """L(z) of (7) over z = X[1:-1].ravel(), compiled; the interface of
    :class:`touchpath.method.cost_kernel.CostFunction` (``pack``, ``unpack``, ``poses``, ``terms``,
    call). ``args`` is the tuple of arrays the compiled functions take after z."""

    def __init__(
        self,
        X_init: Array,
        contacts: Sequence[Contact],
        params: MethodParams,
        guards: Array | None = None,
    ) -> None:
        super().__init__(X_init, params)
        self.X = np.array(X_init, dtype=float, order="C")  # rows 0 and -1 stay fixed
        self.z_init = self.Z_init.ravel().copy()
        self.C = self._contact_array(list(contacts), params)
        self.n_contacts = self.C.shape[0]
        p = params
        prm = np.zeros(_P_LEN)
        prm[[_P_BETA, _P_GAMMA, _P_SIGMA]] = p.beta_p, p.gamma_p, p.sigma_p
        prm[[_P_AV, _P_BV, _P_APSI, _P_BPSI, _P_AP, _P_BP]] = (
            p.a_v, p.b_v, p.a_psi, p.b_psi, p.a_p, p.b_p,
        )  # fmt: skip
        prm[[_P_A1, _P_A2, _P_A3, _P_A4]] = p.alpha
        prm[[_P_WP, _P_WO]] = p.w_p, p.w_o
        prm[_P_ORIENT] = float(np.any(self.C[:, _C_WO] > 0.0))
        prm[_P_SKIP] = 1.0
        inv_g = 1.0 / p.gamma_p  # the pair loops' constants, rounded as they computed them
        prm[[_P_INV_G, _P_HALF, _P_INV_S2]] = (
            inv_g, 0.5 * p.beta_p * inv_g, 1.0 / (p.sigma_p * p.sigma_p),
        )  # fmt: skip
        self.prm = prm
        # pose rows for the pair loops (see _g1_total), padded to a multiple of 8 (whole
        # vectors, no tail); the padding holds the identity quaternion, a valid pose.
        self.scratch = np.zeros((_S_ROWS, -(-p.n_q // _BLOCK) * _BLOCK))
        self.scratch[9] = 1.0
        # bnd: the contacts' table CT (C transposed, _T_ROWS rows, padded to whole vectors
        # with identity quaternions), then per block of poses its contacts' bounds (UB)
        # and its region (REG, _R_COLS columns), then _adapt's state (see _g1_skip)
        nb = self.scratch.shape[1] // _BLOCK
        width = max(_R_COLS, -(-self.n_contacts // 8) * 8)
        self.bnd = np.zeros((_T_ROWS + 2 * nb + 1, width))
        self.bnd[_C_Q + 3] = 1.0
        self.bnd[:_T_ROWS, : self.n_contacts] = self.C.T
        self.bnd[_T_ROWS + nb : _T_ROWS + 2 * nb, _R_R2] = -1.0  # empty regions
        self.BT = np.ascontiguousarray(self.B.T)
        self.contacts = list(contacts)
        G = np.zeros((0, _G_COLS)) if guards is None else check_guards(guards)
        self.G = np.ascontiguousarray(G)
        self.args = (
            self.X, self.BT, self.z_init, self.C, self.prm, self.scratch, self.bnd, self.G,
        )  # fmt: skip
        self._terms_args = self.args[:-1]

    def with_guards(self, extra: Array) -> JitCost:
        """The same objective with the guard rows ``extra`` (K, 10) added to its own."""
        rows = np.vstack([self.G, np.asarray(extra, dtype=float).reshape(-1, _G_COLS)])
        X_init = np.vstack([self.start, self.Z_init, self.goal])
        return JitCost(X_init, self.contacts, self.params, rows)

    def guard(self, z: Array) -> float:
        """The guards' penalty alone at free variables z (0 when the path keeps clear)."""
        jit_terms(self._z(z), *self._terms_args)
        return float(guard_total(self.BT.shape[1], self.scratch, self.G))

    @staticmethod
    def _contact_array(contacts: list[Contact], p: MethodParams) -> Array:
        """C (K, 16) of the contacts with a force or a moment (others add nothing)."""
        rows = []
        for c in contacts:
            fn, nn = float(np.linalg.norm(c.force)), float(np.linalg.norm(c.moment))
            has_f, has_n = fn >= WRENCH_EPS, nn >= WRENCH_EPS
            if not (has_f or has_n):
                continue
            row = np.zeros(_C_COLS)
            row[_C_P : _C_P + 3] = c.position
            if has_f:
                row[_C_F : _C_F + 3] = c.force / fn
            if has_n:
                row[_C_V : _C_V + 3] = c.moment / nn
            q = rotvec_to_quat(np.asarray(c.rotvec, dtype=float)[None, :])[0]
            row[_C_Q : _C_Q + 4] = -q[0], -q[1], -q[2], q[3]
            row[_C_WP] = p.w1_p if has_f else 0.0
            row[_C_WO] = p.w1_o if has_n else 0.0
            row[_C_LNWP] = 1.0 + math.log(row[_C_WP]) if row[_C_WP] > 0 else 0.0
            rows.append(row)
        return np.array(rows, dtype=float).reshape(-1, _C_COLS)

    def _z(self, z: Array) -> Array:
        z = np.ascontiguousarray(z, dtype=float)
        if z.shape != (self.n_free,):
            raise PlannerError(f"z must be ({self.n_free},), got {z.shape}")
        return z

    def terms(self, z: Array) -> tuple[float, float, float, float]:
        """(G1, G2, G3, G4) at free variables z."""
        g = jit_terms(self._z(z), *self._terms_args)
        return float(g[0]), float(g[1]), float(g[2]), float(g[3])

    def __call__(self, z: Array) -> float:
        """L(z) of (7)."""
        return float(jit_cost(self._z(z), *self.args))

    def many(self, Z: Array) -> Array:
        """L at each row of Z (M, 6 D), in one compiled call."""
        Z = np.ascontiguousarray(Z, dtype=float)
        if Z.ndim != 2 or Z.shape[1] != self.n_free:
            raise PlannerError(f"Z must be (M, {self.n_free}), got {Z.shape}")
        out: Array = jit_cost_many(Z, *self.args)
        return out

    @property
    def skip_mode(self) -> str:
        """Whether pairs that cannot raise the max (9) are skipped: "auto" (the default:
        from _SKIP_MIN_CONTACTS contacts on, where it pays), "always" (from
        _SKIP_MIN_CONTACTS on) or "never". The cost is the same in all three, bit for bit."""
        return _SKIP_MODES[int(self.prm[_P_SKIP])]

    @skip_mode.setter
    def skip_mode(self, mode: str) -> None:
        if mode not in _SKIP_MODES:
            raise PlannerError(f"skip_mode must be one of {_SKIP_MODES}, got {mode!r}")
        self.prm[_P_SKIP] = float(_SKIP_MODES.index(mode))


def build_jit_cost(
    X_init: Array,
    contacts: Sequence[Contact],
    params: MethodParams,
    guards: Array | None = None,
) -> JitCost:
    """The compiled L(X, C) of (7) over the interior control points (see
    :func:`touchpath.method.cost_kernel.build_cost`; no ``g1_override``: the baseline's joint-space
    G1 calls a Python IK and stays with the NumPy kernel), plus ``guards`` (K, 10) rows of
    :mod:`touchpath.method.guards` (None: none, the paper's cost exactly)."""
    return JitCost(X_init, contacts, params, guards)
