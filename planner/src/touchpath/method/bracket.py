"""Opposed moments that bracket an attitude (docs/method.md section 16) [ours].

The paper's orientation term rewards turning the object about each contact's moment by well
more than b_psi. A contact at one attitude that turns the object one way, and a nearby contact
at an attitude further along that turn that turns it back, pushed from opposite sides (a bore
on a peg tilted up, then down; a blade in a slot) bracket the attitude that clears: it lies
between theirs. The paper's cost cannot take that: each term asks for a turn past the other
contact's attitude, so the path settles on one side of the bracket and the contacts repeat.
Bracketing contacts keep their forces and lose their moments in the cost, so G2 and the
contacts' positions set the attitude between them.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from touchpath.method.contact import Contact

__all__ = ["OPPOSED_COS", "bracketed", "without_bracketed_moments"]

OPPOSED_COS = -0.8
"""Moments at least this close to opposite (cosine) ask for opposite turns (the corridor's
bound for opposed forces, touchpath.method.corridor)."""


def _unit(v: np.ndarray) -> np.ndarray | None:
    n = float(np.linalg.norm(v))
    return v / n if n > 1e-9 else None


def bracketed(contacts: Sequence[Contact], reach_m: float, min_rad: float) -> set[int]:
    """Indices of the contacts in a bracket: a pair (i, j) whose moments are opposed
    (cosine <= OPPOSED_COS), whose forces are too (dot product < 0), with TCP positions at
    most ``reach_m`` apart (m, base frame), where j's attitude lies more than ``min_rad``
    (rad) along i's turn from i's: each turns the object towards the other's attitude."""
    out: set[int] = set()
    for i, ci in enumerate(contacts):
        u = _unit(np.asarray(ci.moment))
        if u is None:
            continue
        Ri = Rotation.from_rotvec(np.array(ci.rotvec))
        for j in range(i + 1, len(contacts)):
            cj = contacts[j]
            v = _unit(np.asarray(cj.moment))
            if v is None or float(u @ v) > OPPOSED_COS:
                continue
            if float(ci.force @ cj.force) >= 0.0:
                continue
            if float(np.linalg.norm(cj.position - ci.position)) > reach_m:
                continue
            ahead = float((Rotation.from_rotvec(np.array(cj.rotvec)) * Ri.inv()).as_rotvec() @ u)
            if ahead > min_rad:
                out.update((i, j))
    return out


def without_bracketed_moments(
    seen: Sequence[Contact], judged: Sequence[Contact], reach_m: float, min_rad: float
) -> list[Contact]:
    """``seen`` (the contacts as the cost would see them) with the moments of the contacts
    that ``judged`` (the same contacts, with the moments measured and judged) brackets set to
    zero; forces and poses kept. ``reach_m`` and ``min_rad`` as in :func:`bracketed`."""
    idx = bracketed(judged, reach_m, min_rad)
    return [c.with_moment(np.zeros(3)) if k in idx else c for k, c in enumerate(seen)]
