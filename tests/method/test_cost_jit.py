"""The compiled objective equals the NumPy kernel and the equations."""

from __future__ import annotations

import numpy as np
import pytest

from touchpath.method.contact import Contact
from touchpath.method.cost import reference_cost, reference_terms
from touchpath.method.cost_jit import build_jit_cost
from touchpath.method.cost_kernel import build_cost
from touchpath.method.errors import PlannerError
from touchpath.method.params import preset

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


# --- skipping pairs that cannot raise the max (9) --------------------------------------


def _path_and_params(preset_name: str, n: int = 5):
    """A straight taught path of n control points along x at z = 0.3 (0 to 0.8 m)."""
    X_init = np.zeros((n, 6))
    X_init[:, 0] = np.linspace(0.0, 0.8, n)
    X_init[:, 2] = 0.3
    return X_init, preset(preset_name)


def _contacts_near(rng: np.random.Generator, X_init: np.ndarray, count: int, spread: float):
    """``count`` contacts at random points of the path, offset N(0, spread) m in position and
    N(0, 0.3) rad in rotation, with random wrenches (every seventh without a moment, every
    eleventh without a force)."""
    out = []
    for k in range(count):
        s = rng.uniform(0.0, 0.8)
        pose = np.r_[s, 0.0, 0.3, 0.0, 0.0, 0.0]
        pose[:3] += rng.normal(0.0, spread, 3)
        pose[3:] += rng.normal(0.0, 0.3, 3)
        wrench = rng.normal(0.0, 10.0, 6)
        if k % 7 == 3:
            wrench[3:] = 0.0
        if k % 11 == 5:
            wrench[:3] = 0.0
        out.append(Contact(pose, wrench))
    return out


def _walk(rng: np.random.Generator, X_init: np.ndarray, steps: int):
    """Control points along a random walk from X_init (steps of 2 mm and 0.01 rad, some of
    5 cm and 0.3 rad), the way an optimiser's evaluations follow each other."""
    X = X_init.copy()
    for j in range(steps):
        big = j % 10 == 0
        X[1:-1] += rng.normal(0.0, [0.05 if big else 0.002] * 3 + [0.3 if big else 0.01] * 3,
                              X[1:-1].shape)  # fmt: skip
        yield X.copy()


@pytest.mark.parametrize("preset_name", PRESETS)
def test_compiled_cost_with_100_contacts_mostly_far_equals_kernel(preset_name: str) -> None:
    """100 contacts, 90 of them 1-3 m from the path (their pairs skipped) and 10 near it:
    the compiled L equals the kernel's to 1e-12 along a walk of evaluations, and equals,
    bit for bit, the compiled L that computes every pair."""
    rng = np.random.default_rng(13)
    X_init, params = _path_and_params(preset_name)
    contacts = _contacts_near(rng, X_init, 10, 0.05)
    for c in _contacts_near(rng, X_init, 90, 0.05):
        away = rng.normal(0.0, 1.0, 3)
        pose = c.pose.copy()
        pose[:3] += away / np.linalg.norm(away) * rng.uniform(1.0, 3.0)
        contacts.append(Contact(pose, c.wrench))
    kernel = build_cost(X_init, contacts, params)
    jit, every = build_jit_cost(X_init, contacts, params), build_jit_cost(X_init, contacts, params)
    jit.skip_mode, every.skip_mode = "always", "never"
    worst = 0.0
    for X in _walk(rng, X_init, 200):
        a, b, c = kernel(kernel.pack(X)), jit(jit.pack(X)), every(every.pack(X))
        assert b == c
        worst = max(worst, abs(a - b) / abs(a))
    assert worst < 1e-12


@pytest.mark.parametrize("preset_name", PRESETS)
def test_compiled_cost_with_100_contacts_all_near_equals_kernel(preset_name: str) -> None:
    """100 contacts all within a few centimetres of the path (few pairs can be skipped):
    the compiled L equals the kernel's to 1e-12 and the compiled L of every pair bit for
    bit, in every skipping mode."""
    rng = np.random.default_rng(14)
    X_init, params = _path_and_params(preset_name)
    contacts = _contacts_near(rng, X_init, 100, 0.03)
    kernel = build_cost(X_init, contacts, params)
    costs = {m: build_jit_cost(X_init, contacts, params) for m in ("never", "auto", "always")}
    for mode, cost in costs.items():
        cost.skip_mode = mode
    worst = 0.0
    for X in _walk(rng, X_init, 150):
        a = kernel(kernel.pack(X))
        b = {m: cost(cost.pack(X)) for m, cost in costs.items()}
        assert b["always"] == b["never"] == b["auto"]
        worst = max(worst, abs(a - b["always"]) / abs(a))
    assert worst < 1e-12


def test_skipping_pairs_keeps_the_cost_bit_for_bit() -> None:
    """Over random problems of 8-60 contacts (moment-free and force-free ones, a via point
    on a contact's pose, one 2 m across, rotation vectors past the fast sine's range, a NaN
    and an inf among the points), skipping pairs never changes L or G1 in the last bit,
    whether the evaluations walk or jump."""
    rng = np.random.default_rng(15)
    for trial in range(24):
        X_init, params = _path_and_params(PRESETS[trial % 3], int(rng.integers(3, 9)))
        contacts = _contacts_near(rng, X_init, int(rng.integers(8, 61)), 0.1)
        jit, every = (build_jit_cost(X_init, contacts, params) for _ in range(2))
        jit.skip_mode, every.skip_mode = "always", "never"
        points = list(_walk(rng, X_init, 30))
        points[3] = points[3].copy()
        points[3][1] = contacts[0].pose
        points[5] = points[5].copy()
        points[5][1, 1] += 2.0
        points[7] = points[7].copy()
        points[7][1, 3:] = [1e17, -1.0, 0.3]
        points[9] = points[9].copy()
        points[9][1, 0] = np.nan
        points[11] = points[11].copy()
        points[11][-2, 4] = np.inf
        for X in points + points[::-3]:
            z = jit.pack(X)
            a, b = jit(z), every(z)
            assert a == b or (np.isnan(a) and np.isnan(b))
            ga, gb = jit.terms(z)[0], every.terms(z)[0]
            assert ga == gb or (np.isnan(ga) and np.isnan(gb))


def test_contact_bounds_hold_inside_their_region() -> None:
    """The bound of each contact over a block's region (skip_jit._refresh) is at least the
    g1 the pair loops compute at every pose inside the region: random blocks of 8 poses
    (spread from 0.1 mm to 10 cm, 10 urad to 1 rad), random contacts near and far, random
    parameters, then poses moved within the region."""
    from scipy.spatial.transform import Rotation

    from touchpath.method.jit_layout import _BLOCK, _P_ORIENT, _T_ROWS
    from touchpath.method.pairs_jit import _fill_pose_rows
    from touchpath.method.skip_jit import _REG_DP, _REG_DR, _inside, _pair, _refresh

    rng = np.random.default_rng(16)
    checked = 0
    for trial in range(150):
        params = preset(PRESETS[trial % 3])
        if trial % 4 == 0:
            params = params.replace(
                a_v=rng.uniform(1, 20), b_v=rng.uniform(0, 1), a_psi=rng.uniform(1, 40),
                b_psi=rng.uniform(0, 0.5), a_p=rng.uniform(1, 30), b_p=rng.uniform(0, 0.3),
                sigma_p=rng.uniform(0.01, 0.5), beta_p=rng.uniform(0, 0.2),
                gamma_p=rng.uniform(0.01, 0.3), w1_o=rng.uniform(0.1, 3), w1_p=rng.uniform(0.1, 3),
            )  # fmt: skip
        centre, rot = rng.normal(0, 0.3, 3), rng.normal(0, 0.5, 3)
        contacts = []
        for k in range(12):
            near = rng.random() < 0.6
            pose = np.r_[centre + rng.normal(0, 0.05 if near else 0.4, 3),
                         rot + rng.normal(0, 0.05 if near else 1.0, 3)]  # fmt: skip
            if k == 4:
                pose[3:] = rot  # psi ~ 0 over the block
            wrench = rng.normal(0, 10, 6)
            wrench[3:] *= 1e-4 if k == 5 else 1.0
            wrench[3:] *= 0.0 if k % 6 == 1 else 1.0
            wrench[:3] *= 0.0 if k % 6 == 2 else 1.0
            contacts.append(Contact(pose, wrench))
        X_init, _ = _path_and_params("part_extraction", 3)
        jit = build_jit_cost(X_init, contacts, params)
        orient = jit.prm[_P_ORIENT] != 0.0
        P = jit.scratch
        nb = P.shape[1] // _BLOCK
        CT, UB = jit.bnd[:_T_ROWS], jit.bnd[_T_ROWS : _T_ROWS + nb]
        REG = jit.bnd[_T_ROWS + nb : _T_ROWS + 2 * nb]
        pos = centre + rng.normal(0, 0.05, 3) + rng.normal(0, 10 ** rng.uniform(-4, -1), (8, 3))
        rv = rot + rng.normal(0, 10 ** rng.uniform(-5, 0), (8, 3))
        for sub in range(4):
            moved = Rotation.from_rotvec(rng.normal(0, 0.5 * _REG_DR, (8, 3)))
            P[:6] = 0.0
            P[0:3, :8] = (pos + (rng.uniform(-0.5, 0.5, (8, 3)) * _REG_DP if sub else 0)).T
            P[3:6, :8] = (moved * Rotation.from_rotvec(rv)).as_rotvec().T if sub else rv.T
            _fill_pose_rows(P.shape[1], P, orient)
            if sub == 0:
                _refresh(P, 0, 8, 0, REG, UB, CT, jit.prm, orient, jit.n_contacts)
            if not _inside(P, 0, 8, REG[0]):
                continue
            for c in range(jit.n_contacts):
                P[10] = 0.0
                _pair(P, jit.C, c, jit.prm, 0, P.shape[1], orient)
                assert P[10, :8].max() <= UB[0, c]
                checked += 1
    assert checked > 3000


def test_skip_mode_is_validated() -> None:
    """skip_mode takes "never", "auto" (the default) or "always"."""
    X_init, params = _path_and_params("part_extraction")
    jit = build_jit_cost(X_init, _contacts_near(np.random.default_rng(0), X_init, 9, 0.1), params)
    assert jit.skip_mode == "auto"
    jit.skip_mode = "never"
    assert jit.skip_mode == "never"
    with pytest.raises(PlannerError):
        jit.skip_mode = "sometimes"
