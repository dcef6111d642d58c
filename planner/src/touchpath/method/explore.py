"""Rotation exploration (ours; the paper's "adaptive exploration" future work, docs/method.md §9).

h^v (16) rewards turning the held object about the contact moment's axis v^c, in the sense
the moment would turn it (yielding to the contact). Where yielding is the wrong way (a part
whose nose hits the panel above a slot tilts further away from level), the paper's loop
repeats the same turn. We keep, per contact, an **axis mode** saying which axis the cost
uses in place of v^c:

    0: v^c as measured      1: -v^c (the other sense)
    2: +e1    3: -e1        4: +e2    5: -e2

with e1 = unit(f^c x v^c) (perpendicular to the moment and the force; any perpendicular if
they are parallel or there is no force) and e2 = v^c x e1. Modes only change what the cost
sees (:func:`explored_contacts`); the stored contacts stay as measured.

When the loop moves a contact to the next mode, :func:`should_reverse` and the re-plan logic
of :mod:`touchpath.method.loop` decide (docs/method.md §9).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from touchpath.method.contact import Contact

Array = NDArray[np.float64]

__all__ = [
    "MAX_CONTROL_POINTS",
    "MAX_MODE",
    "MIN_TURN_RAD",
    "SIMILAR_COS",
    "axis_for_mode",
    "explored_contacts",
    "insert_at_segment",
    "moved_near",
    "repeats_earlier",
    "rotation_change",
    "segment_of",
    "should_reverse",
    "turn_about",
    "unit_or_none",
]

MAX_MODE = 5
SIMILAR_COS = 0.8
"""Two moments are "similar" when their directions are within about 37 degrees."""
MIN_TURN_RAD = 0.2
"""A correction "turned" the object when it rotated it by at least this about the axis."""
MOMENT_EPS = 1e-9


def unit_or_none(v: Array) -> Array | None:
    """v / |v|, or None when |v| is below MOMENT_EPS (no direction)."""
    n = float(np.linalg.norm(v))
    return v / n if n > MOMENT_EPS else None


def axis_for_mode(force: Array, moment: Array, mode: int) -> Array:
    """The unit axis (3,) the cost uses for a contact with ``force``/``moment`` (base frame)
    in axis ``mode`` (module docstring); the measured axis for mode 0."""
    v = unit_or_none(np.asarray(moment, dtype=float))
    if v is None:
        return np.zeros(3)
    if mode <= 0:
        return v
    if mode == 1:
        return -v
    e1 = unit_or_none(np.cross(np.asarray(force, dtype=float), v))
    if e1 is None:  # no force, or force along the moment: any perpendicular
        helper = np.array([1.0, 0.0, 0.0]) if abs(v[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = unit_or_none(np.cross(helper, v))
        assert e1 is not None
    e2 = np.cross(v, e1)
    axes = {2: e1, 3: -e1, 4: e2, 5: -e2}
    return axes[min(int(mode), MAX_MODE)]


def explored_contacts(contacts: Sequence[Contact], modes: Sequence[int]) -> list[Contact]:
    """The contacts as the cost sees them: each moment replaced by ``|n| *`` the axis of its
    mode (modes missing at the end count as 0)."""
    out = []
    for i, c in enumerate(contacts):
        mode = int(modes[i]) if i < len(modes) else 0
        if mode == 0:
            out.append(c)
            continue
        n = float(np.linalg.norm(c.moment))
        out.append(c.with_moment(n * axis_for_mode(c.force, c.moment, mode)))
    return out


def rotation_change(X_old: Array, X_new: Array) -> float:
    """Largest rotation (rad) between corresponding control points (rows by index) of two
    paths (N, 6) and (N', 6), over their common rows."""
    n = min(len(X_old), len(X_new))
    a = Rotation.from_rotvec(np.asarray(X_old, dtype=float)[:n, 3:])
    b = Rotation.from_rotvec(np.asarray(X_new, dtype=float)[:n, 3:])
    return float(np.max((b * a.inv()).magnitude())) if n else 0.0


def turn_about(c_from: Contact, c_to: Contact, axis: Array) -> float:
    """Signed rotation (rad) about unit ``axis`` (base frame) from contact pose ``c_from``'s
    orientation to ``c_to``'s: positive when the object turned in the axis' sense."""
    rel = (
        Rotation.from_rotvec(np.array(c_to.rotvec))
        * Rotation.from_rotvec(np.array(c_from.rotvec)).inv()
    )
    return float(np.dot(rel.as_rotvec(), axis))


def should_reverse(contacts: Sequence[Contact], modes: Sequence[int], streak: int = 2) -> bool:
    """Whether the last contacts say the turn the cost asks for is the wrong way.

    True when each of the last ``streak`` contacts repeats its predecessor's moment direction
    (cosine > SIMILAR_COS), after the object had turned at least MIN_TURN_RAD in the sense
    the cost asked for (the predecessor's axis in its mode), with a moment no weaker: turning
    that way pressed the object harder into the same contact.
    """
    if len(contacts) < streak + 1:
        return False
    for k in range(len(contacts) - streak, len(contacts)):
        prev, new = contacts[k - 1], contacts[k]
        v_prev, v_new = unit_or_none(prev.moment), unit_or_none(new.moment)
        if v_prev is None or v_new is None or float(v_prev @ v_new) < SIMILAR_COS:
            return False
        mode = int(modes[k - 1]) if k - 1 < len(modes) else 0
        axis = axis_for_mode(prev.force, prev.moment, mode)
        if turn_about(prev, new, axis) < MIN_TURN_RAD:
            return False
        if np.linalg.norm(new.moment) < 0.8 * np.linalg.norm(prev.moment):
            return False
    return True


REPEAT_DISTANCE_M = 0.01
"""A contact "repeats" the one before it when it lies within this of it (m) ..."""
REPEAT_COS = 0.9
"""... and its force points the same way (cosine above this)."""
MAX_CONTROL_POINTS = 12
MIN_SEGMENT_M = 0.02


def repeats_earlier(contacts: Sequence[Contact]) -> bool:
    """Whether the newest contact repeats the one before it (same place, same force
    direction): the last correction left the path where it met that contact, and the next
    would be the same (G1 takes the max over contacts, so a repeated contact adds nothing;
    docs/method.md §9)."""
    if len(contacts) < 2:
        return False
    new, old = contacts[-1], contacts[-2]
    f_new, f_old = unit_or_none(new.force), unit_or_none(old.force)
    if f_new is None or f_old is None or float(f_old @ f_new) < REPEAT_COS:
        return False
    return float(np.linalg.norm(old.position - new.position)) < REPEAT_DISTANCE_M


STUCK_M = 0.005
"""The path "did not move" near a contact when the last correction shifted it by less than
this there (m)."""


def moved_near(X_old: Array, X_new: Array, position: Array, n_samples: int = 201) -> float:
    """How far (m) the path moved from X_old (N, 6) to X_new (N', 6) at the sample of X_new
    nearest ``position`` (3,): positions at equal path parameter u."""
    from touchpath.method.spline import basis

    P_new = basis(X_new.shape[0], n_samples) @ np.asarray(X_new, dtype=float)[:, :3]
    P_old = basis(X_old.shape[0], n_samples) @ np.asarray(X_old, dtype=float)[:, :3]
    k = int(np.argmin(np.linalg.norm(P_new - np.asarray(position, dtype=float), axis=1)))
    return float(np.linalg.norm(P_new[k] - P_old[k]))


def segment_of(X: Array, position: Array, n_samples: int = 201) -> int:
    """Index i of the spline segment (between control points i and i + 1 of X (N, 6)) whose
    stretch of the path passes nearest ``position`` (3,), m."""
    from touchpath.method.spline import basis

    n = X.shape[0]
    P = basis(n, n_samples) @ np.asarray(X, dtype=float)[:, :3]  # (n_samples, 3)
    k = int(np.argmin(np.linalg.norm(P - np.asarray(position, dtype=float), axis=1)))
    return min(int(k * (n - 1) / (n_samples - 1)), n - 2)


def insert_at_segment(X: Array, X_init: Array, i: int) -> tuple[Array, Array] | None:
    """X and X_init with the 6-D mean of control points i and i + 1 inserted between them
    (as 4.5 inserts), or None when the path already has MAX_CONTROL_POINTS or the segment is
    shorter than MIN_SEGMENT_M."""
    X, X_init = np.asarray(X, dtype=float), np.asarray(X_init, dtype=float)
    if X.shape[0] >= MAX_CONTROL_POINTS:
        return None
    if float(np.linalg.norm(X[i + 1, :3] - X[i, :3])) < MIN_SEGMENT_M:
        return None
    mid = 0.5 * (X[i] + X[i + 1])
    return np.insert(X, i + 1, mid, axis=0), np.insert(X_init, i + 1, mid, axis=0)
