"""The layout of the arrays the compiled objective takes, and the kernel's floors.

Column and row indices shared by the numba functions of :mod:`touchpath.method.pairs_jit`,
:mod:`touchpath.method.skip_jit`, :mod:`touchpath.method.objective_jit` and the arrays
:class:`touchpath.method.cost_jit.JitCost` builds; the guard rows' kinds for
:mod:`touchpath.method.guards`.
"""

from __future__ import annotations

import math

from touchpath.method.cost_kernel import AXIS_UNDEFINED_BELOW_RAD

__all__ = [
    "GUARD_AVOID",
    "GUARD_CORRIDOR",
    "GUARD_FLOOR",
    "GUARD_KINDS",
    "GUARD_LOCAL_FLOOR",
    "GUARD_REACH",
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
_G_KIND = 0  # one of GUARD_KINDS
# avoid: pose [x, y, z, rx, ry, rz]; reach: centre [x, y, z], radius; floor: z at 3;
# local floor: centre [x, y, z], radius, z; corridor: centre [x, y, z], unit axis [x, y, z],
# then its reach (col 7) and half-width (col 8)
_G_A = 1
_G_RP = 7  # avoid: radius in position, m
_G_RO = 8  # avoid: radius in rotation vector, rad
_G_REACH, _G_HALF = _G_RP, _G_RO  # corridor: reach and half-width, m
_G_W = 9  # weight
_G_COLS = 10
GUARD_AVOID, GUARD_REACH, GUARD_FLOOR, GUARD_LOCAL_FLOOR, GUARD_CORRIDOR = 0.0, 1.0, 2.0, 3.0, 4.0
GUARD_KINDS = (GUARD_AVOID, GUARD_REACH, GUARD_FLOOR, GUARD_LOCAL_FLOOR, GUARD_CORRIDOR)

# Rows of the work array ``scratch`` (_S_ROWS, N_q padded): 0-2 positions, 3-5 rotation
# vectors, 6-9 quaternions [x, y, z, w], 10 the running max over contacts, 11-15 the
# values carried between the loops of _pair_full.
_S_ROWS = 16
_BLOCK = 8  # poses per block of the bounds (one 512-bit vector); N_q is padded to blocks

# Rows of the contacts' table CT, the first rows of the work array bnd (JitCost): the
# columns of C transposed (padded to whole vectors), so that the bounds of one block are a
# loop over contacts.
_T_ROWS = _C_COLS
# Columns of the regions REG (blocks, _R_COLS): where a block's bounds hold (_refresh).
# Also the contact of the largest bound (_R_SEED) and the least running max (_R_LOW).
_R_CX, _R_H, _R_R2, _R_Q, _R_COS, _R_SIN, _R_SEED, _R_LOW = 0, 3, 6, 7, 11, 12, 13, 14
_R_COLS = 15
# The last row of bnd: whether skipping pays (_adapt): the average ratio of its estimated
# cost to every pair's, evaluations left without skipping, and how many the last pause was.
_A_RATIO, _A_HOLD, _A_WAIT = 0, 1, 2

# The kernel's treatment of the bump: t^2 clipped at 0.999 and the exponent floored at -700,
# so where the bump is 0 the kernel has exp(-700); the same value is used here.
_T2_CLIP = 0.999
_EXP_FLOOR = -700.0
_FLOOR_VALUE = math.exp(_EXP_FLOOR)
# The kernel's "no axis" test psi / 2 < eps / 2 as a test on sv = |vector part| = sin(psi / 2).
_SIN_HALF_AXIS_EPS = math.sin(0.5 * AXIS_UNDEFINED_BELOW_RAD)
# Exponents of the three sigmoids of (20) are clipped here so that the product of their
# 1 + e^x stays finite; beyond it a sigmoid is below e^-230 = 1e-100, added to terms of
# order 1e-3 or more.
_SIG_CLIP = 230.0
