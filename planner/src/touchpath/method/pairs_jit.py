"""The compiled pair loops: g1 of (10), (20) for one contact over a run of poses.

From the evaluation poses ``B @ X`` as rows of the work array ``scratch`` (structure of
arrays: positions, rotation vectors and unit quaternions, padded to whole vectors), one
contact at a time, branch-free loops over the poses compute every pair's
g1 = w1^p g1^p + w1^o h^p (h^v + h^psi) and raise the pose's running max over contacts (9).
With no branch and no call inside (the maths of :mod:`touchpath.method.fastmath`,
``error_model="numpy"``, FMA contraction the only fast-math flag), LLVM vectorises these
loops, with 512-bit vectors where the CPU has them (:mod:`touchpath.method.jit_target`).
Divisions, the slowest vector operation, are shared: the two arctangents of a pair take
one, and the sum of the three sigmoids of (20) another. The kernel's floors are kept:
the bump is exp(-700) where t^2 >= 0.999 or the exponent is below -700.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from touchpath.method import jit_cache, jit_target
from touchpath.method.fastmath import (
    _PAIR_MATH,
    SINCOS_MAX_ARG,
    acos_ratio,
    atan_ratio,
    exp_,
    sincos_,
)
from touchpath.method.jit_layout import (
    _C_F,
    _C_LNWP,
    _C_P,
    _C_Q,
    _C_V,
    _C_WO,
    _C_WP,
    _EXP_FLOOR,
    _FLOOR_VALUE,
    _P_AP,
    _P_APSI,
    _P_AV,
    _P_BETA,
    _P_BP,
    _P_BPSI,
    _P_BV,
    _P_HALF,
    _P_INV_G,
    _P_INV_S2,
    _SIG_CLIP,
    _SIN_HALF_AXIS_EPS,
    _T2_CLIP,
)

Array = NDArray[np.float64]

__all__: list[str] = []

jit_target.require_configured()  # configure() ran: the CPU features are chosen
jit_cache.install()  # one cache stamp for all the objective's files (see jit_cache)


@numba.njit(cache=True)
def _fill_poses(z: Array, X: Array, BT: Array, P: Array) -> None:
    """X[1:-1] = z (rows of 6), then the evaluation poses B @ X as the rows P[0:6] (N_q
    each): each entry summed over the control points in order (as a dot product would),
    vectorised over the poses."""
    n = X.shape[0]
    nq = BT.shape[1]
    for i in range(1, n - 1):
        for j in range(6):
            X[i, j] = z[6 * (i - 1) + j]
    for j in range(6):
        row = P[j]
        for k in range(nq):
            row[k] = 0.0
        for i in range(n):
            x = X[i, j]
            b = BT[i]
            for k in range(nq):
                row[k] += b[k] * x


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH)
def _quat_rows(P: Array, nq: int) -> int:
    """P[6:10, :nq] = the unit quaternions [x, y, z, w] of the rotation vectors P[3:6];
    returns how many had a rotation angle beyond 2 SINCOS_MAX_ARG (those rows are wrong)."""
    rx, ry, rz = P[3], P[4], P[5]
    qx, qy, qz, qw = P[6], P[7], P[8], P[9]
    n_far = 0  # an integer sum: LLVM vectorises it, unlike a floating-point max
    for k in range(nq):
        a = math.sqrt(rx[k] * rx[k] + ry[k] * ry[k] + rz[k] * rz[k])
        n_far += 1 if a > 2.0 * SINCOS_MAX_ARG else 0
        sin_h, cos_h = sincos_(0.5 * a)
        sk = sin_h / (a if a > 1e-300 else 1e-300)  # sin(a/2)/a loses nothing for small a
        qx[k] = rx[k] * sk
        qy[k] = ry[k] * sk
        qz[k] = rz[k] * sk
        qw[k] = cos_h
    return n_far


@numba.njit(cache=True)
def _fill_pose_rows(nq: int, P: Array, orient: bool) -> None:
    """From the pose rows P[0:6] (positions, rotation vectors): P[6:10] = quaternions
    [x, y, z, w] (when orient) and P[10] = 0, the running max, for the pair loops. The
    padding beyond nq keeps the identity quaternion set by :class:`JitCost`."""
    for k in range(nq):
        P[10, k] = 0.0
    if not orient or _quat_rows(P, nq) == 0:
        return
    for k in range(nq):  # absurd rotation vectors: the C library reduces them
        rx, ry, rz = P[3, k], P[4, k], P[5, k]
        a = math.sqrt(rx * rx + ry * ry + rz * rz)
        sk = math.sin(0.5 * a) / max(a, 1e-300)
        P[6, k] = rx * sk
        P[7, k] = ry * sk
        P[8, k] = rz * sk
        P[9, k] = math.cos(0.5 * a)


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH, inline="always")
def _bump_geometry(
    dx: float,
    dy: float,
    dz: float,
    fx: float,
    fy: float,
    fz: float,
    hb: float,
    inv_g: float,
    half: float,
) -> tuple[float, float, float, float]:
    """(|d|^2, t^2, t^2 clipped at 0.999, rho^2) of the plateau bump of (10) for the offset
    d = p^q - p^c (m): t the distance outside [-beta_p, 0] along f_hat in units of gamma_p,
    rho the distance across f_hat."""
    d2 = dx * dx + dy * dy + dz * dz
    s = dx * fx + dy * fy + dz * fz
    t = abs((s + hb) * inv_g) - half
    t = t if t > 0.0 else 0.0
    t2 = t * t
    t2c = t2 if t2 < _T2_CLIP else _T2_CLIP
    rho2 = d2 - s * s
    return d2, t2, t2c, (rho2 if rho2 > 0.0 else 0.0)


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH, inline="always")
def _bump(
    dx: float,
    dy: float,
    dz: float,
    fx: float,
    fy: float,
    fz: float,
    hb: float,
    inv_g: float,
    half: float,
    inv_s2: float,
    lnwp: float,
    has_f: bool,
) -> tuple[float, float]:
    """(w1^p g1^p of (10), |d|^2) for the offset d = p^q - p^c: the plateau bump along
    f_hat times the Gaussian across it, exp(-700) where the bump is 0 (the kernel's floor)."""
    d2, t2, t2c, rho2 = _bump_geometry(dx, dy, dz, fx, fy, fz, hb, inv_g, half)
    arg = lnwp - 1.0 / (1.0 - t2c) - rho2 * inv_s2
    e = exp_(arg)
    return (e if (has_f and t2 < _T2_CLIP and arg > _EXP_FLOOR) else _FLOOR_VALUE), d2


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH)
def _pair_position(P: Array, C: Array, c: int, prm: Array, k0: int, k1: int) -> None:
    """P[10, k0:k1] = max(P[10], w1^p g1^p) over the poses k0..k1-1 for contact c (no
    moment)."""
    beta = prm[_P_BETA]
    inv_g, half, inv_s2 = prm[_P_INV_G], prm[_P_HALF], prm[_P_INV_S2]
    cx, cy, cz = C[c, _C_P], C[c, _C_P + 1], C[c, _C_P + 2]
    fx, fy, fz = C[c, _C_F], C[c, _C_F + 1], C[c, _C_F + 2]
    has_f = C[c, _C_WP] > 0.0
    lnwp = C[c, _C_LNWP]
    hb = 0.5 * beta
    px, py, pz, best = P[0], P[1], P[2], P[10]
    # an unsigned index: with a signed one from k0, numba's test for negative indices
    # would stop LLVM from vectorising the loop
    for k in range(np.uint64(k0), np.uint64(k1)):
        g, _ = _bump(
            px[k] - cx, py[k] - cy, pz[k] - cz, fx, fy, fz, hb, inv_g, half, inv_s2, lnwp, has_f
        )
        b = best[k]
        best[k] = g if g > b else b


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH)
def _pair_full(P: Array, C: Array, c: int, prm: Array, k0: int, k1: int) -> None:
    """P[10, k0:k1] = max(P[10], g1) over the poses k0..k1-1 for contact c with a moment:
    g1 = w1^p g1^p + w1^o h^p (h^v + h^psi) of (10), (20). Three loops (rows P[11:16]
    carry the values between them) rather than one: each is short enough for the processor
    to overlap several poses' long dependency chains, and all four exponentials sit in the
    last (the table lookups of exp_ are cheapest together; measured, 15-20 % faster than
    with one in the first loop). The bump's 1 / (1 - t^2) and the two arctangents share one
    division, the three sigmoids another."""
    beta = prm[_P_BETA]
    a_p, b_p = prm[_P_AP], prm[_P_BP]
    a_v, b_v, a_psi, b_psi = prm[_P_AV], prm[_P_BV], prm[_P_APSI], prm[_P_BPSI]
    inv_g, half, inv_s2 = prm[_P_INV_G], prm[_P_HALF], prm[_P_INV_S2]
    cx, cy, cz = C[c, _C_P], C[c, _C_P + 1], C[c, _C_P + 2]
    fx, fy, fz = C[c, _C_F], C[c, _C_F + 1], C[c, _C_F + 2]
    vcx, vcy, vcz = C[c, _C_V], C[c, _C_V + 1], C[c, _C_V + 2]
    bx, by, bz, bw = C[c, _C_Q], C[c, _C_Q + 1], C[c, _C_Q + 2], C[c, _C_Q + 3]
    has_f = C[c, _C_WP] > 0.0
    lnwp = C[c, _C_LNWP]
    w_o = C[c, _C_WO]
    hb = 0.5 * beta
    px, py, pz, best = P[0], P[1], P[2], P[10]
    qxa, qya, qza, qwa = P[6], P[7], P[8], P[9]
    one_m_t2, arg_a, x_p, half_psi, theta = P[11], P[12], P[13], P[14], P[15]
    # unsigned indices, as in _pair_position
    lo, hi = np.uint64(k0), np.uint64(k1)
    for k in range(lo, hi):  # the bump's pieces, and x of h^p = 1 / (1 + e^x)
        d2, t2, t2c, rho2 = _bump_geometry(
            px[k] - cx, py[k] - cy, pz[k] - cz, fx, fy, fz, hb, inv_g, half
        )
        one_m_t2[k] = 1.0 - t2c
        # rho^2 / sigma^2, or inf where the bump is 0 (the exponent becomes -inf: floor)
        arg_a[k] = rho2 * inv_s2 if (has_f and t2 < _T2_CLIP) else math.inf
        xp = a_p * (math.sqrt(d2) - b_p)
        x_p[k] = xp if xp < _SIG_CLIP else _SIG_CLIP
    for k in range(lo, hi):  # the bump's exponent, psi / 2 and theta of q^q (x) conj(q^c)
        qx, qy, qz, qw = qxa[k], qya[k], qza[k], qwa[k]
        vx = qw * bx + bw * qx + qy * bz - qz * by
        vy = qw * by + bw * qy + qz * bx - qx * bz
        vz = qw * bz + bw * qz + qx * by - qy * bx
        w = qw * bw - qx * bx - qy * by - qz * bz
        sv = math.sqrt(vx * vx + vy * vy + vz * vz)
        # cos theta between the axis sign(w) vec / |vec| and v^c, rounded as the kernel's
        # (theta = acos is steep near 0 and pi: the same c keeps the same theta there)
        dot = vx * vcx + vy * vcy + vz * vcz
        cos_t = dot / math.copysign(sv + 1e-300, w)
        cos_t = cos_t if cos_t > -1.0 else -1.0
        cos_t = cos_t if cos_t < 1.0 else 1.0
        # no axis (psi / 2 below the kernel's bound, sv = sin(psi / 2)): theta = acos(-1) = pi
        cos_t = -1.0 if sv < _SIN_HALF_AXIS_EPS else cos_t
        base_h, num_h, den_h = atan_ratio(sv, abs(w))
        base_t, num_t, den_t = acos_ratio(cos_t)
        a = one_m_t2[k]
        dd = den_h * den_t
        inv = 1.0 / (a * dd)
        arg_a[k] = (lnwp - dd * inv) - arg_a[k]  # 1 + ln w1^p - 1/(1 - t^2) - rho^2/sigma^2
        half_psi[k] = base_h + num_h * (den_t * a) * inv
        theta[k] = 2.0 * (base_t + num_t * (den_h * a) * inv)
    for k in range(lo, hi):  # g1 = w1^p g1^p + w1^o (h^v + h^psi) / (1 + e^x), one division
        arg = arg_a[k]
        e = exp_(arg)
        gp = e if arg > _EXP_FLOOR else _FLOOR_VALUE
        xv = -a_v * (theta[k] - b_v)
        xs = a_psi * (2.0 * half_psi[k] - b_psi)
        ev = exp_(xv if xv < _SIG_CLIP else _SIG_CLIP)
        es = exp_(xs if xs < _SIG_CLIP else _SIG_CLIP)
        ep = exp_(x_p[k])
        g = gp + w_o * (2.0 + ev + es) / ((1.0 + ep) * (1.0 + ev) * (1.0 + es))
        b = best[k]
        best[k] = g if g > b else b
