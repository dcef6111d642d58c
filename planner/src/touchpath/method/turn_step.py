"""Turn steps no larger than a contact asks for (docs/method.md section 17) [ours].

The orientation term h^psi (17) asks each contact for a turn past its attitude of a little
more than b_psi; once a pose has turned by turn_limit_rad past it, h^psi is below
H_PSI_SATISFIED and asks for nothing more. One optimisation can still turn a control point
much further. A bar stored in a cubby, touched 6 cm from where it was picked, gets its only
via point rolled and pitched by 0.9 rad: the poses next to the fixed start barely follow the
via point, and the optimiser trades the terms of the path's far end against the contact's.
The next contacts then come from that swing, not from the obstacle that was met.

So a correction's step is shortened, along the straight line from the path that met the
contact to the optimum, until no control point turns by more than the turn the orientation
term asks for; the next contact says whether a further turn is needed. This is a trust
region on attitude. Its size comes from h^psi's own parameters, so it is not a new tuning
constant. Positions move by the same share of their step, so the path stays on the line the
optimiser chose.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from touchpath.method.errors import PlannerError
from touchpath.method.explore import rotation_change
from touchpath.method.params import MethodParams

Array = NDArray[np.float64]

__all__ = ["H_PSI_SATISFIED", "limit_turn", "turn_limit_rad"]

H_PSI_SATISFIED = 0.01
"""h^psi (17) below this: the contact asks for no further turn."""


def turn_limit_rad(params: MethodParams) -> float:
    """The turn (rad) past a contact's attitude at which h^psi (17) falls to
    H_PSI_SATISFIED: ``b_psi + ln(1 / H_PSI_SATISFIED - 1) / a_psi`` (0.33 rad for Table 1's
    a_psi = 20, b_psi = 0.1)."""
    return params.b_psi + math.log(1.0 / H_PSI_SATISFIED - 1.0) / params.a_psi


def limit_turn(X_from: Array, X_to: Array, limit_rad: float) -> tuple[Array, float]:
    """``X_from + s (X_to - X_from)`` for the largest share s in (0, 1] at which no control
    point (rows of the two (N, 6) paths, base frame, rotation vectors relative to R_ref) turns
    by more than ``limit_rad`` (rad) from ``X_from``; returns the path and s (1.0: unchanged).
    The geodesic turn is not exactly linear in s along the line in rotation vectors, so s is
    found by bisection."""
    X_from, X_to = np.asarray(X_from, dtype=float), np.asarray(X_to, dtype=float)
    if X_from.shape != X_to.shape or X_from.ndim != 2 or X_from.shape[1] != 6:
        raise PlannerError(f"paths must both be (N, 6), got {X_from.shape}, {X_to.shape}")
    if not (math.isfinite(limit_rad) and limit_rad > 0.0):
        raise PlannerError(f"the turn limit must be > 0 rad, got {limit_rad}")
    if rotation_change(X_from, X_to) <= limit_rad:
        return X_to.copy(), 1.0
    # rotation_change's arithmetic, with X_from's inverse built once for the whole bisection.
    back = Rotation.from_rotvec(X_from[:, 3:]).inv()

    def turn(X: Array) -> float:
        return float(np.max((Rotation.from_rotvec(X[:, 3:]) * back).magnitude()))

    lo, hi = 0.0, 1.0  # lo: within the limit; hi: beyond it
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if turn(X_from + mid * (X_to - X_from)) <= limit_rad:
            lo = mid
        else:
            hi = mid
    return X_from + lo * (X_to - X_from), lo
