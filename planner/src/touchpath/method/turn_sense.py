"""Which way a contact's turn should go, from the held object's shape (ours, docs/method.md
section 13).

h^v (16) asks every contact with a moment for a turn about the moment's axis, in the sense
the moment would turn the object (yielding). Yielding moves the touching point away from the
obstacle, but it also swings the rest of the object; whether the object then fits past the
obstacle depends on its shape. With the held object's shape known, each contact's turn is
judged by the object's width along the side it touched, across the direction of travel:

* the yielding turn does not widen it: keep the measured moment (the paper's rule);
* it widens and the other sense narrows: turn the other way (the moment's axis reversed);
* both senses widen (a box aligned with the way it moves, e.g. a crate through a door):
  no turn (the contact keeps its force, loses its moment in the cost).

The verdict is made once, when the contact is met, on the path that met it
(:func:`turn_verdict`), and kept in the loop state with the contact.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from touchpath.method.contact import Contact
from touchpath.method.spline import evaluate

Array = NDArray[np.float64]

__all__ = [
    "DROP",
    "KEEP",
    "REVERSE",
    "HeldShape",
    "apply_verdicts",
    "primitive_points",
    "shape_of",
    "turn_verdict",
]

KEEP, REVERSE, DROP = 0, 1, -1
TURN_RAD = 0.2
"""The trial turn (rad) whose effect on the width is judged (explore.MIN_TURN_RAD)."""
WIDTH_EPS_M = 0.002
"""Width changes below this (m) count as none."""
MIN_SIDE_M = 0.01
"""A touching point less than this (m) off the line of travel names no side."""


class HeldShape(NamedTuple):
    """The held object as points (K, 3) in the TCP frame (m), and R_ref (quaternion xyzw):
    a pose's base-frame rotation is Rot(r) R_ref."""

    points_tcp: Array
    reference_quat_xyzw: Array

    @property
    def size_m(self) -> float:
        """Bounding radius (m) of the points about the TCP."""
        return float(np.max(np.linalg.norm(self.points_tcp, axis=1)))


def primitive_points(
    kind: str, size: Sequence[float], pos: Sequence[float], quat_xyzw: Sequence[float]
) -> Array:
    """Points (K, 3) on the hull of one MuJoCo primitive in the TCP frame (m): a box's 8
    corners; a cylinder's or capsule's 16 rim points (capsule: plus its cap tips); a
    sphere's 6 poles."""
    s = np.asarray(size, dtype=float)
    if kind == "box":
        local = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * s[:3]
    elif kind in ("cylinder", "capsule"):
        ang = np.linspace(0, 2 * np.pi, 8, endpoint=False)
        ring = np.c_[s[0] * np.cos(ang), s[0] * np.sin(ang), np.zeros(8)]
        axis = np.array([0.0, 0.0, s[1]])
        local = np.vstack([ring + axis, ring - axis])
        if kind == "capsule":
            local = np.vstack([local, [[0, 0, s[1] + s[0]], [0, 0, -s[1] - s[0]]]])
    else:
        local = np.vstack([np.eye(3), -np.eye(3)]) * s[0]
    return Rotation.from_quat(np.asarray(quat_xyzw, dtype=float)).apply(local) + np.asarray(pos)


def _unit(v: Array) -> Array | None:
    n = float(np.linalg.norm(v))
    return v / n if n > 1e-9 else None


def _width(points_base: Array, u: Array) -> float:
    d = points_base @ u
    return float(d.max() - d.min())


def shape_of(
    primitives: Sequence[tuple[str, Sequence[float], Sequence[float], Sequence[float]]],
    reference_quat_xyzw: Sequence[float],
) -> HeldShape:
    """The held object's :class:`HeldShape` from its primitives (kind, size, pos, quat_xyzw;
    MuJoCo sizes, TCP frame, m) and R_ref."""
    pts = [primitive_points(*p) for p in primitives]
    if not pts:
        raise ValueError("a held shape needs at least one primitive")
    return HeldShape(np.vstack(pts), np.asarray(reference_quat_xyzw, dtype=float))


def turn_verdict(X: Array, contact: Contact, shape: HeldShape) -> int:
    """KEEP, REVERSE or DROP the turn ``contact`` asks for (module docstring), judged on the
    path X (N, 6) that met it: travel t is the path's direction at its sample nearest the
    contact; the side u is the direction, across t, from the TCP to the force's line of
    action (f x n / |f|^2, m); the widths are the object's extent along u at the contact's
    orientation and after a TURN_RAD turn either way about the moment's axis (base frame).
    KEEP without a moment or a force, or when the line of action passes within MIN_SIDE_M of
    the line of travel (no side to judge)."""
    f, n = np.array(contact.force, dtype=float), np.array(contact.moment, dtype=float)
    v = _unit(n)
    nf2 = float(f @ f)
    if v is None or nf2 < 1e-12:
        return KEEP
    P = evaluate(np.asarray(X, dtype=float), 201)[:, :3]
    k = int(np.argmin(np.linalg.norm(P - contact.position, axis=1)))
    t = _unit(P[min(k + 1, len(P) - 1)] - P[max(k - 1, 0)])
    r = np.cross(f, n) / nf2
    side = r if t is None else r - (r @ t) * t
    if float(np.linalg.norm(side)) < MIN_SIDE_M:
        return KEEP
    u = side / float(np.linalg.norm(side))
    R0 = Rotation.from_rotvec(np.array(contact.rotvec)) * Rotation.from_quat(
        shape.reference_quat_xyzw
    )
    w0 = _width(R0.apply(shape.points_tcp), u)
    w_yield = _width((Rotation.from_rotvec(TURN_RAD * v) * R0).apply(shape.points_tcp), u)
    w_other = _width((Rotation.from_rotvec(-TURN_RAD * v) * R0).apply(shape.points_tcp), u)
    if w_yield <= w0 + WIDTH_EPS_M:
        return KEEP
    if w_other < w0 - WIDTH_EPS_M:
        return REVERSE
    return DROP


def apply_verdicts(contacts: Sequence[Contact], verdicts: Sequence[int]) -> list[Contact]:
    """The contacts as the cost sees them: a REVERSE contact's moment negated, a DROP
    contact's zeroed (its force kept); contacts without a verdict (older states) KEEP."""
    out = []
    for i, c in enumerate(contacts):
        v = verdicts[i] if i < len(verdicts) else KEEP
        if v == REVERSE:
            c = c.with_moment(-c.moment)
        elif v == DROP:
            c = c.with_moment(np.zeros(3))
        out.append(c)
    return out
