"""Branch-free exp, sine, cosine and arctangents for numba's vectorised loops.

The loops over the evaluation poses of the compiled objective (:mod:`touchpath.method.pairs_jit`)
have no branch and no call, so that LLVM vectorises them; the C library's exp, sin, cos,
atan2 and acos are scalar calls it cannot. These are written with selects and integer bit
casts instead: :func:`exp_` (a table of 2^(j/64) and Taylor's series), :func:`sincos_`
(Cody and Waite's reduction by pi/2), :func:`atan_ratio` and :func:`acos_ratio` (Cephes'
arctangent, returned as base + num / den so that several angles can share one division),
and the scalar :func:`atan2_nn`, :func:`acos_nn` built on them.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic
from numpy.typing import NDArray

from touchpath.method import jit_cache, jit_target

__all__ = [
    "SINCOS_MAX_ARG",
    "acos_nn",
    "acos_ratio",
    "atan2_nn",
    "atan_ratio",
    "exp_",
    "sincos_",
]

jit_target.require_configured()  # configure() ran: the CPU features are chosen
jit_cache.install()  # one cache stamp for all the objective's files (see jit_cache)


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
