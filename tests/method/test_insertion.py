"""Control-point insertion (4.5): conflicting contacts add one point on the tangent's side."""

from __future__ import annotations

import numpy as np
import pytest

from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.insertion import (
    decide_insertion,
    inconsistency,
    insert_control_point,
    position_cost_gradient,
)
from touchpath.method.params import preset

P = preset("part_extraction")  # d_r = 0.1, d_g = 0.01, E_th = 0.5


def _line() -> np.ndarray:
    X = np.zeros((3, 6))
    X[:, 0] = [0.0, 0.3, 0.6]
    X[:, 2] = 0.3
    X[1, 5] = 0.2
    X[2, 5] = 0.4
    return X


def _pair(dx: float) -> list[Contact]:
    """Two contacts 5 cm below and above the via point, shifted dx along the path, each
    pushing towards the via point: the one below up, the one above down."""
    below = Contact([0.3 + dx, 0, 0.25, 0, 0, 0], [0, 0, 10, 0, 0, 0])
    above = Contact([0.3 + dx, 0, 0.35, 0, 0, 0], [0, 0, -10, 0, 0, 0])
    return [below, above]


def test_gradient_points_against_the_force_where_the_bump_falls() -> None:
    """Above a contact pushing up, its position cost falls along +f: gradient is along -f."""
    g = position_cost_gradient(np.array([0.3, 0, 0.3]), _pair(0.0)[0], P)
    assert g[2] < 0 and abs(g[0]) < 1e-9 and abs(g[1]) < 1e-9


def test_e_is_zero_half_and_one_for_0_90_180_degrees() -> None:
    """E of (27) is 0, 1/2, 1 for parallel, orthogonal and opposite gradients."""
    x, y = np.array([1.0, 0, 0]), np.array([0, 2.0, 0])
    assert inconsistency(x, 3 * x) == pytest.approx(0.0)
    assert inconsistency(x, y) == pytest.approx(0.5)
    assert inconsistency(x, -x) == pytest.approx(1.0)


@pytest.mark.parametrize(("dx", "side", "index"), [(0.005, "forward", 2), (-0.005, "backward", 1)])
def test_opposing_forces_near_a_via_point_insert_one_point_on_the_tangent_side(
    dx: float, side: str, index: int
) -> None:
    """Opposing contacts ahead of (behind) the via point insert the mid point of the next
    (previous) segment, with the Euclidean mean orientation, into X and X_init."""
    X = _line()
    d = decide_insertion(X, _pair(dx), P)
    assert d.insert and d.e_max > 0.8 and d.control_index == 1
    assert d.side == side and d.new_index == index
    X2, Xi2 = insert_control_point(X, X.copy(), d)
    assert X2.shape == (4, 6) and Xi2.shape == (4, 6)
    neighbours = (X[1], X[2]) if side == "forward" else (X[0], X[1])
    np.testing.assert_allclose(X2[index], 0.5 * (neighbours[0] + neighbours[1]))
    np.testing.assert_allclose(Xi2[index], X2[index])


def test_consistent_contacts_insert_nothing() -> None:
    """Contacts pushing the same way near the via point give E ~ 0 and no insertion."""
    below = [
        Contact([0.305, 0, 0.25, 0, 0, 0], [0, 0, 10, 0, 0, 0]),
        Contact([0.295, 0.01, 0.26, 0, 0, 0], [0, 1, 10, 0, 0, 0]),
    ]
    d = decide_insertion(_line(), below, P)
    assert not d.insert and d.e_max < 0.25


def test_contacts_beyond_d_r_are_ignored() -> None:
    """Opposing contacts farther than d_r from every interior point insert nothing."""
    far = [Contact(c.pose + np.r_[0, 0.5, 0, 0, 0, 0], c.wrench) for c in _pair(0.0)]
    assert not decide_insertion(_line(), far, P).insert


def test_a_correction_inserts_at_most_one_point() -> None:
    """Even with conflicting pairs at two via points, one correction adds one point."""
    X = np.zeros((4, 6))
    X[:, 0] = [0.0, 0.2, 0.4, 0.6]
    X[:, 2] = 0.3
    contacts = []
    for x in (0.2, 0.4):
        contacts += [
            Contact([x + 0.005, 0, 0.25, 0, 0, 0], [0, 0, 10, 0, 0, 0]),
            Contact([x + 0.005, 0, 0.35, 0, 0, 0], [0, 0, -10, 0, 0, 0]),
        ]
    # A heavy G2 keeps the via points where they are, so both conflicts persist.
    rep = correct(X, X, contacts, P.replace(alpha=(1, 1e6, 10, 5), maxfev_per_dof=100))
    assert rep.inserted and rep.X.shape == (5, 6) and rep.X_init.shape == (5, 6)
