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

from touchpath.method.contact import Contact
from touchpath.method.explore import turn_about, unit_or_none

__all__ = ["MOMENT_OPPOSED_COS", "bracketed", "without_bracketed_moments", "without_moments"]

MOMENT_OPPOSED_COS = -0.8
"""Moments at least this close to opposite (cosine) ask for opposite turns (the bound the
corridors of touchpath.method.corridor put on opposed forces)."""


def bracketed(contacts: Sequence[Contact], reach_m: float, min_rad: float) -> set[int]:
    """Indices of the contacts in a bracket: a pair (i, j) whose moments are opposed
    (cosine <= MOMENT_OPPOSED_COS), whose forces are too (dot product < 0), with TCP
    positions at most ``reach_m`` apart (m, base frame), where each one's attitude lies more
    than ``min_rad`` (rad) along the other's turn (its moment's axis and sense) from the
    other's: each turns the object towards the other's attitude. Symmetric in the order of
    the contacts; contacts without a moment are in none."""
    axes = [unit_or_none(np.asarray(c.moment, dtype=float)) for c in contacts]
    out: set[int] = set()
    for i, ci in enumerate(contacts):
        u = axes[i]
        if u is None:
            continue
        for j in range(i + 1, len(contacts)):
            cj, v = contacts[j], axes[j]
            if v is None or float(u @ v) > MOMENT_OPPOSED_COS:
                continue
            if float(ci.force @ cj.force) >= 0.0:
                continue
            if float(np.linalg.norm(cj.position - ci.position)) > reach_m:
                continue
            if turn_about(ci, cj, u) > min_rad and turn_about(cj, ci, v) > min_rad:
                out.update((i, j))
    return out


def without_moments(contacts: Sequence[Contact], indices: set[int]) -> list[Contact]:
    """``contacts`` with the moments of those at ``indices`` set to zero; forces and poses
    kept (the history keeps the measured wrench: this is what the cost sees)."""
    return [c.with_moment(np.zeros(3)) if k in indices else c for k, c in enumerate(contacts)]


def without_bracketed_moments(
    contacts: Sequence[Contact], reach_m: float, min_rad: float
) -> list[Contact]:
    """``contacts`` (as the cost sees them) with the moments of those in a bracket
    (:func:`bracketed` with ``reach_m`` and ``min_rad``) set to zero; forces and poses kept."""
    return without_moments(contacts, bracketed(contacts, reach_m, min_rad))
