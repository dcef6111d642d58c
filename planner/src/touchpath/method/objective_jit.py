"""The compiled objective L of (7): G1 .. G4 and the guards, over plain float64 arrays.

:func:`jit_cost` (and :func:`jit_terms`, :func:`jit_cost_many`) take the arrays
:class:`touchpath.method.cost_jit.JitCost` builds: G1 from the pair loops of
:mod:`touchpath.method.pairs_jit` (every pair, or from _SKIP_MIN_CONTACTS contacts on only
those :mod:`touchpath.method.skip_jit` cannot rule out), G2 .. G4 of (22)-(26) from the
control points and poses, and the penalties of :mod:`touchpath.method.guards`.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from touchpath.method import jit_cache, jit_target
from touchpath.method.jit_layout import (
    _C_WO,
    _G_A,
    _G_HALF,
    _G_KIND,
    _G_REACH,
    _G_RO,
    _G_RP,
    _G_W,
    _P_A1,
    _P_A2,
    _P_A3,
    _P_A4,
    _P_ORIENT,
    _P_SKIP,
    _P_WO,
    _P_WP,
    GUARD_AVOID,
    GUARD_CORRIDOR,
    GUARD_FLOOR,
    GUARD_LOCAL_FLOOR,
    GUARD_REACH,
)
from touchpath.method.pairs_jit import _fill_pose_rows, _fill_poses, _pair_full, _pair_position
from touchpath.method.skip_jit import _SKIP_MIN_CONTACTS, _g1_skip, _skipping

Array = NDArray[np.float64]

__all__ = ["guard_total", "jit_cost", "jit_cost_many", "jit_terms"]

jit_target.require_configured()  # configure() ran: the CPU features are chosen
jit_cache.install()  # one cache stamp for all the objective's files (see jit_cache)


@numba.njit(cache=True)
def _g1_total(nq: int, C: Array, prm: Array, scratch: Array, bnd: Array) -> float:
    """G1 of (8): the sum over poses of the max over contacts of g1 (9), (10), (20).

    Contacts outer, poses inner: per contact branch-free loops over the poses (rows of
    ``scratch``) raise each pose's running max; LLVM vectorises them. From
    _SKIP_MIN_CONTACTS contacts on, block by block and only the pairs that can raise the
    max (_g1_blocks); the max is the same.
    """
    orient = prm[_P_ORIENT] != 0.0
    _fill_pose_rows(nq, scratch, orient)
    if C.shape[0] >= _SKIP_MIN_CONTACTS and _skipping(prm[_P_SKIP], bnd[bnd.shape[0] - 1]):
        _g1_skip(nq, C, prm, scratch, bnd, orient)
    else:
        for c in range(C.shape[0]):
            if orient and C[c, _C_WO] > 0.0:
                _pair_full(scratch, C, c, prm, 0, scratch.shape[1])
            else:
                _pair_position(scratch, C, c, prm, 0, scratch.shape[1])
    total = 0.0
    best = scratch[10]
    for k in range(nq):
        total += best[k]
    return total


@numba.njit(cache=True)
def _shape_terms(
    z: Array, X: Array, P: Array, nq: int, z_init: Array, prm: Array
) -> tuple[float, float, float]:
    """(G2, G3, G4) of (22)-(26) from z, the filled control points X and the pose rows
    P[0:6, :nq]."""
    wp, wo = prm[_P_WP], prm[_P_WO]
    g2 = 0.0
    for i in range(z.shape[0]):
        d = z[i] - z_init[i]
        g2 += (wp if i % 6 < 3 else wo) * d * d
    g3 = 0.0
    for k in range(nq - 1):
        sp = 0.0
        so = 0.0
        for j in range(3):
            d = P[j, k + 1] - P[j, k]
            sp += d * d
            d = P[j + 3, k + 1] - P[j + 3, k]
            so += d * d
        g3 += wp * sp + wo * so
    m = X.shape[0] - 1
    mean = 0.0
    for i in range(m):
        mean += _segment(X, i, wp, wo)
    mean /= m
    g4 = 0.0
    for i in range(m):
        g4 += abs(_segment(X, i, wp, wo) - mean)
    return g2, g3, g4


@numba.njit(cache=True)
def _segment(X: Array, i: int, wp: float, wo: float) -> float:
    """d_i of (25): the weighted squared distance between control points i and i + 1."""
    sp = 0.0
    so = 0.0
    for j in range(3):
        d = X[i + 1, j] - X[i, j]
        sp += d * d
        d = X[i + 1, j + 3] - X[i, j + 3]
        so += d * d
    return wp * sp + wo * so


@numba.njit(cache=True)
def jit_terms(
    z: Array,
    X: Array,
    BT: Array,
    z_init: Array,
    C: Array,
    prm: Array,
    scratch: Array,
    bnd: Array,
) -> tuple[float, float, float, float]:
    """(G1, G2, G3, G4) at the free variables z; X, scratch and bnd are work arrays (bnd
    also holds the contacts' table, see JitCost)."""
    _fill_poses(z, X, BT, scratch)
    nq = BT.shape[1]
    g1 = _g1_total(nq, C, prm, scratch, bnd) if C.shape[0] > 0 else 0.0
    g2, g3, g4 = _shape_terms(z, X, scratch, nq, z_init, prm)
    return g1, g2, g3, g4


@numba.njit(cache=True)
def guard_total(nq: int, P: Array, G: Array) -> float:
    """Sum over the guards G (K, 10) and the evaluation poses P[0:6, :nq] of the penalties
    of touchpath.method.guards: an avoided pose, w (1 - d^2)^2 inside its ellipsoid (d^2 = |dp|^2 /
    r_p^2 + |dr|^2 / r_o^2 < 1); the reach sphere, w times the distance beyond it (m); the
    floor, w times the depth below it (m); a local floor, the same within its radius; a
    corridor, w (1 - rho^2 / R^2) times the distance (m) beyond its half-width along its axis,
    for poses within R of its axis line (rho their distance from it)."""
    total = 0.0
    for g in range(G.shape[0]):
        kind, w = G[g, _G_KIND], G[g, _G_W]
        if kind == GUARD_AVOID:
            ip = 1.0 / (G[g, _G_RP] * G[g, _G_RP])
            io = 1.0 / (G[g, _G_RO] * G[g, _G_RO])
            for k in range(nq):
                dp = 0.0
                do = 0.0
                for j in range(3):
                    d = P[j, k] - G[g, _G_A + j]
                    dp += d * d
                    d = P[j + 3, k] - G[g, _G_A + 3 + j]
                    do += d * d
                d2 = dp * ip + do * io
                if d2 < 1.0:
                    total += w * (1.0 - d2) * (1.0 - d2)
        elif kind == GUARD_REACH:
            for k in range(nq):
                dist = 0.0
                for j in range(3):
                    d = P[j, k] - G[g, _G_A + j]
                    dist += d * d
                out = math.sqrt(dist) - G[g, _G_A + 3]
                if out > 0.0:
                    total += w * out
        elif kind == GUARD_LOCAL_FLOOR:
            r2 = G[g, _G_A + 3] * G[g, _G_A + 3]
            for k in range(nq):
                dist = 0.0
                for j in range(3):
                    d = P[j, k] - G[g, _G_A + j]
                    dist += d * d
                below = G[g, _G_A + 4] - P[2, k]
                if dist < r2 and below > 0.0:
                    total += w * below
        elif kind == GUARD_CORRIDOR:
            r2 = G[g, _G_REACH] * G[g, _G_REACH]
            half = G[g, _G_HALF]
            for k in range(nq):
                along = 0.0
                dist = 0.0
                for j in range(3):
                    d = P[j, k] - G[g, _G_A + j]
                    along += d * G[g, _G_A + 3 + j]
                    dist += d * d
                rho2 = dist - along * along
                out = abs(along) - half
                if rho2 < r2 and out > 0.0:
                    total += w * (1.0 - rho2 / r2) * out
        elif kind == GUARD_FLOOR:  # unknown kinds: refused by check_guards, add nothing here
            for k in range(nq):
                below = G[g, _G_A + 2] - P[2, k]
                if below > 0.0:
                    total += w * below
    return total


@numba.njit(cache=True)
def jit_cost(
    z: Array,
    X: Array,
    BT: Array,
    z_init: Array,
    C: Array,
    prm: Array,
    scratch: Array,
    bnd: Array,
    G: Array,
) -> float:
    """L(z) of (7) with BT = B^T (N, N_q), plus the guards G (K, 10) (none: the paper's L);
    X (N, 6), scratch (_S_ROWS, N_q rounded up to a multiple of 8, row 9 ones) and bnd
    (the contacts' table and the bounds' work space, see JitCost) are work arrays."""
    g1, g2, g3, g4 = jit_terms(z, X, BT, z_init, C, prm, scratch, bnd)
    cost = prm[_P_A1] * g1 + prm[_P_A2] * g2 + prm[_P_A3] * g3 + prm[_P_A4] * g4
    if G.shape[0] > 0:
        cost += guard_total(BT.shape[1], scratch, G)
    return cost


@numba.njit(cache=True)
def jit_cost_many(
    Z: Array,
    X: Array,
    BT: Array,
    z_init: Array,
    C: Array,
    prm: Array,
    scratch: Array,
    bnd: Array,
    G: Array,
) -> Array:
    """jit_cost at each row of Z (M, 6 D), in one compiled call (for timing and tests)."""
    out = np.empty(Z.shape[0])
    for i in range(Z.shape[0]):
        out[i] = jit_cost(Z[i], X, BT, z_init, C, prm, scratch, bnd, G)
    return out
