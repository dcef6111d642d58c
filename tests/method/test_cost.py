"""The objective's terms behave as the paper describes; the fast kernel equals the equations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from touchpath.method.contact import Contact
from touchpath.method.cost import (
    G2,
    G3,
    G4,
    g1_orientation,
    g1_position,
    h_p,
    reference_cost,
    reference_terms,
    weight_matrix,
)
from touchpath.method.cost_kernel import build_cost, quat_conj_right_matrices, rotvec_to_quat
from touchpath.method.params import preset

P = preset("part_extraction")  # beta_p = gamma_p = 0.1, sigma_p = 0.05
PC = np.array([0.3, 0.0, 0.3])
F_HAT = np.array([0.0, 0.0, 1.0])  # the obstacle lies below (towards -f)
E_PERP = np.array([1.0, 0.0, 0.0])


def _contact(force=(0, 0, 10.0), moment=(0, 0, 0.0), rotvec=(0, 0, 0.0), pos=PC) -> Contact:
    return Contact(np.r_[pos, rotvec], np.r_[force, moment])


def _g1p(points: np.ndarray) -> np.ndarray:
    return g1_position(np.atleast_2d(points), _contact(), P)


def test_g1p_is_one_at_contact_and_vanishes_gamma_along_the_force() -> None:
    """g1^p = 1 at the contact, decreases along +f and is 0 from gamma_p on."""
    s = np.array([0.0, 0.025, 0.05, 0.075, 0.0999, 0.1, 0.2])
    g = _g1p(PC + s[:, None] * F_HAT)
    assert g[0] == pytest.approx(1.0)
    assert np.all(np.diff(g[:5]) < 0)
    assert g[2] == pytest.approx(np.exp(1 - 1 / 0.75))  # b(1/2)
    np.testing.assert_array_equal(g[5:], 0.0)


def test_g1p_is_flat_over_beta_behind_the_contact_then_falls() -> None:
    """Behind the contact (towards the obstacle) g1^p stays 1 over beta_p, then falls to 0
    over gamma_p."""
    s = -np.array([0.0, 0.03, 0.06, 0.1, 0.15, 0.2, 0.25])
    g = _g1p(PC + s[:, None] * F_HAT)
    np.testing.assert_allclose(g[:4], 1.0)
    assert 0 < g[4] < 1
    np.testing.assert_array_equal(g[5:], 0.0)


def test_g1p_spreads_sigma_across_the_force() -> None:
    """Across the force g1^p is a Gaussian of width sigma_p: exp(-1) at sigma_p, symmetric."""
    g = _g1p(PC + np.array([[1.0], [-1.0], [2.0]]) * P.sigma_p * E_PERP)
    np.testing.assert_allclose(g, [np.exp(-1), np.exp(-1), np.exp(-4)], rtol=1e-12)


def test_rotation_about_the_moment_costs_less_than_about_an_orthogonal_axis() -> None:
    """For a contact with moment n, turning about n lowers g1^r clearly more than turning by
    the same angle about an axis orthogonal to n."""
    c = _contact(force=(-10, 0, 0), moment=(0, 0, 2.0))
    angle = 0.5
    poses = np.array([np.r_[PC, 0, 0, angle], np.r_[PC, angle, 0, 0], np.r_[PC, 0, angle, 0]])
    g = g1_orientation(poses, c, P)
    hp = h_p(np.zeros(1), P.a_p, P.b_p)[0]
    assert g[0] < g[1] - 0.5 * hp and g[0] < g[2] - 0.5 * hp
    # and the sense matters: turning about -n is as bad as about an orthogonal axis
    assert g1_orientation(np.r_[PC, 0, 0, -angle][None], c, P)[0] > g[1]


def test_orientation_axis_is_in_the_base_frame_even_from_a_turned_contact() -> None:
    """From a contact orientation r^c, a further turn about the base-frame moment axis
    (Rot(r^q) = Rot(delta) Rot(r^c)) is the cheap one."""
    r_c = np.array([0.4, -0.3, 0.2])
    c = _contact(force=(-10, 0, 0), moment=(0, 0, 2.0), rotvec=r_c)
    about_n = (Rotation.from_rotvec([0, 0, 0.5]) * Rotation.from_rotvec(r_c)).as_rotvec()
    about_x = (Rotation.from_rotvec([0.5, 0, 0]) * Rotation.from_rotvec(r_c)).as_rotvec()
    g = g1_orientation(np.array([np.r_[PC, about_n], np.r_[PC, about_x]]), c, P)
    assert g[0] < g[1] - 0.3


def test_h_p_is_high_near_the_contact_and_low_half_a_metre_away() -> None:
    """h^p (18, sign corrected) is large near the contact and small 0.5 m away."""
    near, far = h_p(np.array([0.0, 0.5]), P.a_p, P.b_p)
    assert near > 0.5 and far < 0.05


def test_zero_wrench_contact_contributes_nothing() -> None:
    """A contact with no force and no moment adds no G1 anywhere."""
    X = np.zeros((3, 6))
    X[:, 0] = [0, 0.3, 0.6]
    X[:, 2] = 0.3
    c = _contact(force=(0, 0, 0), moment=(0, 0, 0))
    assert reference_terms(X, X, [c], P)[0] == 0.0
    assert build_cost(X, [c], P).terms(build_cost(X, [c], P).pack(X))[0] == 0.0


def test_g2_g3_g4_equal_hand_computed_values() -> None:
    """G2 (22), G3 (23), G4 (24)-(26) on a three-point example with W = diag(2,2,2,.5,.5,.5)."""
    W = weight_matrix(2.0, 0.5)
    X = np.array([[0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 1], [3, 0, 0, 0, 0, 0]], dtype=float)
    X_init = np.array([[0, 0, 0, 0, 0, 0], [1, 1, 0, 0, 0, 0], [3, 0, 0, 0, 0, 0]], dtype=float)
    assert G2(X, X_init, W) == pytest.approx(2 * 1 + 0.5 * 1)  # via point only
    # d_12 = 2*1 + 0.5*1 = 2.5, d_23 = 2*4 + 0.5*1 = 8.5, d_ave = 5.5
    assert G4(X, W) == pytest.approx(3.0 + 3.0)
    x_q = np.array([[0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 1], [1, 2, 0, 0, 0, 1]], dtype=float)
    assert G3(x_q, W) == pytest.approx((2 + 0.5) + 2 * 4)


def test_g3_of_a_uniform_straight_path() -> None:
    """For a uniformly parametrised straight path of length l, G3 = w_p l^2 / (N_q - 1)."""
    X = np.zeros((4, 6))
    X[:, 0] = np.linspace(0, 0.9, 4)
    g = reference_terms(X, X, [], P)
    assert g[2] == pytest.approx(P.w_p * 0.81 / (P.n_q - 1))
    assert g[1] == 0.0 and g[3] == pytest.approx(0.0, abs=1e-12)


def test_quaternion_right_product_matrices_match_scipy() -> None:
    """q @ M equals the quaternion product q (x) conj(c) that SciPy computes."""
    rng = np.random.default_rng(3)
    rq, rc = rng.normal(size=(7, 3)), rng.normal(size=(4, 3))
    M = quat_conj_right_matrices(rotvec_to_quat(rc))
    got = np.einsum("qa,abk->qkb", rotvec_to_quat(rq), M)  # (7, 4, 4)
    for k in range(4):
        ref = (Rotation.from_rotvec(rq) * Rotation.from_rotvec(rc[k]).inv()).as_quat()
        same = np.minimum(np.abs(got[:, k] - ref).max(axis=1), np.abs(got[:, k] + ref).max(axis=1))
        assert same.max() < 1e-12
    np.testing.assert_allclose(
        rotvec_to_quat(np.array([[1e-7, 0, 0], [0, 0, 0]])),
        Rotation.from_rotvec([[1e-7, 0, 0], [0, 0, 0]]).as_quat(),
        atol=1e-15,
    )


def _random_problem(rng: np.random.Generator):
    n = int(rng.integers(3, 9))
    params = preset(["part_box_unloading", "yarn_cone_removal", "part_extraction"][n % 3])
    X_init = np.zeros((n, 6))
    X_init[:, 0] = np.linspace(0.0, 0.8, n)
    X_init[:, 2] = 0.3
    X_init[1:-1] += rng.normal(0, [0.03] * 3 + [0.2] * 3, (n - 2, 6))
    contacts = []
    for k in range(int(rng.integers(1, 7))):
        u = int(rng.integers(1, n - 1))
        pose = X_init[u] + rng.normal(0, [0.05] * 3 + [0.3] * 3)
        wrench = rng.normal(0, 10, 6)
        if k == 1:
            wrench[3:] = 0.0  # a contact with no moment
        contacts.append(Contact(pose, wrench))
    return X_init, contacts, params


def test_fast_cost_equals_reference_at_1000_random_points() -> None:
    """The vectorised kernel and the direct transcription agree to 1e-9 relative at 1,000
    random control-point sets over random problems (N = 3..8, 1..6 contacts)."""
    rng = np.random.default_rng(2026)
    worst = 0.0
    for _ in range(50):
        X_init, contacts, params = _random_problem(rng)
        cost = build_cost(X_init, contacts, params)
        for j in range(20):
            X = X_init.copy()
            X[1:-1] += rng.normal(0, [0.05] * 3 + [0.4] * 3, X[1:-1].shape)
            if j == 0:  # a via point exactly at a contact pose: psi = 0, undefined axis
                X[1] = contacts[0].pose
            fast = cost(cost.pack(X))
            ref = reference_cost(X, X_init, contacts, params)
            worst = max(worst, abs(fast - ref) / max(abs(ref), 1e-300))
    assert worst < 1e-9


def test_fast_terms_each_equal_their_equations() -> None:
    """G1..G4 of the kernel equal (8), (22), (23), (24) one by one, and L is their
    alpha-weighted sum."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        X_init, contacts, params = _random_problem(rng)
        cost = build_cost(X_init, contacts, params)
        X = X_init.copy()
        X[1:-1] += rng.normal(0, [0.05] * 3 + [0.4] * 3, X[1:-1].shape)
        z = cost.pack(X)
        fast, ref = cost.terms(z), reference_terms(X, X_init, contacts, params)
        np.testing.assert_allclose(fast, ref, rtol=1e-9, atol=1e-12)
        total = sum(a * g for a, g in zip(params.alpha, ref, strict=True))
        assert cost(z) == pytest.approx(total, rel=1e-9)
