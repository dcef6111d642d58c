"""Which way a contact's turn should go, from the held object's shape (ours, docs/method.md
section 13).

h^v (16) asks every contact with a moment for a turn about the moment's axis, in the sense
the moment would turn the object (yielding). Yielding moves the touching point away from the
obstacle, but it also swings the rest of the object; whether the object then fits past the
obstacle depends on its shape. With the held object's shape known, each contact's turn is
judged by the object's width along the side it touched, across the direction of travel:

* the yielding turn does not widen it: keep the measured moment (the paper's rule);
* it widens and the other sense narrows: turn the other way (the moment's axis reversed);
* it widens and the other sense does not narrow it (a box aligned with the way it moves,
  e.g. a crate through a door): no turn (the contact keeps its force, loses its moment in
  the cost).

The verdict is made once, when the contact is met, on the path that met it
(:func:`turn_verdict`), and kept in the loop state with the contact.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from touchpath.method.auto_params import geom_extent_m
from touchpath.method.contact import Contact
from touchpath.method.explore import MIN_TURN_RAD, unit_or_none
from touchpath.method.spline import evaluate

Array = NDArray[np.float64]

__all__ = [
    "DROP",
    "KEEP",
    "REVERSE",
    "HeldShape",
    "Primitive",
    "apply_verdicts",
    "shape_of",
    "turn_verdict",
]

KEEP, REVERSE, DROP = 0, 1, -1
TURN_RAD = MIN_TURN_RAD
"""The trial turn (rad) whose effect on the width is judged: what counts as a turn in section 9."""
WIDTH_EPS_M = 0.002
"""Width changes below this (m) count as none."""
MIN_SIDE_M = 0.01
"""A touching point less than this (m) off the line of travel names no side."""


class Primitive(NamedTuple):
    """One primitive of the held object: MuJoCo ``kind`` and ``size`` (box half-sizes;
    cylinder/capsule radius and half-length along its local z; sphere radius; m), its centre
    ``pos`` (3,) and its axes ``axes`` (3, 3; columns the local x, y, z) in the TCP frame."""

    kind: str
    size: Array
    pos: Array
    axes: Array

    def support(self, u: Array) -> float:
        """The largest u . x (m) over the primitive's points x, with u (3,) a unit vector in
        the TCP frame: exact for every kind."""
        a = self.axes.T @ u  # u in the primitive's own axes
        c = float(self.pos @ u)
        s = self.size
        if self.kind == "box":
            return c + float(np.sum(np.abs(a) * s[:3]))
        if self.kind == "cylinder":
            return c + s[1] * abs(a[2]) + s[0] * float(np.sqrt(max(0.0, 1.0 - a[2] ** 2)))
        if self.kind == "capsule":
            return c + s[1] * abs(a[2]) + s[0]
        return c + s[0]


class HeldShape(NamedTuple):
    """The held object's primitives (TCP frame), R_ref (quaternion xyzw; a pose's base-frame
    rotation is Rot(r) R_ref) and its bounding radius ``size_m`` about the TCP (m, section
    10's L, ``auto_params.geom_extent_m``)."""

    primitives: tuple[Primitive, ...]
    reference_quat_xyzw: Array
    size_m: float

    def width(self, R: Rotation, u: Array) -> float:
        """The object's extent (m) along the base-frame unit vector u (3,) when its TCP frame
        has orientation R in base."""
        u_tcp = R.inv().apply(u)
        hi = max(p.support(u_tcp) for p in self.primitives)
        lo = max(p.support(-u_tcp) for p in self.primitives)
        return float(hi + lo)


def shape_of(
    primitives: Sequence[tuple[str, Sequence[float], Sequence[float], Sequence[float]]],
    reference_quat_xyzw: Sequence[float],
) -> HeldShape:
    """The held object's :class:`HeldShape` from its primitives (kind, size, pos, quat_xyzw;
    MuJoCo sizes, TCP frame, m) and R_ref."""
    prims = tuple(
        Primitive(
            kind,
            np.asarray(size, dtype=float),
            np.asarray(pos, dtype=float),
            Rotation.from_quat(np.asarray(quat, dtype=float)).as_matrix(),
        )
        for kind, size, pos, quat in primitives
    )
    if not prims:
        raise ValueError("a held shape needs at least one primitive")
    size = max(geom_extent_m(p.kind, list(p.size), list(p.pos)) for p in prims)
    return HeldShape(prims, np.asarray(reference_quat_xyzw, dtype=float), size)


def turn_verdict(X: Array, contact: Contact, shape: HeldShape) -> int:
    """KEEP, REVERSE or DROP the turn ``contact`` asks for (module docstring), judged on the
    path X (N, 6) that met it: travel t is the path's direction at its sample nearest the
    contact; the side u is the direction, across t, from the TCP to the force's line of
    action (f x n / |f|^2, m); the widths are the object's exact extent along u (its
    primitives' support functions) at the contact's orientation and after a TURN_RAD turn
    either way about the moment's axis (base frame).
    KEEP without a moment or a force, or when the line of action passes within MIN_SIDE_M of
    the line of travel (no side to judge)."""
    f, n = np.array(contact.force, dtype=float), np.array(contact.moment, dtype=float)
    v = unit_or_none(n)
    nf2 = float(f @ f)
    if v is None or nf2 < 1e-12:
        return KEEP
    P = evaluate(np.asarray(X, dtype=float), 201)[:, :3]
    k = int(np.argmin(np.linalg.norm(P - contact.position, axis=1)))
    t = unit_or_none(P[min(k + 1, len(P) - 1)] - P[max(k - 1, 0)])
    r = np.cross(f, n) / nf2
    side = r if t is None else r - (r @ t) * t
    if float(np.linalg.norm(side)) < MIN_SIDE_M:
        return KEEP
    u = side / float(np.linalg.norm(side))
    R0 = Rotation.from_rotvec(np.array(contact.rotvec)) * Rotation.from_quat(
        shape.reference_quat_xyzw
    )
    w0 = shape.width(R0, u)
    w_yield = shape.width(Rotation.from_rotvec(TURN_RAD * v) * R0, u)
    w_other = shape.width(Rotation.from_rotvec(-TURN_RAD * v) * R0, u)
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
