"""Passages between opposed contacts (docs/method.md section 15) **[ours]**.

Two contacts whose forces point against each other, met at nearly the same attitude, with
the second lying on the side the first pushes towards, say that the object has been between
two surfaces: a slot, a rack, a gap between posts, under a beam above a table. Each
contact's position term pushes the path up to gamma_p (at least 5 cm) along its force, far
more than a passage with a centimetre of play allows, and the two terms of a pair cancel to
a plateau between them, from which the optimiser escapes sideways. So a pair's two contacts
keep their moments and lose their forces in the cost, and the pair becomes a **corridor**
guard (touchpath.method.guards): the evaluation poses near the pair stay within a share of
the gap around the midpoint of the two contact poses, along the forces' axis.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from touchpath.method.contact import Contact
from touchpath.method.cost import WRENCH_EPS
from touchpath.method.guards import corridor_row, no_guards

Array = NDArray[np.float64]

__all__ = [
    "CORRIDOR_SHARE",
    "CORRIDOR_WEIGHT",
    "MIN_HALF_WIDTH_M",
    "OPPOSED_COS",
    "SAME_ATTITUDE_RAD",
    "corridors",
    "opposed_pairs",
]

OPPOSED_COS = 0.8
"""Two forces are opposed when the angle between them exceeds about 143 degrees."""
SAME_ATTITUDE_RAD = 0.2
"""Two contact poses whose attitudes differ by more than this (rad) are not compared: the
gap between the TCP positions is the object's gap only when the object has not turned."""
CORRIDOR_SHARE = 0.5
"""The corridor's half-width as a share of half the gap between the two contact poses."""
MIN_HALF_WIDTH_M = 0.001
"""The least half-width (m): the contact poses are measured, not exact."""
CORRIDOR_WEIGHT = 1.0e3
"""Penalty per metre outside the corridor per evaluation pose (as the floors')."""


def _unit(v: Array) -> Array | None:
    n = float(np.linalg.norm(v))
    return v / n if n > WRENCH_EPS else None


def opposed_pairs(contacts: Sequence[Contact], reach_m: float) -> list[tuple[int, int, float]]:
    """The opposed pairs (i, j, gap) of the history, i < j: for each contact with a force,
    the opposed contact (forces at more than about 143 degrees, attitudes within
    SAME_ATTITUDE_RAD) lying on the side its force points to, within ``reach_m`` (m) of its
    force's axis, whose gap (m, TCP positions, base frame, along the axis of the two forces)
    is the smallest; each pair once."""
    units = [_unit(np.asarray(c.force, dtype=float)) for c in contacts]
    rots = [Rotation.from_rotvec(np.array(c.rotvec)) for c in contacts]
    pairs: dict[tuple[int, int], float] = {}
    for i, fi in enumerate(units):
        if fi is None:
            continue
        best: tuple[float, int] | None = None
        for j, fj in enumerate(units):
            if j == i or fj is None or float(fi @ fj) > -OPPOSED_COS:
                continue
            if (rots[j] * rots[i].inv()).magnitude() > SAME_ATTITUDE_RAD:
                continue
            axis = _unit(fi - fj)
            if axis is None:
                continue
            d = contacts[j].position - contacts[i].position
            gap = float(d @ axis)
            across = float(np.linalg.norm(d - gap * axis))
            if gap <= 0.0 or across >= reach_m:
                continue
            if best is None or gap < best[0]:
                best = (gap, j)
        if best is not None:
            key = (min(i, best[1]), max(i, best[1]))
            pairs[key] = best[0]
    return [(i, j, gap) for (i, j), gap in sorted(pairs.items())]


def corridors(contacts: Sequence[Contact], reach_m: float) -> tuple[list[Contact], Array]:
    """The contacts as the cost sees them and the corridor guard rows (K, 10): every
    contact of an opposed pair (:func:`opposed_pairs`) keeps its moment and loses its force;
    each pair adds a corridor centred between its two contact positions, along the axis of
    their forces, half-width CORRIDOR_SHARE of half the gap (at least MIN_HALF_WIDTH_M),
    over evaluation poses within ``reach_m`` (m) of that axis. Without pairs the contacts
    are returned unchanged and the rows are empty."""
    pairs = opposed_pairs(contacts, reach_m)
    if not pairs:
        return list(contacts), no_guards()
    out = list(contacts)
    rows = []
    for i, j, gap in pairs:
        ci, cj = contacts[i], contacts[j]
        axis = _unit(ci.force / np.linalg.norm(ci.force) - cj.force / np.linalg.norm(cj.force))
        assert axis is not None  # opposed_pairs kept only pairs with an axis
        half = max(CORRIDOR_SHARE * 0.5 * gap, MIN_HALF_WIDTH_M)
        centre = 0.5 * (ci.position + cj.position)
        rows.append(corridor_row(centre, axis, half, reach_m, CORRIDOR_WEIGHT))
        for k in (i, j):
            out[k] = Contact(out[k].pose, np.zeros(6), out[k].joint_positions)
    return out, np.vstack(rows)
