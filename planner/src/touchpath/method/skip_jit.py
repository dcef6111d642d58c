"""Skipping the pairs of a contact and a block of poses that cannot raise the max (9).

From _SKIP_MIN_CONTACTS contacts on, pairs that cannot raise the max are skipped
(:func:`_g1_blocks`): per block of 8 poses, an upper bound of each contact's g1 over a
region around the block (:mod:`touchpath.method.bounds_jit`; kept while later evaluations'
poses stay in it) says which contacts can still raise a pose's running max; only those are
computed, in runs of consecutive blocks. The max over the contacts computed is the max over
all, so G1 is the same to the last bit; :func:`_adapt` turns the skipping off for a while
where its bookkeeping costs more than it saves (contacts that all matter everywhere).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from touchpath.method import jit_cache, jit_target
from touchpath.method.bounds_jit import _B_MARGIN, _block_bounds, _block_shape
from touchpath.method.fastmath import _PAIR_MATH
from touchpath.method.jit_layout import (
    _A_HOLD,
    _A_RATIO,
    _A_WAIT,
    _BLOCK,
    _C_WO,
    _P_SKIP,
    _R_COS,
    _R_CX,
    _R_H,
    _R_LOW,
    _R_Q,
    _R_R2,
    _R_SEED,
    _R_SIN,
    _T_ROWS,
)
from touchpath.method.pairs_jit import _pair_full, _pair_position

Array = NDArray[np.float64]

__all__: list[str] = []

# Below this many contacts every pair is computed (measured: the bounds cost more than they
# save).
_SKIP_MIN_CONTACTS = 8
# How far a block's region reaches beyond its poses when it is made (m; rad of half-angle):
# later evaluations whose poses stay inside reuse its bounds and their order.
_REG_DP = 0.005
_REG_DR = 0.005
# Costs measured on the 2-core machine, in pair loops of one contact over one block (about
# 75 ns with a moment): another call of the pair loops, a block's region test, testing one
# contact on one block, a region made (plus per contact, its bound); a pair loop without a
# moment costs _COST_POSITION.
_COST_CALL, _COST_INSIDE, _COST_SCAN, _COST_REGION, _COST_BOUND = 0.9, 0.7, 0.03, 2.0, 0.35
_COST_POSITION = 0.25

jit_target.require_configured()  # configure() ran: the CPU features are chosen
jit_cache.install()  # one cache stamp for all the objective's files (see jit_cache)

# --- skipping pairs that cannot raise the max (9) ----------------------------------------
# G1^q = max_i g1(x^q, c_i) is exact whatever the order of the contacts, and a pair whose g1
# is at most the pose's running max leaves it unchanged. So per block of _BLOCK poses an
# upper bound of each contact's g1 is kept (_refresh, vectorised over the contacts): over a
# region a little larger than the block (its bounding box and ball and the largest turn
# from its middle pose), reused while later evaluations' poses stay in it (_inside). Each
# block's contact of the largest bound is evaluated first; then, contact by contact, only
# on the runs of blocks where its bound exceeds the least running max of the block's
# poses. The max, and so G1, is the one every pair would give, bit for bit.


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
