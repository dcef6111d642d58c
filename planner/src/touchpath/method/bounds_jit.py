"""Upper bounds of each contact's g1 over a block of poses, for skipping pairs (9).

:func:`_block_shape` measures a block of poses (box, ball, largest turn from its middle
pose); :func:`_block_bounds` bounds every contact's g1, as the pair loops of
:mod:`touchpath.method.pairs_jit` compute it, over such a region, vectorised over the
contacts (see :mod:`touchpath.method.skip_jit`, which uses them).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from touchpath.method import jit_cache, jit_target
from touchpath.method.fastmath import _PAIR_MATH, acos_ratio, atan2_nn, atan_ratio, exp_
from touchpath.method.jit_layout import (
    _C_F,
    _C_LNWP,
    _C_P,
    _C_Q,
    _C_V,
    _C_WO,
    _C_WP,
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
    _T2_CLIP,
)

Array = NDArray[np.float64]

__all__: list[str] = []

# The bounds' allowance for rounding: box, ball and half-angle widened by an absolute
# margin (m, rad) far above the rounding of the pair loops, then the bound raised by a
# relative slack.
_B_MARGIN = 1e-9
_B_MARGIN_REL = 1e-14
_B_SLACK = 1e-9

jit_target.require_configured()  # configure() ran: the CPU features are chosen
jit_cache.install()  # one cache stamp for all the objective's files (see jit_cache)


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


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH, inline="always")
def _box_distance(dx: float, dy: float, dz: float, hx: float, hy: float, hz: float) -> float:
    """The distance from a box (centre offset d from the contact, half-widths h) to the
    contact."""
    ex = abs(dx) - hx
    ey = abs(dy) - hy
    ez = abs(dz) - hz
    ex = ex if ex > 0.0 else 0.0
    ey = ey if ey > 0.0 else 0.0
    ez = ez if ez > 0.0 else 0.0
    return math.sqrt(ex * ex + ey * ey + ez * ez)


@numba.njit(cache=True, error_model="numpy", fastmath=_PAIR_MATH, inline="always")
def _cos_theta_bound(
    vx: float,
    vy: float,
    vz: float,
    w: float,
    sv: float,
    vcx: float,
    vcy: float,
    vcz: float,
    tan_h: float,
    hm: float,
    hr: float,
    half0: float,
) -> float:
    """A lower bound of cos theta over a block, from q (x) conj(q^c) = (v, w) at its middle
    pose (sv = |v|, psi_m / 2 = half0, hm = half0 - h_r) and the contact's unit moment v^c.

    A pose's turn from the middle pose, at most h_r, moves the axis of q (x) conj(q^c) by
    at most dev = asin(tan h_r / sin(psi_m / 2)) and keeps the sign of w where
    h_r + psi_m / 2 < pi / 2, so theta <= theta(middle pose) + dev; else (and where psi may
    be too small for an axis) theta <= pi."""
    dot = vx * vcx + vy * vcy + vz * vcz
    c0 = dot / math.copysign(sv + 1e-300, w)
    c0 = c0 if c0 > -1.0 else -1.0
    c0 = c0 if c0 < 1.0 else 1.0
    r = tan_h * math.sqrt(sv * sv + w * w) / (sv + 1e-300)
    ok = hm > 1e-6 and hr + half0 < 0.5 * math.pi - 1e-6 and r < 1.0
    r = r if r < 1.0 else 1.0
    cd = math.sqrt(1.0 - r * r)  # cos dev
    cm = c0 * cd - math.sqrt(1.0 - c0 * c0) * r  # cos(theta_m + dev)
    cm = cm if (ok and c0 > -cd) else -1.0
    return cm if cm > -1.0 else -1.0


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
        dmin = _box_distance(dx, dy, dz, hx, hy, hz)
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
        cm = _cos_theta_bound(vx, vy, vz, w, sv, vcxa[c], vcya[c], vcza[c], tan_h, hm, hr, half0)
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
