"""Passages between opposed contacts (docs/method.md section 15) **[ours]**.

Two contacts whose forces point against each other, met at nearly the same attitude, with
the second lying on the side the first pushes towards, say that the object has been between
two surfaces: a slot, a rack, a gap between posts, under a beam above a table. Each
contact's position term pushes the path up to gamma_p (at least 5 cm) along its force, far
more than a passage with a centimetre of play allows, and the two terms of a pair cancel to
a plateau between them, from which the optimiser escapes sideways. So a pair's two contacts
leave the cost (force and moment: a turn in a passage jams the object's far end), and the
pair becomes a **corridor** guard (touchpath.method.guards): the evaluation poses near the
pair stay within a share of the gap around the midpoint of the two contact poses, along the
forces' axis.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from touchpath.method.contact import Contact
from touchpath.method.explore import unit_or_none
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
    "paired",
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


def opposed_pairs(
    contacts: Sequence[Contact], reach_m: float, max_gap_m: float = np.inf
) -> list[tuple[int, int, float, Array]]:
    """The opposed pairs (i, j, gap, axis) of the history, i < j. Two contacts with forces
    are opposed when their forces are at more than about 143 degrees, their attitudes within
    SAME_ATTITUDE_RAD, and j lies on the side i's force points to: the gap (m) between their
    TCP positions along the unit axis of the two forces, (f_i/|f_i| - f_j/|f_j|) normalised
    (base frame), is positive and below ``max_gap_m``, and j lies within ``reach_m`` (m) of
    that axis through i. Each contact is paired with its nearest opposed contact (smallest
    gap), each pair listed once; a contact can be in more than one pair (it is the nearest
    opposite wall of several)."""
    units = [unit_or_none(np.asarray(c.force, dtype=float)) for c in contacts]
    rots = [Rotation.from_rotvec(np.array(c.rotvec)) for c in contacts]
    candidates = []
    for i, fi in enumerate(units):
        for j in range(i + 1, len(contacts)):
            fj = units[j]
            if fi is None or fj is None or float(fi @ fj) > -OPPOSED_COS:
                continue
            if (rots[j] * rots[i].inv()).magnitude() > SAME_ATTITUDE_RAD:
                continue
            axis = (fi - fj) / float(np.linalg.norm(fi - fj))  # |fi - fj| > 1.9 here
            d = contacts[j].position - contacts[i].position
            gap = float(d @ axis)
            across = float(np.linalg.norm(d - gap * axis))
            if 0.0 < gap < max_gap_m and across < reach_m:
                candidates.append((gap, i, j, axis))
    nearest: dict[tuple[int, int], tuple[int, int, float, Array]] = {}
    for k in range(len(contacts)):
        mine = [c for c in candidates if k in (c[1], c[2])]
        if mine:
            gap, i, j, axis = min(mine, key=lambda c: (c[0], c[1], c[2]))
            nearest[(i, j)] = (i, j, gap, axis)
    return [nearest[key] for key in sorted(nearest)]


def corridors(
    contacts: Sequence[Contact], reach_m: float, max_gap_m: float = np.inf
) -> tuple[list[Contact], Array]:
    """The contacts as the cost sees them and the corridor guard rows (K, 10): both contacts
    of an opposed pair (:func:`opposed_pairs`) lose their whole wrench (force and moment);
    each pair adds a corridor centred between its two contact positions, along the axis of
    their forces, half-width CORRIDOR_SHARE of half the gap (at least MIN_HALF_WIDTH_M),
    over evaluation poses within ``reach_m`` (m) of that axis. Without pairs the contacts
    are returned unchanged and the rows are empty."""
    pairs = opposed_pairs(contacts, reach_m, max_gap_m)
    if not pairs:
        return list(contacts), no_guards()
    out = list(contacts)
    rows = []
    for i, j, gap, axis in pairs:
        half = max(CORRIDOR_SHARE * 0.5 * gap, MIN_HALF_WIDTH_M)
        centre = 0.5 * (contacts[i].position + contacts[j].position)
        rows.append(corridor_row(centre, axis, half, reach_m, CORRIDOR_WEIGHT))
        for k in (i, j):
            out[k] = Contact(out[k].pose, np.zeros(6), out[k].joint_positions)
    return out, np.vstack(rows)


def paired(contacts: Sequence[Contact], reach_m: float, max_gap_m: float = np.inf) -> set[int]:
    """The indices of the contacts that are in an opposed pair (their turns are not in the
    cost, so there is no rotation of theirs to explore)."""
    return {k for i, j, _, _ in opposed_pairs(contacts, reach_m, max_gap_m) for k in (i, j)}
