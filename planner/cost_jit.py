"""The compiled objective: L of (7) as numba functions over plain float64 arrays.

The same function as :mod:`planner.cost_kernel` (a test holds the two to 1e-12 relative),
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

One evaluation computes the evaluation poses ``B @ X`` as rows (structure of arrays:
positions, rotation vectors and unit quaternions, padded to whole vectors), then, contact by
contact, runs branch-free loops over the poses that compute every pair's g1 = w1^p g1^p +
w1^o h^p (h^v + h^psi) of (10), (20) in full and raise the pose's running max over
contacts (9). With no branch and no call inside (a polynomial ``exp_``, ``sincos_`` and the
Cephes arctangent ``atan_ratio`` written with selects, integer bit casts for 2^k,
``error_model="numpy"``, FMA contraction the only fast-math flag), LLVM vectorises these
loops, with 512-bit vectors where the CPU has them (:mod:`planner.jit_target`); the C
library's exp, sin, cos, atan2 and acos, scalar calls, are not used there. Divisions, the
slowest vector operation, are shared: the two arctangents of a pair take one, and the sum of
the three sigmoids of (20) another. The kernel's floors are kept: the bump is exp(-700)
where t^2 >= 0.999 or the exponent is below -700.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic
from numpy.typing import NDArray

from planner import jit_target
from planner.contact import Contact
from planner.cost_kernel import (
    AXIS_UNDEFINED_BELOW_RAD,
    WRENCH_EPS,
    PathCoordinates,
    rotvec_to_quat,
)
from planner.errors import PlannerError
from planner.params import MethodParams

Array = NDArray[np.float64]

__all__ = [
    "SINCOS_MAX_ARG",
    "JitCost",
    "atan2_nn",
    "atan_ratio",
    "build_jit_cost",
    "exp_",
    "guard_total",
    "jit_cost",
    "jit_terms",
    "nelder_mead",
    "sincos_",
]

# Columns of the contact array C (K, 16).
_C_P = 0  # position p^c, 3
_C_F = 3  # unit force f_hat, 3
_C_V = 6  # unit moment v^c, 3
_C_Q = 9  # conj(q^c) as [x, y, z, w], 4
_C_WP = 13  # w1^p, 0 for a contact without a force
_C_WO = 14  # w1^o, 0 for a contact without a moment
_C_LNWP = 15  # 1 + ln w1^p (the bump's exponent offset), unused where w = 0
_C_COLS = 16

# Entries of the parameter vector prm.
_P_BETA, _P_GAMMA, _P_SIGMA = 0, 1, 2
_P_AV, _P_BV, _P_APSI, _P_BPSI, _P_AP, _P_BP = 3, 4, 5, 6, 7, 8
_P_A1, _P_A2, _P_A3, _P_A4 = 9, 10, 11, 12
_P_WP, _P_WO = 13, 14
_P_ORIENT = 15  # 1.0 when any contact has an orientation term
_P_LEN = 16

# Columns of the guard array G (K, 10): penalties of ours outside the paper's cost
# (planner.guards), zero where the path keeps clear of them.
_G_KIND = 0  # GUARD_AVOID, GUARD_REACH or GUARD_FLOOR
_G_A = 1  # avoid: pose [x, y, z, rx, ry, rz]; reach: centre [x, y, z], radius; floor: z at 3
_G_RP = 7  # avoid: radius in position, m
_G_RO = 8  # avoid: radius in rotation vector, rad
_G_W = 9  # weight
_G_COLS = 10
GUARD_AVOID, GUARD_REACH, GUARD_FLOOR = 0.0, 1.0, 2.0

# Rows of the work array ``scratch`` (_S_ROWS, N_q padded): 0-2 positions, 3-5 rotation
# vectors, 6-9 quaternions [x, y, z, w], 10 the running max over contacts, 11-15 the
# values carried between the loops of _pair_full.
_S_ROWS = 16

jit_target.configure()  # before anything here is compiled or loaded from the cache

# The kernel's treatment of the bump: t^2 clipped at 0.999 and the exponent floored at -700,
# so where the bump is 0 the kernel has exp(-700); the same value is used here.
_T2_CLIP = 0.999
_EXP_FLOOR = -700.0
_FLOOR_VALUE = math.exp(_EXP_FLOOR)
# The kernel's "no axis" test psi / 2 < eps / 2 as a test on sv = |vector part| = sin(psi / 2).
_SIN_HALF_AXIS_EPS = math.sin(0.5 * AXIS_UNDEFINED_BELOW_RAD)


# Cephes' arctan: x + x^3 P(x^2) / Q(x^2) on [0, 0.66] (peak relative error 2.6e-18), after
# reducing from [0.66, tan(3 pi / 8)] and beyond; Q's leading coefficient is 1.
_ATAN_P = (
    -8.750608600031904122785e-1,
    -1.615753718733365076637e1,
    -7.500855792314704667340e1,
    -1.228866684490136173410e2,
    -6.485021904942025371773e1,
)
_ATAN_Q = (
    2.485846490142306297962e1,
    1.650270098316988542046e2,
    4.328810604912902668951e2,
    4.853903996359136964868e2,
    1.945506571482613964425e2,
)
_MOREBITS = 6.123233995736765886130e-17
_T3P8 = 2.41421356237309504880  # tan(3 pi / 8)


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


# --- branch-free exp, sine, cosine and arctangent for the vectorised loops --------------
# The loops over the evaluation poses have no branch and no call, so that LLVM vectorises
# them (the C library's exp, sin, cos and atan2 are scalar calls it cannot).
# error_model="numpy" drops numba's division-by-zero check (a branch out of the loop; no
# divisor here can be 0); the one fast-math flag, "contract", lets LLVM fuse a * b + c into
# one FMA (one rounding instead of two); NaN, inf and signed zeros keep IEEE semantics.
_PAIR_MATH = {"contract"}


def _f64_bits_typer(typingctx: Any, x: Any) -> Any:
    """The bits of a float64 as an int64 (an inlined LLVM bitcast)."""
    if x != types.float64:
        return None

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


def _bits_f64_typer(typingctx: Any, x: Any) -> Any:
    """The float64 with the bits of an int64 (an inlined LLVM bitcast)."""
    if x != types.int64:
        return None

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


_f64_bits: Any = intrinsic(_f64_bits_typer)
_bits_f64: Any = intrinsic(_bits_f64_typer)


# exp: x = (64 m + j) ln2 / 64 + r, |r| <= ln2 / 128 (Cody and Waite: ln2 / 64 in two
# parts, the first with 35 significant bits, so k ln2_64_hi is exact for |k| < 2^18), then
# exp(x) = 2^m 2^(j / 64) e^r with 2^(j / 64) from a table as hi + lo and e^r - 1 Taylor's
# to r^6 (truncation below 2e-20), and 2^m as two powers of two built from bits, so that
# overflow gives inf and underflow rounds once into the subnormals.
def _exp_constants() -> tuple[float, float, NDArray[np.float64], NDArray[np.float64]]:
    """(ln2/64 hi, lo) and the tables 2^(j/64) = hi[j] + lo[j], j = 0..63."""
    from decimal import Decimal, localcontext
    from fractions import Fraction

    ln2 = Fraction("0.69314718055994530941723212145817656807550013436025525412068000949")
    step = ln2 / 64
    m, e = math.frexp(float(step))
    hi = math.ldexp(math.floor(math.ldexp(m, 35)), e - 35)
    lo = float(step - Fraction(hi))
    t_hi, t_lo = np.empty(64), np.empty(64)
    with localcontext() as ctx:
        ctx.prec = 50
        for k in range(64):
            v = Decimal(2) ** (Decimal(k) / Decimal(64))
            t_hi[k] = float(v)
            t_lo[k] = float(v - Decimal(t_hi[k]))
    return hi, lo, t_hi, t_lo


_LN2_64_HI, _LN2_64_LO, _EXP_T_HI, _EXP_T_LO = _exp_constants()
_INV_LN2_64 = 64.0 / math.log(2.0)
_SHIFTER = 6755399441055744.0  # 1.5 * 2^52: x + _SHIFTER rounds x to an integer
_EXP_C = tuple(1.0 / math.factorial(n) for n in range(2, 7))  # r^2 .. r^6
_EXP_LO, _EXP_HI = -746.0, 710.0  # beyond these exp is 0 (below the least subnormal) or inf


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH)
def exp_(x: float) -> float:
    """exp(x) without branches, within 1 ulp of the C library's (NaN stays NaN)."""
    xc = x if x > _EXP_LO else _EXP_LO
    xc = xc if xc < _EXP_HI else _EXP_HI
    kd = xc * _INV_LN2_64 + _SHIFTER
    k = kd - _SHIFTER
    ki = _f64_bits(kd) - _f64_bits(_SHIFTER)  # k as an integer
    r = (xc - k * _LN2_64_HI) - k * _LN2_64_LO
    c = _EXP_C
    em1 = r + (r * r) * ((((c[4] * r + c[3]) * r + c[2]) * r + c[1]) * r + c[0])  # e^r - 1
    j = ki & 63
    t_hi = _EXP_T_HI[j]
    y = t_hi + (t_hi * em1 + _EXP_T_LO[j])
    m = ki >> 6
    m1 = m >> 1
    m2 = m - m1
    y = (y * _bits_f64((m1 + 1023) << 52)) * _bits_f64((m2 + 1023) << 52)
    return y if x == x else x


# sin and cos: x = k pi/2 + r, |r| <= pi/4, with pi/2 in three parts of 33, 33 and 53 bits
# (k * part exact for |k| < 2^20, so |x| < 1.6e6), then Taylor's series in r to r^15 (sin)
# and r^16 (cos), truncation below 5e-17 absolute, and the quadrant k mod 4.
def _pio2_parts() -> tuple[float, float, float]:
    """pi/2 as hi + mid + lo, hi and mid with 33 significant bits."""
    from fractions import Fraction

    digits = "1.57079632679489661923132169163975144209858469968755291048747229615390820"
    rest = Fraction(digits)
    parts = []
    for bits in (33, 33):
        m, e = math.frexp(float(rest))
        part = math.ldexp(math.floor(math.ldexp(m, bits)), e - bits)
        parts.append(part)
        rest -= Fraction(part)
    parts.append(float(rest))
    return parts[0], parts[1], parts[2]


_PIO2_1, _PIO2_2, _PIO2_3 = _pio2_parts()
_TWO_OVER_PI = 2.0 / math.pi
_SIN_C = tuple((-1.0) ** n / math.factorial(2 * n + 1) for n in range(1, 8))  # r^3 .. r^15
_COS_C = tuple((-1.0) ** n / math.factorial(2 * n) for n in range(2, 9))  # r^4 .. r^16
#: Largest |x| for which :func:`sincos_` reduces exactly.
SINCOS_MAX_ARG = 1.5e6


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH, inline="always")
def sincos_(x: float) -> tuple[float, float]:
    """(sin x, cos x) without branches for |x| <= SINCOS_MAX_ARG, within 2 ulp (or 2e-16
    absolute) of the C library's."""
    kd = x * _TWO_OVER_PI + _SHIFTER
    k = kd - _SHIFTER
    ki = _f64_bits(kd) - _f64_bits(_SHIFTER)
    r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_3
    z = r * r
    s = _SIN_C
    ps = ((((((s[6] * z + s[5]) * z + s[4]) * z + s[3]) * z + s[2]) * z + s[1]) * z) + s[0]
    sn = r + r * z * ps
    c = _COS_C
    pc = ((((((c[6] * z + c[5]) * z + c[4]) * z + c[3]) * z + c[2]) * z + c[1]) * z) + c[0]
    cs = (1.0 - 0.5 * z) + (z * z) * pc
    # quadrant k mod 4: sin = sn, cs, -sn, -cs and cos = cs, -sn, -cs, sn; with one select
    # and exact sign factors, not a chain of comparisons (LLVM would make it a switch,
    # which it does not vectorise)
    odd = (ki & 1) != 0
    sin_x = (cs if odd else sn) * (1.0 - 2.0 * ((ki >> 1) & 1))
    cos_x = (sn if odd else cs) * (1.0 - 2.0 * (((ki + 1) >> 1) & 1))
    return sin_x, cos_x


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH, inline="always")
def _atan_pq(u: float, v: float) -> tuple[float, float]:
    """Cephes' arctangent polynomials made homogeneous: (P, Q) = (v^4 p(u / v), v^5 q(u / v))
    for u = num^2, v = den^2, so that z p(z) / q(z) = u P / Q at z = u / v, no division."""
    v2 = v * v
    v3 = v2 * v
    v4 = v2 * v2
    p, q = _ATAN_P, _ATAN_Q
    pp = (((p[0] * u + p[1] * v) * u + p[2] * v2) * u + p[3] * v3) * u + p[4] * v4
    qq = (((u + q[0] * v) * u + q[1] * v2) * u + q[2] * v3) * u + q[3] * v4
    return pp, qq * u + q[4] * (v4 * v)


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH, inline="always")
def atan_ratio(y: float, x: float) -> tuple[float, float, float]:
    """atan2(y, x) for y, x >= 0, not both 0, as (base, num, den) with the angle
    base + num / den (rad): Cephes' reduction and rational arctan with the polynomials
    evaluated in num^2 and den^2 (homogeneous), so that one division gives the angle and
    several angles can share one division (see :func:`atan2_nn`)."""
    big = y > _T3P8 * x
    mid = y > 0.66 * x
    num = -x if big else (y - x if mid else y)
    den = y if big else (y + x if mid else x)
    base = 0.5 * math.pi if big else (0.25 * math.pi if mid else 0.0)
    more = _MOREBITS if big else (0.5 * _MOREBITS if mid else 0.0)
    # t = num / den, z = t^2: t (1 + z p(z) / q(z)) = num (Q + u P) / (den Q)
    u = num * num
    pp, qq = _atan_pq(u, den * den)
    return base + more, num * (qq + u * pp), den * qq


_T3P8_SQ = _T3P8 * _T3P8
_MID_SQ = 0.66 * 0.66


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH, inline="always")
def acos_ratio(c: float) -> tuple[float, float, float]:
    """acos(c) / 2 = atan2(sqrt(1 - c), sqrt(1 + c)) for c in [-1, 1] as (base, num, den),
    the half angle base + num / den (rad), like :func:`atan_ratio` but with one square root,
    s = sqrt((1 - c)(1 + c)): with y = sqrt(1 - c), x = sqrt(1 + c) each reduction's
    num / den is s / (1 + c), -2c / (2 + 2s) or -s / (1 - c), and its num^2, den^2 are
    polynomials in c and s."""
    a = 1.0 - c  # y^2
    b = 1.0 + c  # x^2
    s = math.sqrt(a * b)  # x y
    big = a > _T3P8_SQ * b
    mid = a > _MID_SQ * b
    nd = -s if big else (-2.0 * c if mid else s)  # num * den
    u = b if big else (2.0 - 2.0 * s if mid else a)  # num^2
    v = a if big else (2.0 + 2.0 * s if mid else b)  # den^2
    base = 0.5 * math.pi if big else (0.25 * math.pi if mid else 0.0)
    more = _MOREBITS if big else (0.5 * _MOREBITS if mid else 0.0)
    pp, qq = _atan_pq(u, v)
    return base + more, nd * (qq + u * pp), v * qq


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH)
def acos_nn(c: float) -> float:
    """arccos(c) for c in [-1, 1] (rad) from :func:`acos_ratio`, within 4 ulp of the C
    library's."""
    base, num, den = acos_ratio(c)
    return 2.0 * (base + num / den)


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH)
def atan2_nn(y: float, x: float) -> float:
    """atan2(y, x) for y, x >= 0 (rad) from :func:`atan_ratio`, within 2 ulp of the C
    library's; 0 where y = 0."""
    base, num, den = atan_ratio(y, x)
    res = base + num / den
    return 0.0 if y == 0.0 else res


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
def _pair_position(P: Array, C: Array, c: int, prm: Array) -> None:
    """P[10] = max(P[10], w1^p g1^p) over the poses for contact c (no moment)."""
    beta, gamma, sigma = prm[_P_BETA], prm[_P_GAMMA], prm[_P_SIGMA]
    inv_g = 1.0 / gamma
    half = 0.5 * beta * inv_g
    inv_s2 = 1.0 / (sigma * sigma)
    cx, cy, cz = C[c, _C_P], C[c, _C_P + 1], C[c, _C_P + 2]
    fx, fy, fz = C[c, _C_F], C[c, _C_F + 1], C[c, _C_F + 2]
    has_f = C[c, _C_WP] > 0.0
    lnwp = C[c, _C_LNWP]
    hb = 0.5 * beta
    px, py, pz, best = P[0], P[1], P[2], P[10]
    for k in range(best.shape[0]):
        g, _ = _bump(
            px[k] - cx, py[k] - cy, pz[k] - cz, fx, fy, fz, hb, inv_g, half, inv_s2, lnwp, has_f
        )
        b = best[k]
        best[k] = g if g > b else b


# Exponents of the three sigmoids of (20) are clipped here so that the product of their
# 1 + e^x stays finite; beyond it a sigmoid is below e^-230 = 1e-100, added to terms of
# order 1e-3 or more.
_SIG_CLIP = 230.0


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH)
def _pair_full(P: Array, C: Array, c: int, prm: Array) -> None:
    """P[10] = max(P[10], g1) over the poses for contact c with a moment: g1 = w1^p g1^p +
    w1^o h^p (h^v + h^psi) of (10), (20). Three loops (rows P[11:16] carry the values
    between them) rather than one: each is short enough for the processor to overlap
    several poses' long dependency chains, and all four exponentials sit in the last (the
    table lookups of exp_ are cheapest together; measured, 15-20 % faster than with one in
    the first loop). The bump's 1 / (1 - t^2) and the two arctangents share one division,
    the three sigmoids another."""
    beta, gamma, sigma = prm[_P_BETA], prm[_P_GAMMA], prm[_P_SIGMA]
    a_p, b_p = prm[_P_AP], prm[_P_BP]
    a_v, b_v, a_psi, b_psi = prm[_P_AV], prm[_P_BV], prm[_P_APSI], prm[_P_BPSI]
    inv_g = 1.0 / gamma
    half = 0.5 * beta * inv_g
    inv_s2 = 1.0 / (sigma * sigma)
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
    n = best.shape[0]
    for k in range(n):  # the bump's pieces, and x of h^p = 1 / (1 + e^x)
        d2, t2, t2c, rho2 = _bump_geometry(
            px[k] - cx, py[k] - cy, pz[k] - cz, fx, fy, fz, hb, inv_g, half
        )
        one_m_t2[k] = 1.0 - t2c
        # rho^2 / sigma^2, or inf where the bump is 0 (the exponent becomes -inf: floor)
        arg_a[k] = rho2 * inv_s2 if (has_f and t2 < _T2_CLIP) else math.inf
        xp = a_p * (math.sqrt(d2) - b_p)
        x_p[k] = xp if xp < _SIG_CLIP else _SIG_CLIP
    for k in range(n):  # the bump's exponent, psi / 2 and theta of q^q (x) conj(q^c)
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
    for k in range(n):  # g1 = w1^p g1^p + w1^o (h^v + h^psi) / (1 + e^x), one division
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


@numba.njit(cache=True)
def _g1_total(nq: int, C: Array, prm: Array, scratch: Array) -> float:
    """G1 of (8): the sum over poses of the max over contacts of g1 (9), (10), (20).

    Contacts outer, poses inner: per contact branch-free loops over the poses (rows of
    ``scratch``) raise each pose's running max; LLVM vectorises them.
    """
    orient = prm[_P_ORIENT] != 0.0
    _fill_pose_rows(nq, scratch, orient)
    for c in range(C.shape[0]):
        if orient and C[c, _C_WO] > 0.0:
            _pair_full(scratch, C, c, prm)
        else:
            _pair_position(scratch, C, c, prm)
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
    z: Array, X: Array, BT: Array, z_init: Array, C: Array, prm: Array, scratch: Array
) -> tuple[float, float, float, float]:
    """(G1, G2, G3, G4) at the free variables z; X and scratch are work arrays."""
    _fill_poses(z, X, BT, scratch)
    nq = BT.shape[1]
    g1 = _g1_total(nq, C, prm, scratch) if C.shape[0] > 0 else 0.0
    g2, g3, g4 = _shape_terms(z, X, scratch, nq, z_init, prm)
    return g1, g2, g3, g4


@numba.njit(cache=True)
def guard_total(nq: int, P: Array, G: Array) -> float:
    """Sum over the guards G (K, 10) and the evaluation poses P[0:6, :nq] of the penalties
    of planner.guards: an avoided pose, w (1 - d^2)^2 inside its ellipsoid (d^2 = |dp|^2 /
    r_p^2 + |dr|^2 / r_o^2 < 1); the reach sphere, w times the distance beyond it (m); the
    floor, w times the depth below it (m)."""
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
        else:
            for k in range(nq):
                below = G[g, _G_A + 2] - P[2, k]
                if below > 0.0:
                    total += w * below
    return total


@numba.njit(cache=True)
def jit_cost(
    z: Array, X: Array, BT: Array, z_init: Array, C: Array, prm: Array, scratch: Array, G: Array
) -> float:
    """L(z) of (7) with BT = B^T (N, N_q), plus the guards G (K, 10) (none: the paper's L);
    X (N, 6) and scratch (16, N_q rounded up to a multiple of 8, row 9 ones) are work
    arrays."""
    g1, g2, g3, g4 = jit_terms(z, X, BT, z_init, C, prm, scratch)
    cost = prm[_P_A1] * g1 + prm[_P_A2] * g2 + prm[_P_A3] * g3 + prm[_P_A4] * g4
    if G.shape[0] > 0:
        cost += guard_total(BT.shape[1], scratch, G)
    return cost


# --- Nelder-Mead (planner.optimizer_jit) ------------------------------------------------


@numba.njit(cache=True)
def _less(a: float, b: float) -> bool:
    """a before b in NumPy's sort order (NaN last)."""
    return a < b or (b != b and a == a)


@numba.njit(cache=True)
def _sort_order(order: NDArray[np.int64], fsim: Array) -> None:
    """Sort the vertex order by value, in place; stable (insertion sort, a few compares
    when one vertex moved, as after every step but a shrink). The vertices themselves
    stay where they are: vertex i in sorted order is sim[order[i]]."""
    for i in range(1, order.shape[0]):
        o = order[i]
        v = fsim[o]
        j = i
        while j > 0 and _less(v, fsim[order[j - 1]]):
            order[j] = order[j - 1]
            j -= 1
        order[j] = o


@numba.njit(cache=True)
def _converged(
    sim: Array, fsim: Array, order: NDArray[np.int64], fatol: float, xatol: float
) -> bool:
    """SciPy's test max|sim[1:] - sim[0]| <= xatol and max|f[0] - f[1:]| <= fatol in
    sorted order, as "every difference is within its tolerance" (a NaN fails it, as it
    fails np.max's): it stops at the first that is not, mostly after a few compares."""
    m, n = sim.shape
    f0 = fsim[order[0]]
    for i in range(1, m):
        if not abs(f0 - fsim[order[i]]) <= fatol:
            return False
    best = sim[order[0]]
    for i in range(1, m):
        row = sim[order[i]]
        for k in range(n):
            if not abs(row[k] - best[k]) <= xatol:
                return False
    return True


@numba.njit(cache=True)
def nelder_mead(
    simplex: Array,
    maxfev: int,
    fatol: float,
    xatol: float,
    X: Array,
    BT: Array,
    z_init: Array,
    C: Array,
    prm: Array,
    scratch: Array,
    G: Array,
) -> tuple[Array, float, int, int, bool]:
    """SciPy's Nelder-Mead on jit_cost(., X, BT, z_init, C, prm, scratch, G); returns
    (x, fun, nfev, nit, converged). See :mod:`planner.optimizer_jit`; it lives here so that
    numba's cache, invalidated per defining file, never pairs it with a stale objective.

    The simplex is kept sorted through an index (``order``) rather than by moving its rows;
    every trial point is computed from the rows in sorted order with SciPy's arithmetic.
    """
    rho, chi, psi, sigma = 1.0, 2.0, 0.5, 0.5
    sim = simplex.copy()
    m, n = sim.shape
    fsim = np.full(m, np.inf)
    order = np.arange(m)
    xbar = np.empty(n)
    xr = np.empty(n)
    xe = np.empty(n)
    xc = np.empty(n)
    nfev = 0
    for k in range(m):
        if nfev >= maxfev:
            break
        nfev += 1
        fsim[k] = jit_cost(sim[k], X, BT, z_init, C, prm, scratch, G)
    _sort_order(order, fsim)
    nit = 1
    converged = False
    while nfev < maxfev:
        if _converged(sim, fsim, order, fatol, xatol):
            converged = True
            break
        xbar[:] = 0.0
        for i in range(n):  # np.add.reduce(sim[:-1], 0): rows in sorted order
            row = sim[order[i]]
            for k in range(n):
                xbar[k] += row[k]
        for k in range(n):
            xbar[k] /= n
        worst = sim[order[m - 1]]
        f_worst = fsim[order[m - 1]]
        f_best = fsim[order[0]]
        f_second = fsim[order[m - 2]]
        for k in range(n):
            xr[k] = (1 + rho) * xbar[k] - rho * worst[k]
        nfev += 1  # nfev < maxfev here
        fxr = jit_cost(xr, X, BT, z_init, C, prm, scratch, G)
        spent = False
        shrink = False
        new_f = f_worst
        if fxr < f_best:
            for k in range(n):
                xe[k] = (1 + rho * chi) * xbar[k] - rho * chi * worst[k]
            if nfev >= maxfev:
                spent = True
            else:
                nfev += 1
                fxe = jit_cost(xe, X, BT, z_init, C, prm, scratch, G)
                if fxe < fxr:
                    worst[:] = xe
                    new_f = fxe
                else:
                    worst[:] = xr
                    new_f = fxr
        elif fxr < f_second:
            worst[:] = xr
            new_f = fxr
        elif fxr < f_worst:
            for k in range(n):
                xc[k] = (1 + psi * rho) * xbar[k] - psi * rho * worst[k]
            if nfev >= maxfev:
                spent = True
            else:
                nfev += 1
                fxc = jit_cost(xc, X, BT, z_init, C, prm, scratch, G)
                if fxc <= fxr:
                    worst[:] = xc
                    new_f = fxc
                else:
                    shrink = True
        else:
            for k in range(n):
                xc[k] = (1 - psi) * xbar[k] + psi * worst[k]
            if nfev >= maxfev:
                spent = True
            else:
                nfev += 1
                fxcc = jit_cost(xc, X, BT, z_init, C, prm, scratch, G)
                if fxcc < f_worst:
                    worst[:] = xc
                    new_f = fxcc
                else:
                    shrink = True
        fsim[order[m - 1]] = new_f
        if shrink:
            best = sim[order[0]]
            for j in range(1, m):
                row = sim[order[j]]
                for k in range(n):
                    row[k] = best[k] + sigma * (row[k] - best[k])
                if nfev >= maxfev:
                    spent = True
                    break
                nfev += 1
                fsim[order[j]] = jit_cost(row, X, BT, z_init, C, prm, scratch, G)
        if not spent:
            nit += 1
        _sort_order(order, fsim)
    fun = fsim[order[0]]  # np.min(fsim): NaN if any is NaN
    for i in range(1, m):
        fi = fsim[order[i]]
        if fi != fi:
            fun = fi
            break
        fun = min(fun, fi)
    return sim[order[0]].copy(), fun, nfev, nit, converged


class JitCost(PathCoordinates):
    """L(z) of (7) over z = X[1:-1].ravel(), compiled; the interface of
    :class:`planner.cost_kernel.CostFunction` (``pack``, ``unpack``, ``poses``, ``terms``,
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
        self.prm = prm
        # pose rows for the pair loops (see _g1_total), padded to a multiple of 8 (whole
        # vectors, no tail); the padding holds the identity quaternion, a valid pose.
        self.scratch = np.zeros((_S_ROWS, -(-p.n_q // 8) * 8))
        self.scratch[9] = 1.0
        self.BT = np.ascontiguousarray(self.B.T)
        self.contacts = list(contacts)
        G = np.zeros((0, _G_COLS)) if guards is None else np.asarray(guards, dtype=float)
        if G.ndim != 2 or G.shape[1] != _G_COLS or not np.isfinite(G).all():
            raise PlannerError(f"guards must be finite (K, {_G_COLS}), got {G.shape}")
        self.G = np.ascontiguousarray(G)
        self.args = (self.X, self.BT, self.z_init, self.C, self.prm, self.scratch, self.G)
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


def build_jit_cost(
    X_init: Array,
    contacts: Sequence[Contact],
    params: MethodParams,
    guards: Array | None = None,
) -> JitCost:
    """The compiled L(X, C) of (7) over the interior control points (see
    :func:`planner.cost_kernel.build_cost`; no ``g1_override``: the baseline's joint-space
    G1 calls a Python IK and stays with the NumPy kernel), plus ``guards`` (K, 10) rows of
    :mod:`planner.guards` (None: none, the paper's cost exactly)."""
    return JitCost(X_init, contacts, params, guards)
