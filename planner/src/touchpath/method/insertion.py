"""Automatic control-point insertion (paper 4.5), followed literally.

For each interior control point p_i: the contacts within d_r of it form C'; for each contact
in C' the gradient gamma of its position cost g1^p at p_i is fitted by least squares over
the 27 points of a cube of half-side d_g centred on p_i; every pair of gradients gives the
inconsistency E of (27); E_i is the largest over pairs and E_max of (28) the largest over
control points. If E_max > E_th, a point is inserted at the midpoint of the segment before or
after p_imax: after it if (p_mid^c - p_imax) . u >= 0, u the path tangent at p_imax and p_mid^c
the midpoint of the two contact positions of the worst pair; before it otherwise. Its
orientation is the Euclidean mean of its two neighbours' (the paper's linear approximation
of slerp); with positions that makes the new point the 6-D mean of its neighbours.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray

from touchpath.method.contact import Contact
from touchpath.method.cost import WRENCH_EPS, g1_position
from touchpath.method.params import MethodParams
from touchpath.method.spline import tangent_at_knots

Array = NDArray[np.float64]

__all__ = [
    "InsertionDecision",
    "cube_grid",
    "decide_insertion",
    "inconsistency",
    "insert_control_point",
    "position_cost_gradient",
]

#: Gradients shorter than this (cost per metre) give no direction and are left out.
_GRADIENT_EPS = 1e-12


class InsertionDecision(NamedTuple):
    """Result of the insertion test of 4.5 on control points X."""

    insert: bool
    e_max: float  # E_max of (28); 0 when no pair of contacts is near any point
    control_index: int | None  # i_max, row of X
    pair: tuple[int, int] | None  # indices into the contact history of the worst pair
    new_index: int | None  # row the new point takes in the extended X
    side: Literal["forward", "backward"] | None
    new_point: Array | None  # (6,)


def cube_grid(half_side: float) -> Array:
    """The 27 offsets (27, 3), m, of a cube's centre, face centres, edges and corners."""
    return half_side * np.array(list(itertools.product((-1.0, 0.0, 1.0), repeat=3)))


def position_cost_gradient(p_i: Array, contact: Contact, params: MethodParams) -> Array:
    """Least-squares gradient gamma (3,) of g1^p of ``contact`` at p_i (3,), per metre,
    fitted to cost = a + gamma . (p - p_i) on the 27-point cube of half-side d_g."""
    offsets = cube_grid(params.d_g)  # (27, 3)
    values = g1_position(np.asarray(p_i, dtype=float) + offsets, contact, params)  # (27,)
    design = np.hstack([np.ones((27, 1)), offsets])  # (27, 4)
    coef, *_ = np.linalg.lstsq(design, values, rcond=None)
    out: Array = np.asarray(coef[1:], dtype=float)
    return out


def inconsistency(gamma_j: Array, gamma_k: Array) -> float:
    """E = (1 - cos angle(gamma_j, gamma_k)) / 2 of (27), in [0, 1]."""
    c = float(np.dot(gamma_j, gamma_k) / (np.linalg.norm(gamma_j) * np.linalg.norm(gamma_k)))
    return 0.5 * (1.0 - float(np.clip(c, -1.0, 1.0)))


def decide_insertion(
    X: Array, contacts: Sequence[Contact], params: MethodParams
) -> InsertionDecision:
    """Apply the test of 4.5 to control points X (N, 6) and the contact history."""
    X = np.asarray(X, dtype=float)
    best: tuple[float, int, tuple[int, int]] | None = None
    for i in range(1, X.shape[0] - 1):  # start and goal are never tested
        p_i = X[i, :3]
        near: list[tuple[int, Array]] = []
        for k, c in enumerate(contacts):
            if np.linalg.norm(c.force) < WRENCH_EPS:
                continue
            if np.linalg.norm(c.position - p_i) <= params.d_r:
                g = position_cost_gradient(p_i, c, params)
                if np.linalg.norm(g) > _GRADIENT_EPS:
                    near.append((k, g))
        for (j, gj), (k, gk) in itertools.combinations(near, 2):
            e = inconsistency(gj, gk)
            if best is None or e > best[0]:
                best = (e, i, (j, k))  # first maximum wins ties: deterministic
    if best is None:
        return InsertionDecision(False, 0.0, None, None, None, None, None)
    e_max, i_max, (j, k) = best
    if not e_max > params.e_th:
        return InsertionDecision(False, e_max, i_max, (j, k), None, None, None)
    p_mid_c = 0.5 * (contacts[j].position + contacts[k].position)
    u = tangent_at_knots(X)[i_max]
    if float(np.dot(p_mid_c - X[i_max, :3], u)) >= 0.0:
        side: Literal["forward", "backward"] = "forward"
        new_index = i_max + 1
        new_point = 0.5 * (X[i_max] + X[i_max + 1])
    else:
        side = "backward"
        new_index = i_max
        new_point = 0.5 * (X[i_max - 1] + X[i_max])
    return InsertionDecision(True, e_max, i_max, (j, k), new_index, side, new_point)


def insert_control_point(
    X: Array, X_init: Array, decision: InsertionDecision
) -> tuple[Array, Array]:
    """X and X_init (N + 1, 6) with the decided point inserted at ``decision.new_index``.

    The new point joins X_init unchanged, so G2 (22) holds it where it was inserted.
    """
    if not decision.insert or decision.new_index is None or decision.new_point is None:
        return np.asarray(X, dtype=float), np.asarray(X_init, dtype=float)
    at = decision.new_index
    return (
        np.insert(np.asarray(X, dtype=float), at, decision.new_point, axis=0),
        np.insert(np.asarray(X_init, dtype=float), at, decision.new_point, axis=0),
    )
