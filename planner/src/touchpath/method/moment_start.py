"""A second start for the optimiser, turned about the newest contact's moment (docs/method.md
section 18) [ours].

Nelder-Mead (5.1) is a local method, and the paper's objective has more than one basin once a
contact asks for a turn. On part extraction the first contact's moment lies along -z (the bar
must yaw out between the posts). From the path that met it, the simplex can slide into a basin
that rolls and pitches the via point against that moment instead: a minimum of about twice the
cost of the yawing one, reached from an almost identical contact on another seed.

So the proposed method's optimiser also starts from the path with its interior control points
turned about the axis of the newest contact's moment, as the cost sees it (the verdicts of
section 13 and the brackets of section 16 applied), by start_turn_rad, and keeps whichever of
the two minima is lower. The objective is unchanged: this only finds more of its minimum. A
contact without a moment gives no second start.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from touchpath.method.contact import Contact
from touchpath.method.errors import PlannerError
from touchpath.method.explore import unit_or_none
from touchpath.method.params import MethodParams

Array = NDArray[np.float64]

__all__ = ["moment_start", "start_turn_rad"]


def start_turn_rad(params: MethodParams) -> float:
    """The second start's turn (rad): 2 b_psi, where h^psi (17) has fallen to
    1 / (1 + exp(a_psi b_psi)) (0.2 rad and 0.12 for Table 1's a_psi = 20, b_psi = 0.1), a
    turn the contact's orientation term already pays for, short of turn_step.turn_limit_rad.
    Chosen among b_psi / 2, b_psi, 2 b_psi and the turn limit (docs/method.md section 18)."""
    return 2.0 * params.b_psi


def moment_start(X: Array, contacts: Sequence[Contact], angle_rad: float) -> Array | None:
    """X (N, 6; base frame, rotation vectors relative to R_ref) with each interior control
    point's rotation turned by ``angle_rad`` (rad) about the unit axis of the last contact's
    moment (base frame, applied on the left: Rot(angle v) Rot(r)); positions, start and goal
    unchanged. None when there are no interior points or contacts, the last contact's moment
    has no direction, or the angle is 0 (the start would be X itself)."""
    X = np.asarray(X, dtype=float)
    if X.ndim != 2 or X.shape[1] != 6:
        raise PlannerError(f"X must be (N, 6), got {X.shape}")
    if not np.isfinite(angle_rad):
        raise PlannerError(f"the start's turn must be finite, got {angle_rad}")
    if X.shape[0] < 3 or not contacts or angle_rad == 0.0:
        return None
    v = unit_or_none(np.asarray(contacts[-1].moment, dtype=float))
    if v is None:
        return None
    out = X.copy()
    turned = Rotation.from_rotvec(angle_rad * v) * Rotation.from_rotvec(X[1:-1, 3:])
    out[1:-1, 3:] = turned.as_rotvec()
    return out
