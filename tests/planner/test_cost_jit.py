"""The compiled objective equals the NumPy kernel and the equations."""

from __future__ import annotations

import numpy as np
import pytest

from planner.contact import Contact
from planner.cost import reference_cost, reference_terms
from planner.cost_jit import build_jit_cost
from planner.cost_kernel import build_cost
from planner.errors import PlannerError
from planner.params import preset

PRESETS = ["part_box_unloading", "yarn_cone_removal", "part_extraction"]


def _random_problem(rng: np.random.Generator):
    """N = 3..8, 1..7 contacts; contact 1 has no moment, contact 2 no force."""
    n = int(rng.integers(3, 9))
    params = preset(PRESETS[n % 3])
    X_init = np.zeros((n, 6))
    X_init[:, 0] = np.linspace(0.0, 0.8, n)
    X_init[:, 2] = 0.3
    X_init[1:-1] += rng.normal(0, [0.03] * 3 + [0.2] * 3, (n - 2, 6))
    contacts = []
    for k in range(int(rng.integers(1, 8))):
        u = int(rng.integers(1, n - 1))
        pose = X_init[u] + rng.normal(0, [0.05] * 3 + [0.3] * 3)
        wrench = rng.normal(0, 10, 6)
        if k == 1:
            wrench[3:] = 0.0  # no moment: no orientation term
        if k == 2:
            wrench[:3] = 0.0  # no force: no position term
        contacts.append(Contact(pose, wrench))
    return X_init, contacts, params


def _points(rng: np.random.Generator, X_init: np.ndarray, contacts: list[Contact]):
    for j in range(20):
        X = X_init.copy()
        X[1:-1] += rng.normal(0, [0.05] * 3 + [0.4] * 3, X[1:-1].shape)
        if j == 0:  # a via point turned exactly as a contact: psi < 1e-6, no axis
            X[1, 3:] = contacts[0].rotvec
        if j == 1:  # a via point 2 m across: Gaussian exponent below the floor
            X[1, 1] += 2.0
        yield X


def test_compiled_cost_equals_kernel_at_1000_random_points() -> None:
    """The compiled L equals cost_kernel's to 1e-12 relative at 1,000 random points over
    random problems, with moment-free and force-free contacts, psi = 0 and floored
    exponents among them."""
    rng = np.random.default_rng(2026)
    worst, count = 0.0, 0
    for _ in range(50):
        X_init, contacts, params = _random_problem(rng)
        kernel, jit = build_cost(X_init, contacts, params), build_jit_cost(X_init, contacts, params)
        for X in _points(rng, X_init, contacts):
            a, b = kernel(kernel.pack(X)), jit(jit.pack(X))
            worst = max(worst, abs(a - b) / abs(a))
            count += 1
    assert count == 1000
    assert worst < 1e-12


def test_compiled_terms_equal_their_equations() -> None:
    """G1..G4 of the compiled cost equal the reference's (8), (22)-(24) to 1e-12."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        X_init, contacts, params = _random_problem(rng)
        jit = build_jit_cost(X_init, contacts, params)
        X = X_init.copy()
        X[1:-1] += rng.normal(0, [0.05] * 3 + [0.4] * 3, X[1:-1].shape)
        got, ref = jit.terms(jit.pack(X)), reference_terms(X, X_init, contacts, params)
        np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-15)


def test_compiled_cost_is_exact_at_a_contact_pose() -> None:
    """At a via point exactly on a contact pose (z_o = 0, psi = 0) the compiled L equals
    the reference to 1e-12; the kernel's expanded |p - p^c|^2 only holds 1e-9 there."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        X_init, contacts, params = _random_problem(rng)
        X = X_init.copy()
        X[1] = contacts[0].pose
        jit, kernel = build_jit_cost(X_init, contacts, params), build_cost(X_init, contacts, params)
        ref = reference_cost(X, X_init, contacts, params)
        assert jit(jit.pack(X)) == pytest.approx(ref, rel=1e-12)
        assert kernel(kernel.pack(X)) == pytest.approx(ref, rel=1e-9)


def test_compiled_cost_without_contacts_or_wrench_is_the_shape_terms() -> None:
    """With no contacts, or only wrench-free ones, G1 is 0 and L = a2 G2 + a3 G3 + a4 G4."""
    rng = np.random.default_rng(1)
    X_init, _, params = _random_problem(rng)
    X = X_init.copy()
    X[1:-1] += 0.01
    for contacts in ([], [Contact(X_init[1], np.zeros(6))]):
        jit = build_jit_cost(X_init, contacts, params)
        g = jit.terms(jit.pack(X))
        assert g[0] == 0.0
        assert jit(jit.pack(X)) == pytest.approx(reference_cost(X, X_init, [], params), rel=1e-12)


def test_compiled_cost_packs_like_the_kernel_and_rejects_bad_shapes() -> None:
    """pack/unpack/poses match the kernel's; a wrong z or X_init shape is a PlannerError."""
    rng = np.random.default_rng(2)
    X_init, contacts, params = _random_problem(rng)
    jit, kernel = build_jit_cost(X_init, contacts, params), build_cost(X_init, contacts, params)
    z = jit.pack(X_init)
    np.testing.assert_array_equal(z, kernel.pack(X_init))
    np.testing.assert_array_equal(jit.unpack(z), X_init)
    np.testing.assert_allclose(jit.poses(z), kernel.poses(z), rtol=0, atol=1e-15)
    with pytest.raises(PlannerError):
        jit(z[:-1])
    with pytest.raises(PlannerError):
        build_jit_cost(X_init[:2], contacts, params)


def test_compiled_cost_equals_kernel_for_rotation_vectors_beyond_the_fast_sine() -> None:
    """Rotation vectors past the fast sine's exact range (|r| / 2 > SINCOS_MAX_ARG; at 1e17
    rad its reduction is wrong even with FMA) go to the C library's sine and cosine: the
    compiled G1 still equals the kernel's to 1e-12."""
    rng = np.random.default_rng(8)
    for _ in range(5):
        X_init, contacts, params = _random_problem(rng)
        params = preset("yarn_cone_removal")  # orientation terms on
        X = X_init.copy()
        X[1, 3:] = [1e17, -1.0, 0.3]
        kernel, jit = build_cost(X_init, contacts, params), build_jit_cost(X_init, contacts, params)
        # G1 alone: G2 of a 1e17 rad rotation vector would hide it
        a, b = kernel.terms(kernel.pack(X))[0], jit.terms(jit.pack(X))[0]
        assert np.isfinite(b) and a > 0.0
        assert b == pytest.approx(a, rel=1e-12)
