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
of :mod:`planner.loop` decide (docs/method.md §9).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from planner.contact import Contact

Array = NDArray[np.float64]

__all__ = [
    "MAX_MODE",
    "MIN_TURN_RAD",
    "SIMILAR_COS",
    "axis_for_mode",
    "explored_contacts",
    "rotation_change",
    "should_reverse",
    "turn_about",
]

MAX_MODE = 5
SIMILAR_COS = 0.8
"""Two moments are "similar" when their directions are within about 37 degrees."""
MIN_TURN_RAD = 0.2
"""A correction "turned" the object when it rotated it by at least this about the axis."""
MOMENT_EPS = 1e-9


def _unit(v: Array) -> Array | None:
    n = float(np.linalg.norm(v))
    return v / n if n > MOMENT_EPS else None


def axis_for_mode(force: Array, moment: Array, mode: int) -> Array:
    """The unit axis (3,) the cost uses for a contact with ``force``/``moment`` (base frame)
    in axis ``mode`` (module docstring); the measured axis for mode 0."""
    v = _unit(np.asarray(moment, dtype=float))
    if v is None:
        return np.zeros(3)
    if mode <= 0:
        return v
    if mode == 1:
        return -v
    e1 = _unit(np.cross(np.asarray(force, dtype=float), v))
    if e1 is None:  # no force, or force along the moment: any perpendicular
        helper = np.array([1.0, 0.0, 0.0]) if abs(v[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = _unit(np.cross(helper, v))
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
        wrench = np.concatenate([c.force, n * axis_for_mode(c.force, c.moment, mode)])
        out.append(Contact(c.pose, wrench, c.joint_positions))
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
        v_prev, v_new = _unit(prev.moment), _unit(new.moment)
        if v_prev is None or v_new is None or float(v_prev @ v_new) < SIMILAR_COS:
            return False
        mode = int(modes[k - 1]) if k - 1 < len(modes) else 0
        axis = axis_for_mode(prev.force, prev.moment, mode)
        if turn_about(prev, new, axis) < MIN_TURN_RAD:
            return False
        if np.linalg.norm(new.moment) < 0.8 * np.linalg.norm(prev.moment):
            return False
    return True
