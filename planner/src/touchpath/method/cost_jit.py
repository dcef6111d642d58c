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

One evaluation computes the evaluation poses ``B @ X`` as rows (structure of arrays:
positions, rotation vectors and unit quaternions, padded to whole vectors), then, contact by
contact, runs branch-free loops over the poses that compute every pair's g1 = w1^p g1^p +
w1^o h^p (h^v + h^psi) of (10), (20) in full and raise the pose's running max over
contacts (9). With no branch and no call inside (a polynomial ``exp_``, ``sincos_`` and the
Cephes arctangent ``atan_ratio`` written with selects, integer bit casts for 2^k,
``error_model="numpy"``, FMA contraction the only fast-math flag), LLVM vectorises these
loops, with 512-bit vectors where the CPU has them (:mod:`touchpath.method.jit_target`); the C
library's exp, sin, cos, atan2 and acos, scalar calls, are not used there. Divisions, the
slowest vector operation, are shared: the two arctangents of a pair take one, and the sum of
the three sigmoids of (20) another. The kernel's floors are kept: the bump is exp(-700)
where t^2 >= 0.999 or the exponent is below -700.

From _SKIP_MIN_CONTACTS contacts on, pairs that cannot raise the max are skipped
(:func:`_g1_blocks`): per block of 8 poses, an upper bound of each contact's g1 over a
region around the block (kept while later evaluations' poses stay in it) says which
contacts can still raise a pose's running max; only those are computed, in runs of
consecutive blocks. The max over the contacts computed is the max over all, so G1 is the
same to the last bit; :func:`_adapt` turns the skipping off for a while where its
bookkeeping costs more than it saves (contacts that all matter everywhere).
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

from touchpath.method import jit_target
from touchpath.method.contact import Contact
from touchpath.method.cost_kernel import (
    AXIS_UNDEFINED_BELOW_RAD,
    WRENCH_EPS,
    PathCoordinates,
    rotvec_to_quat,
)
from touchpath.method.errors import PlannerError
from touchpath.method.params import MethodParams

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
    "jit_cost_many",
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
# skip the pairs that cannot raise the max (_g1_blocks): 0.0 never, 1.0 where it pays,
# 2.0 always (_SKIP_MODES)
_P_SKIP = 16
_P_INV_G, _P_HALF, _P_INV_S2 = 17, 18, 19  # 1 / gamma_p, beta_p / (2 gamma_p), 1 / sigma_p^2
_P_LEN = 20
_SKIP_MODES = ("never", "auto", "always")

# Columns of the guard array G (K, 10): penalties of ours outside the paper's cost
# (touchpath.method.guards), zero where the path keeps clear of them.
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
_BLOCK = 8  # poses per block of the bounds (one 512-bit vector); N_q is padded to blocks

# Rows of the contacts' table CT, the first rows of the work array bnd (JitCost): the
# columns of C transposed (padded to whole vectors), so that the bounds of one block are a
# loop over contacts.
_T_ROWS = _C_COLS
# Below this many contacts every pair is computed (measured: the bounds cost more than they
# save).
_SKIP_MIN_CONTACTS = 8
# The bounds' allowance for rounding: box, ball and half-angle widened by an absolute
# margin (m, rad) far above the rounding of the pair loops, then the bound raised by a
# relative slack.
_B_MARGIN = 1e-9
_B_MARGIN_REL = 1e-14
_B_SLACK = 1e-9
# Columns of the regions REG (blocks, _R_COLS): where a block's bounds hold (_refresh).
# Also the contact of the largest bound (_R_SEED) and the least running max (_R_LOW).
_R_CX, _R_H, _R_R2, _R_Q, _R_COS, _R_SIN, _R_SEED, _R_LOW = 0, 3, 6, 7, 11, 12, 13, 14
_R_COLS = 15
# How far a block's region reaches beyond its poses when it is made (m; rad of half-angle):
# later evaluations whose poses stay inside reuse its bounds and their order.
_REG_DP = 0.005
_REG_DR = 0.005
# The last row of bnd: whether skipping pays (_adapt): the average ratio of its estimated
# cost to every pair's, evaluations left without skipping, and how many the last pause was.
_A_RATIO, _A_HOLD, _A_WAIT = 0, 1, 2
# Costs measured on the 2-core machine, in pair loops of one contact over one block (about
# 75 ns with a moment): another call of the pair loops, a block's region test, testing one
# contact on one block, a region made (plus per contact, its bound); a pair loop without a
# moment costs _COST_POSITION.
_COST_CALL, _COST_INSIDE, _COST_SCAN, _COST_REGION, _COST_BOUND = 0.9, 0.7, 0.03, 2.0, 0.35
_COST_POSITION = 0.25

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


# Exponents of the three sigmoids of (20) are clipped here so that the product of their
# 1 + e^x stays finite; beyond it a sigmoid is below e^-230 = 1e-100, added to terms of
# order 1e-3 or more.
_SIG_CLIP = 230.0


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


# --- skipping pairs that cannot raise the max (9) ----------------------------------------
# G1^q = max_i g1(x^q, c_i) is exact whatever the order of the contacts, and a pair whose g1
# is at most the pose's running max leaves it unchanged. So per block of _BLOCK poses an
# upper bound of each contact's g1 is kept (_refresh, vectorised over the contacts): over a
# region a little larger than the block (its bounding box and ball and the largest turn
# from its middle pose), reused while later evaluations' poses stay in it (_inside). Each
# block's contact of the largest bound is evaluated first; then, contact by contact, only
# on the runs of blocks where its bound exceeds the least running max of the block's
# poses. The max, and so G1, is the one every pair would give, bit for bit.


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH)
def _block_shape(P: Array, k0: int, k1: int, orient: bool) -> tuple[float, ...]:
    """The poses k0..k1-1 (rows of P) as (centre x, y, z, half-widths x, y, z of their
    bounding box, radius of the ball about its centre (m), quaternion [x, y, z, w] of the
    middle pose, largest half-angle from it to a pose (rad), 1.0 if all are finite else
    0.0), the widths widened by _B_MARGIN and _B_MARGIN_REL for rounding."""
    xlo, xhi, fx = _span(P[0], k0, k1)
    ylo, yhi, fy = _span(P[1], k0, k1)
    zlo, zhi, fz = _span(P[2], k0, k1)
    finite = fx and fy and fz
    big = max(abs(xlo), abs(xhi), abs(ylo), abs(yhi), abs(zlo), abs(zhi))
    margin = _B_MARGIN + _B_MARGIN_REL * big
    cx, cy, cz = 0.5 * (xlo + xhi), 0.5 * (ylo + yhi), 0.5 * (zlo + zhi)
    r2 = 0.0
    for k in range(k0, k1):
        dx, dy, dz = P[0, k] - cx, P[1, k] - cy, P[2, k] - cz
        r2 = max(r2, dx * dx + dy * dy + dz * dz)
    m = (k0 + k1 - 1) // 2
    ax, ay, az, aw = P[6, m], P[7, m], P[8, m], P[9, m]
    hr = 0.0
    if orient:
        # the largest atan2(|vec|, |w|) of q_k (x) conj(q_m), compared by cross products
        ys, xs = 0.0, 1.0
        for k in range(k0, k1):
            qx, qy, qz, qw = P[6, k], P[7, k], P[8, k], P[9, k]
            finite = finite and abs(qx) + abs(qy) + abs(qz) + abs(qw) < math.inf
            vx = -qw * ax + aw * qx - qy * az + qz * ay
            vy = -qw * ay + aw * qy - qz * ax + qx * az
            vz = -qw * az + aw * qz - qx * ay + qy * ax
            w = abs(qw * aw + qx * ax + qy * ay + qz * az)
            sv = math.sqrt(vx * vx + vy * vy + vz * vz)
            if sv * xs > ys * w:
                ys, xs = sv, w
        hr = atan2_nn(ys, xs) + _B_MARGIN
    return (
        cx, cy, cz, 0.5 * (xhi - xlo) + margin, 0.5 * (yhi - ylo) + margin,
        0.5 * (zhi - zlo) + margin, math.sqrt(r2) + margin, ax, ay, az, aw, hr,
        1.0 if finite else 0.0,
    )  # fmt: skip


@numba.njit(cache=True, inline="always")
def _span(row: Array, k0: int, k1: int) -> tuple[float, float, bool]:
    """(min, max, all finite) of row[k0:k1]."""
    lo = row[k0]
    hi = lo
    finite = True
    for k in range(k0, k1):
        v = row[k]
        finite = finite and abs(v) < math.inf
        lo = v if v < lo else lo
        hi = v if v > hi else hi
    return lo, hi, finite


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH, inline="always")
def _bound_geometry(
    dx: float,
    dy: float,
    dz: float,
    fx: float,
    fy: float,
    fz: float,
    hx: float,
    hy: float,
    hz: float,
    radius: float,
    hb: float,
    inv_g: float,
    half: float,
) -> tuple[float, float]:
    """(t^2, rho^2) of the plateau bump at their least over a block, for the offset d of
    the block's centre from the contact: s = d . f_hat ranges over s +- sum |f_i| h_i on
    the box, t over the distance of that range from [-beta_p, 0], and rho, the distance
    from the force's line (1-Lipschitz), is at least rho(centre) - radius."""
    s = dx * fx + dy * fy + dz * fz
    sw = abs(fx) * hx + abs(fy) * hy + abs(fz) * hz
    u = (s - sw) + hb  # |s + beta_p / 2| at its least over [s - sw, s + sw]
    u2 = -((s + sw) + hb)
    u = u if u > u2 else u2
    u = u if u > 0.0 else 0.0
    t = u * inv_g - half
    t = t if t > 0.0 else 0.0
    rho2 = (dx * dx + dy * dy + dz * dz) - s * s
    rho = math.sqrt(rho2 if rho2 > 0.0 else 0.0) - radius
    rho = rho if rho > 0.0 else 0.0
    return t * t, rho * rho


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH)
def _block_bounds(
    ub: Array, CT: Array, n: int, shape: tuple[float, ...], prm: Array, orient: bool
) -> None:
    """ub[c] >= g1 of contact c < n (column c of CT) at every pose of the block ``shape``
    (_block_shape), as _pair_full / _pair_position compute it: the position term at the
    least t and rho over the block (exactly the floor where the bump is 0 on all of it),
    h^p at the least distance, h^psi at the least angle (the rotation angle is a metric:
    psi >= psi(middle pose) - 2 h_r), h^v at the largest theta; raised by _B_SLACK for
    rounding."""
    cx, cy, cz, hx, hy, hz, radius, ax, ay, az, aw, hr, _ = shape
    beta = prm[_P_BETA]
    inv_g, half, inv_s2 = prm[_P_INV_G], prm[_P_HALF], prm[_P_INV_S2]
    hb = 0.5 * beta
    pcx, pcy, pcz = CT[_C_P], CT[_C_P + 1], CT[_C_P + 2]
    fxa, fya, fza = CT[_C_F], CT[_C_F + 1], CT[_C_F + 2]
    wpa, lnwpa = CT[_C_WP], CT[_C_LNWP]
    up = 1.0 + _B_SLACK
    if not orient:
        for c in range(n):
            dx, dy, dz = cx - pcx[c], cy - pcy[c], cz - pcz[c]
            fx, fy, fz = fxa[c], fya[c], fza[c]
            t2, rm2 = _bound_geometry(dx, dy, dz, fx, fy, fz, hx, hy, hz, radius, hb, inv_g, half)
            arg = lnwpa[c] - 1.0 / (1.0 - min(t2, _T2_CLIP)) - rm2 * inv_s2
            e = exp_(arg)
            e = e if e > _FLOOR_VALUE else _FLOOR_VALUE
            ub[c] = e * up if (wpa[c] > 0.0 and t2 < _T2_CLIP) else _FLOOR_VALUE
        return
    a_p, b_p = prm[_P_AP], prm[_P_BP]
    a_v, b_v, a_psi, b_psi = prm[_P_AV], prm[_P_BV], prm[_P_APSI], prm[_P_BPSI]
    tan_h = math.tan(hr) if hr < 1.5 else math.inf
    bxa, bya, bza, bwa = CT[_C_Q], CT[_C_Q + 1], CT[_C_Q + 2], CT[_C_Q + 3]
    vcxa, vcya, vcza = CT[_C_V], CT[_C_V + 1], CT[_C_V + 2]
    woa = CT[_C_WO]
    for c in range(n):
        dx, dy, dz = cx - pcx[c], cy - pcy[c], cz - pcz[c]
        fx, fy, fz = fxa[c], fya[c], fza[c]
        t2, rm2 = _bound_geometry(dx, dy, dz, fx, fy, fz, hx, hy, hz, radius, hb, inv_g, half)
        ex = abs(dx) - hx
        ey = abs(dy) - hy
        ez = abs(dz) - hz
        ex = ex if ex > 0.0 else 0.0
        ey = ey if ey > 0.0 else 0.0
        ez = ez if ez > 0.0 else 0.0
        dmin = math.sqrt(ex * ex + ey * ey + ez * ez)  # from the box to the contact
        bx, by, bz, bw = bxa[c], bya[c], bza[c], bwa[c]
        vx = aw * bx + bw * ax + ay * bz - az * by
        vy = aw * by + bw * ay + az * bx - ax * bz
        vz = aw * bz + bw * az + ax * by - ay * bx
        w = aw * bw - ax * bx - ay * by - az * bz
        sv = math.sqrt(vx * vx + vy * vy + vz * vz)
        base_h, num_h, den_h = atan_ratio(sv, abs(w))
        a = 1.0 - min(t2, _T2_CLIP)
        inv = 1.0 / (a * den_h)
        arg = (lnwpa[c] - den_h * inv) - rm2 * inv_s2
        half0 = base_h + num_h * a * inv  # psi / 2 at the middle pose
        hm = half0 - hr  # least psi / 2 over the block
        # theta: a pose's turn from the middle pose, at most h_r, moves the axis of
        # q (x) conj(q^c) by at most dev = asin(tan h_r / sin(psi_m / 2)) and keeps the sign
        # of w where h_r + psi_m / 2 < pi / 2, so theta <= theta(middle pose) + dev; else
        # (and where psi may be too small for an axis) theta <= pi
        dot = vx * vcxa[c] + vy * vcya[c] + vz * vcza[c]
        c0 = dot / math.copysign(sv + 1e-300, w)
        c0 = c0 if c0 > -1.0 else -1.0
        c0 = c0 if c0 < 1.0 else 1.0
        r = tan_h * math.sqrt(sv * sv + w * w) / (sv + 1e-300)
        ok = hm > 1e-6 and hr + half0 < 0.5 * math.pi - 1e-6 and r < 1.0
        r = r if r < 1.0 else 1.0
        cd = math.sqrt(1.0 - r * r)  # cos dev
        cm = c0 * cd - math.sqrt(1.0 - c0 * c0) * r  # cos(theta_m + dev)
        cm = cm if (ok and c0 > -cd) else -1.0
        cm = cm if cm > -1.0 else -1.0
        base_t, num_t, den_t = acos_ratio(cm)
        xv = -a_v * (2.0 * (base_t + num_t / den_t) + 1e-6 - b_v)
        hm = hm if hm > 0.0 else 0.0
        xs = a_psi * (2.0 * hm - b_psi)
        xp = a_p * (dmin - b_p)
        e = exp_(arg)
        ev = exp_(xv if xv < _SIG_CLIP else _SIG_CLIP)
        es = exp_(xs if xs < _SIG_CLIP else _SIG_CLIP)
        ep = exp_(xp if xp < _SIG_CLIP else _SIG_CLIP)
        e = e if e > _FLOOR_VALUE else _FLOOR_VALUE
        gp = e * up if (wpa[c] > 0.0 and t2 < _T2_CLIP) else _FLOOR_VALUE
        go = woa[c] * (2.0 + ev + es) / ((1.0 + ep) * (1.0 + ev) * (1.0 + es))
        ub[c] = gp + go * up


@numba.njit(cache=True, inline="always")
def _pair(P: Array, C: Array, c: int, prm: Array, k0: int, k1: int, orient: bool) -> None:
    """Raise the running max P[10, k0:k1] by contact c's g1."""
    if orient and C[c, _C_WO] > 0.0:
        _pair_full(P, C, c, prm, k0, k1)
    else:
        _pair_position(P, C, c, prm, k0, k1)


@numba.njit(cache=True)
def _least(row: Array, k0: int, k1: int) -> float:
    """min(row[k0:k1])."""
    m = row[k0]
    for k in range(k0 + 1, k1):
        v = row[k]
        m = v if v < m else m
    return m


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH)
def _inside(P: Array, k0: int, k1: int, reg: Array) -> bool:
    """Whether the poses k0..k1-1 all lie in the block's region reg (_refresh): in its box
    and ball, and turned from its quaternion by at most its half-angle (compared as
    |vec| cos <= |w| sin); False for a NaN."""
    inside = True
    cx, cy, cz = reg[_R_CX], reg[_R_CX + 1], reg[_R_CX + 2]
    ax, ay, az, aw = reg[_R_Q], reg[_R_Q + 1], reg[_R_Q + 2], reg[_R_Q + 3]
    r2, cos_l, sin_l = reg[_R_R2], reg[_R_COS], reg[_R_SIN]
    for k in range(k0, k1):
        dx, dy, dz = P[0, k] - cx, P[1, k] - cy, P[2, k] - cz
        inside = inside and abs(dx) <= reg[_R_H] and abs(dy) <= reg[_R_H + 1]
        inside = inside and abs(dz) <= reg[_R_H + 2] and dx * dx + dy * dy + dz * dz <= r2
        qx, qy, qz, qw = P[6, k], P[7, k], P[8, k], P[9, k]
        vx = -qw * ax + aw * qx - qy * az + qz * ay
        vy = -qw * ay + aw * qy - qz * ax + qx * az
        vz = -qw * az + aw * qz - qx * ay + qy * ax
        w = abs(qw * aw + qx * ax + qy * ay + qz * az)
        inside = inside and math.sqrt(vx * vx + vy * vy + vz * vz) * cos_l <= w * sin_l
    return inside


@numba.njit(cache=True)
def _refresh(
    P: Array, k0: int, k1: int, b: int, REG: Array, UB: Array, CT: Array, prm: Array,
    orient: bool, n: int,
) -> None:  # fmt: skip
    """Block b's region from its poses k0..k1-1 (their box, ball and largest half-angle
    widened by _REG_DP, _REG_DR, so that nearby evaluations reuse it), its contacts'
    bounds over the region UB[b] and the contact of the largest, REG[b, _R_SEED]; where a
    pose or a bound is not finite, the region is empty and every bound inf."""
    shape = _block_shape(P, k0, k1, orient)
    reg = REG[b]
    ub = UB[b]
    reg[_R_SEED] = 0.0
    if shape[12] == 0.0:
        reg[_R_R2] = -1.0  # no pose is inside
        ub[:] = math.inf
        return
    cx, cy, cz, hx, hy, hz, radius, ax, ay, az, aw, hr, _ = shape
    hx, hy, hz, radius = hx + _REG_DP, hy + _REG_DP, hz + _REG_DP, radius + _REG_DP
    hr = min(hr + _REG_DR, 0.5 * math.pi) if orient else 0.5 * math.pi
    reg[_R_CX], reg[_R_CX + 1], reg[_R_CX + 2] = cx, cy, cz
    reg[_R_H], reg[_R_H + 1], reg[_R_H + 2] = hx, hy, hz
    reg[_R_Q], reg[_R_Q + 1], reg[_R_Q + 2], reg[_R_Q + 3] = ax, ay, az, aw
    reg[_R_R2] = radius * radius
    reg[_R_COS], reg[_R_SIN] = math.cos(hr), math.sin(hr)
    m = _B_MARGIN  # the test in _inside is rounded: the bounds hold on a slightly larger region
    region = (cx, cy, cz, hx + m, hy + m, hz + m, radius + m, ax, ay, az, aw, hr + m, 1.0)
    _block_bounds(ub, CT, -(-n // 8) * 8, region, prm, orient)
    seed = 0
    top = ub[0]
    for c in range(n):
        if not abs(ub[c]) < math.inf:  # cannot happen with finite contacts; never trusted
            reg[_R_R2] = -1.0
            ub[:] = math.inf
            return
        if ub[c] > top:
            top = ub[c]
            seed = c
    reg[_R_SEED] = seed


@numba.njit(cache=True)
def _g1_blocks(
    nq: int, C: Array, prm: Array, P: Array, CT: Array, REG: Array, UB: Array, orient: bool
) -> tuple[int, int, int]:
    """The running max over contacts P[10, :nq] of (9), skipping the pairs of a contact
    and a block of poses whose bound cannot raise it (see the section comment above):
    first each block's contact of the largest bound, then contact by contact, over runs of
    consecutive blocks where its bound exceeds the least running max of the block. Returns
    (pair blocks computed, calls of the pair loops, regions made) for _g1_total."""
    n = C.shape[0]
    nb = -(-nq // _BLOCK)
    best = P[10]
    made = 0
    for b in range(nb):
        k0 = b * _BLOCK
        k1 = min(k0 + _BLOCK, nq)
        if not _inside(P, k0, k1, REG[b]):
            _refresh(P, k0, k1, b, REG, UB, CT, prm, orient, n)
            made += 1
    seeds = REG[:, _R_SEED]
    work = 0
    calls = 0
    b = 0
    while b < nb:  # each block's seed, in runs of blocks that share it
        e = b + 1
        while e < nb and seeds[e] == seeds[b]:
            e += 1
        _pair(P, C, int(seeds[b]), prm, b * _BLOCK, e * _BLOCK, orient)
        work += e - b
        calls += 1
        b = e
    low = REG[:, _R_LOW]
    for b in range(nb):
        low[b] = _least(best, b * _BLOCK, min(b * _BLOCK + _BLOCK, nq))
    for c in range(n):
        b = 0
        while b < nb:
            if not _needed(UB, seeds, low, b, c):
                b += 1
                continue
            # a run of needed blocks, through c's own seed blocks and single blocks that
            # are not needed (computing them again costs less than another call)
            e = b + 1
            last = e
            while e < nb:
                if _needed(UB, seeds, low, e, c):
                    e += 1
                    last = e
                elif seeds[e] == c or (e + 1 < nb and _needed(UB, seeds, low, e + 1, c)):
                    e += 1
                else:
                    break
            _pair(P, C, c, prm, b * _BLOCK, last * _BLOCK, orient)
            work += last - b
            calls += 1
            for j in range(b, last):
                low[j] = _least(best, j * _BLOCK, min(j * _BLOCK + _BLOCK, nq))
            b = last
    return work, calls, made


@numba.njit(cache=True, inline="always")
def _needed(UB: Array, seeds: Array, low: Array, b: int, c: int) -> bool:
    """Whether contact c can raise the running max on block b (and is not its seed)."""
    return seeds[b] != c and UB[b, c] > low[b]


@numba.njit(cache=True)
def _skipping(mode: float, state: Array) -> bool:
    """Whether this evaluation skips pairs: always (mode 2), never (0), or (1) unless
    _adapt has paused it (then one evaluation of the pause passes)."""
    if mode == 2.0 or (mode == 1.0 and state[_A_HOLD] <= 0.0):
        return True
    state[_A_HOLD] -= 1.0
    return False


@numba.njit(cache=True)
def _g1_skip(nq: int, C: Array, prm: Array, P: Array, bnd: Array, orient: bool) -> None:
    """_g1_blocks on the views of bnd (see JitCost), then (mode 1) _adapt."""
    nb = P.shape[1] // _BLOCK
    CT = bnd[:_T_ROWS]
    UB = bnd[_T_ROWS : _T_ROWS + nb]
    REG = bnd[_T_ROWS + nb : _T_ROWS + 2 * nb]
    work, calls, made = _g1_blocks(nq, C, prm, P, CT, REG, UB, orient)
    if prm[_P_SKIP] == 1.0:
        _adapt(bnd[bnd.shape[0] - 1], work, calls, made, C.shape[0], nb, orient)


@numba.njit(cache=True)
def _adapt(state: Array, work: int, calls: int, made: int, n: int, nb: int, orient: bool) -> None:
    """After an evaluation with skipping: its cost against computing every pair, both
    estimated in pair loops over one block (_COST_*), averaged over evaluations; where
    skipping costs more, every pair is computed for the next _A_HOLD evaluations (16,
    doubling up to 512 while it keeps costing more)."""
    unit = 1.0 if orient else _COST_POSITION
    skip = work + (calls * _COST_CALL + nb * _COST_INSIDE + n * nb * _COST_SCAN) / unit
    skip += made * (_COST_REGION + _COST_BOUND * n) / unit
    ratio = skip / (n * nb + n * _COST_CALL / unit)
    state[_A_RATIO] = 0.75 * state[_A_RATIO] + 0.25 * ratio
    if state[_A_RATIO] > 1.0:
        state[_A_WAIT] = min(2.0 * state[_A_WAIT], 512.0) if state[_A_WAIT] > 0.0 else 16.0
        state[_A_HOLD] = state[_A_WAIT]
        state[_A_RATIO] = 1.0
    elif state[_A_RATIO] < 0.8:
        state[_A_WAIT] = 0.0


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


# --- Nelder-Mead (touchpath.method.optimizer_jit) ------------------------------------------------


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
    bnd: Array,
    G: Array,
) -> tuple[Array, float, int, int, bool]:
    """SciPy's Nelder-Mead on jit_cost(., X, BT, z_init, C, prm, scratch, bnd, G); returns
    (x, fun, nfev, nit, converged). See :mod:`touchpath.method.optimizer_jit`; it lives here so that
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
        fsim[k] = jit_cost(sim[k], X, BT, z_init, C, prm, scratch, bnd, G)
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
        fxr = jit_cost(xr, X, BT, z_init, C, prm, scratch, bnd, G)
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
                fxe = jit_cost(xe, X, BT, z_init, C, prm, scratch, bnd, G)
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
                fxc = jit_cost(xc, X, BT, z_init, C, prm, scratch, bnd, G)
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
                fxcc = jit_cost(xc, X, BT, z_init, C, prm, scratch, bnd, G)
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
                fsim[order[j]] = jit_cost(row, X, BT, z_init, C, prm, scratch, bnd, G)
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
        G = np.zeros((0, _G_COLS)) if guards is None else np.asarray(guards, dtype=float)
        if G.ndim != 2 or G.shape[1] != _G_COLS or not np.isfinite(G).all():
            raise PlannerError(f"guards must be finite (K, {_G_COLS}), got {G.shape}")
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
