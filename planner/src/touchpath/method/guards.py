"""Penalties of ours outside the paper's cost: poses the executor refused, its workspace, the
departure floor and the corridors between opposed contacts.

A guard is one row of the array the compiled objective takes (``touchpath.method.objective_jit.
guard_total``), so the optimiser sees it at no Python cost:

* **avoid** a pose the executor refused (its dry-run ``check`` or a ``rejected`` Result named
  the failing sample): ``w (1 - d^2)^2`` per evaluation pose inside the ellipsoid
  ``d^2 = |p - p_a|^2 / r_p^2 + |r - r_a|^2 / r_o^2 < 1`` (positions m, rotation vectors rad,
  base frame / relative to R_ref as the path's poses);
* **reach**: ``w`` times the distance (m) an evaluation pose lies beyond a sphere;
* **floor**: ``w`` times the depth (m) an evaluation pose lies below a height;
* **local floor**: the same, only for evaluation poses within a radius of a point (the
  departure floor near the start, docs/method.md section 14);
* **corridor**: ``w (1 - rho^2 / R^2)`` times the distance (m) an evaluation pose lies
  beyond a half-width ``h`` from a centre along a unit axis, for poses within ``R`` of the
  axis line (``rho`` their distance from it): the passage between two opposed contacts
  (docs/method.md section 15).

Every guard is zero where the path keeps clear of it, so a correction whose optimum clears
them all is exactly the paper's. :func:`guard_penalty` is the NumPy reference of the same sum.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from touchpath.method.contact import Contact
from touchpath.method.errors import PlannerError
from touchpath.method.jit_layout import (
    _G_COLS,
    GUARD_AVOID,
    GUARD_CORRIDOR,
    GUARD_FLOOR,
    GUARD_KINDS,
    GUARD_LOCAL_FLOOR,
    GUARD_REACH,
)

Array = NDArray[np.float64]

__all__ = [
    "AVOID_GROWTH",
    "AVOID_WEIGHT",
    "GUARD_COLS",
    "AvoidSet",
    "avoid_row",
    "check_guards",
    "corridor_row",
    "departure_floor",
    "departure_floor_row",
    "floor_row",
    "guard_penalty",
    "local_floor_row",
    "no_guards",
    "reach_row",
]

GUARD_COLS = _G_COLS
AVOID_WEIGHT = 100.0
"""Penalty per evaluation pose at an avoided pose's centre: above the whole G1 of a path
(at most N_q = 101 times alpha_1 w1), so the optimiser leaves a refused region."""
AVOID_GROWTH = 1.6
"""Factor on an avoided region's radii when the executor refuses a pose inside it again."""


def no_guards() -> Array:
    """The empty guard array (0, 10)."""
    return np.zeros((0, GUARD_COLS))


def avoid_row(
    pose: Array, radius_m: float, radius_rad: float, weight: float = AVOID_WEIGHT
) -> Array:
    """Guard row avoiding ``pose`` [x, y, z, rx, ry, rz] within the given radii (m, rad)."""
    pose = np.asarray(pose, dtype=float)
    if pose.shape != (6,) or not np.isfinite(pose).all():
        raise PlannerError(f"an avoided pose is 6 finite numbers, got {pose}")
    if not (radius_m > 0 and radius_rad > 0 and weight > 0):
        raise PlannerError("avoid radii and weight must be > 0")
    row = np.zeros(GUARD_COLS)
    row[0] = GUARD_AVOID
    row[1:7] = pose
    row[7], row[8], row[9] = radius_m, radius_rad, weight
    return row


def reach_row(center: Array, radius_m: float, weight: float) -> Array:
    """Guard row keeping evaluation poses within ``radius_m`` of ``center`` (3,) m."""
    row = np.zeros(GUARD_COLS)
    row[0] = GUARD_REACH
    row[1:4] = np.asarray(center, dtype=float)
    row[4], row[9] = radius_m, weight
    return row


DEPARTURE_MARGIN_M = 0.005
"""How far (m) below the taught path's lowest point near the start the departure floor lies."""
DEPARTURE_WEIGHT = 1.0e3
"""Departure floor penalty per metre below it per evaluation pose (as the workspace's)."""


def departure_floor_row(X_init: Array, radius_m: float) -> Array:
    """The departure floor (docs/method.md section 14): a local floor row keeping evaluation
    poses within ``radius_m`` (m) of the start at or above the lowest point the taught path
    X_init (N, 6) has within that radius, less DEPARTURE_MARGIN_M (base frame z)."""
    from touchpath.method.spline import evaluate

    if not (np.isfinite(radius_m) and radius_m > 0):
        raise PlannerError(f"the departure floor's radius must be > 0 m, got {radius_m}")
    P = evaluate(np.asarray(X_init, dtype=float), 201)[:, :3]
    near = np.linalg.norm(P - P[0], axis=1) < radius_m
    z_min = float(P[near, 2].min()) - DEPARTURE_MARGIN_M
    return local_floor_row(P[0], radius_m, z_min, DEPARTURE_WEIGHT)


PUSHED_DOWN_COS = 0.7
"""A contact "pushes the object down" when its force points within about 45 degrees of -z."""


def departure_floor(X_init: Array, contacts: Sequence[Contact], radius_m: float) -> Array:
    """The departure floor's guard rows (0 or 1, docs/method.md section 14): the row of
    :func:`departure_floor_row`, unless a contact within ``radius_m`` (m) of the start has
    pushed the object down (force within about 45 degrees of -z, base frame): there the cell
    itself says the path must go lower, and the floor gives way."""
    start = np.asarray(X_init, dtype=float)[0, :3]
    for c in contacts:
        f = float(np.linalg.norm(c.force))
        near = float(np.linalg.norm(c.position - start)) < radius_m
        if near and f > 1e-9 and float(c.force[2]) < -PUSHED_DOWN_COS * f:
            return no_guards()
    return departure_floor_row(X_init, radius_m)[None, :]


def floor_row(z_min_m: float, weight: float) -> Array:
    """Guard row keeping evaluation poses at or above ``z_min_m`` (m)."""
    row = np.zeros(GUARD_COLS)
    row[0] = GUARD_FLOOR
    row[3], row[9] = z_min_m, weight
    return row


def guard_penalty(poses: Array, G: Array) -> float:
    """NumPy reference of the guards' sum over evaluation poses (M, 6) (module docstring)."""
    poses = np.asarray(poses, dtype=float)
    total = 0.0
    for row in np.asarray(G, dtype=float).reshape(-1, GUARD_COLS):
        kind, w = row[0], row[9]
        if kind == GUARD_AVOID:
            d2 = np.sum((poses[:, :3] - row[1:4]) ** 2, axis=1) / row[7] ** 2
            d2 += np.sum((poses[:, 3:] - row[4:7]) ** 2, axis=1) / row[8] ** 2
            total += float(np.sum(w * np.where(d2 < 1.0, (1.0 - d2) ** 2, 0.0)))
        elif kind == GUARD_REACH:
            out = np.linalg.norm(poses[:, :3] - row[1:4], axis=1) - row[4]
            total += float(np.sum(w * np.maximum(out, 0.0)))
        elif kind == GUARD_LOCAL_FLOOR:
            near = np.sum((poses[:, :3] - row[1:4]) ** 2, axis=1) < row[4] ** 2
            total += float(np.sum(w * np.where(near, np.maximum(row[5] - poses[:, 2], 0.0), 0.0)))
        elif kind == GUARD_CORRIDOR:
            d = poses[:, :3] - row[1:4]
            along = d @ row[4:7]
            rho2 = np.sum(d * d, axis=1) - along**2
            out = np.maximum(np.abs(along) - row[8], 0.0)
            window = np.where(rho2 < row[7] ** 2, 1.0 - rho2 / row[7] ** 2, 0.0)
            total += float(np.sum(w * window * out))
        elif kind == GUARD_FLOOR:
            total += float(np.sum(w * np.maximum(row[3] - poses[:, 2], 0.0)))
        else:
            raise PlannerError(f"unknown guard kind {kind}; valid: {list(GUARD_KINDS)}")
    return total


def check_guards(G: Array) -> Array:
    """``G`` as a (K, 10) float array, refused unless finite and of known kinds."""
    G = np.asarray(G, dtype=float)
    if G.ndim != 2 or G.shape[1] != GUARD_COLS or not np.isfinite(G).all():
        raise PlannerError(f"guards must be finite (K, {GUARD_COLS}), got {G.shape}")
    unknown = sorted(set(G[:, 0].tolist()) - set(GUARD_KINDS))
    if unknown:
        raise PlannerError(f"unknown guard kinds {unknown}; valid: {list(GUARD_KINDS)}")
    corridor = G[G[:, 0] == GUARD_CORRIDOR]
    if np.any(corridor[:, 7] <= 0.0):
        raise PlannerError("a corridor guard's reach (column 7) must be > 0 m")
    return G


def corridor_row(
    center: Array, axis: Array, half_width_m: float, reach_m: float, weight: float
) -> Array:
    """Guard row keeping evaluation poses within ``half_width_m`` (m) of ``center`` (3,) m
    along the unit ``axis`` (3,) (base frame), for poses within ``reach_m`` of the axis line
    through ``center``, the weight falling as 1 - rho^2 / reach^2 with their distance rho."""
    a = np.asarray(axis, dtype=float)
    n = float(np.linalg.norm(a))
    if not (np.isfinite(n) and n > 1e-9):
        raise PlannerError(f"a corridor's axis must be a non-zero vector, got {axis}")
    if not (half_width_m >= 0 and reach_m > 0 and weight > 0):
        raise PlannerError("a corridor's half-width must be >= 0, its reach and weight > 0")
    row = np.zeros(GUARD_COLS)
    row[0] = GUARD_CORRIDOR
    row[1:4] = np.asarray(center, dtype=float)
    row[4:7] = a / n
    row[7], row[8], row[9] = reach_m, half_width_m, weight
    return row


def local_floor_row(center: Array, radius_m: float, z_min_m: float, weight: float) -> Array:
    """Guard row keeping evaluation poses within ``radius_m`` of ``center`` (3,) m at or above
    height ``z_min_m`` (m, base frame)."""
    row = np.zeros(GUARD_COLS)
    row[0] = GUARD_LOCAL_FLOOR
    row[1:4] = np.asarray(center, dtype=float)
    row[4], row[5], row[9] = radius_m, z_min_m, weight
    return row


@dataclass
class AvoidSet:
    """The poses an executor refused during one run, as growing ellipsoids.

    ``add`` either grows the region that already contains the refused pose (the optimiser
    stepped just outside it and met the same obstacle in joint space) or starts a new one.
    JSON-ready through :meth:`to_list`/:meth:`from_list`, so it is part of the loop state.
    """

    radius_m: float = 0.05
    radius_rad: float = 0.25
    rows: list[list[float]] = field(default_factory=list)

    def add(self, pose: Array) -> bool:
        """Avoid ``pose``; True when it grew an existing region rather than adding one."""
        pose = np.asarray(pose, dtype=float)
        for row in self.rows:
            r = np.asarray(row)
            d2 = np.sum((pose[:3] - r[1:4]) ** 2) / r[7] ** 2
            d2 += np.sum((pose[3:] - r[4:7]) ** 2) / r[8] ** 2
            if d2 < 1.0:
                row[7] *= AVOID_GROWTH
                row[8] *= AVOID_GROWTH
                return True
        self.rows.append(avoid_row(pose, self.radius_m, self.radius_rad).tolist())
        return False

    def array(self) -> Array:
        """The guard rows (K, 10)."""
        return np.asarray(self.rows, dtype=float).reshape(-1, GUARD_COLS)

    def to_list(self) -> list[list[float]]:
        """JSON-ready rows."""
        return [list(r) for r in self.rows]

    @classmethod
    def from_list(cls, rows: Any) -> AvoidSet:
        """Inverse of :meth:`to_list`."""
        return cls(rows=[list(map(float, r)) for r in rows or []])
