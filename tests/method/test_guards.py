"""Guards (touchpath.method.guards) and their compiled rows in touchpath.method.objective_jit:
avoided poses, reach sphere and floor as penalties the optimiser sees, zero where the path
keeps clear."""

from __future__ import annotations

import json
from collections.abc import Callable

import numpy as np
import pytest
from numpy.typing import NDArray

from touchpath.bench.kinematic_scenes import wall_scene
from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.cost_jit import JitCost, build_jit_cost
from touchpath.method.guards import (
    AVOID_GROWTH,
    AVOID_WEIGHT,
    GUARD_COLS,
    AvoidSet,
    avoid_row,
    check_guards,
    corridor_row,
    floor_row,
    guard_penalty,
    local_floor_row,
    no_guards,
    reach_row,
)
from touchpath.method.objective_jit import guard_total
from touchpath.method.optimizer import LeanNelderMead, Optimizer, OptimResult, initial_simplex
from touchpath.method.optimizer_jit import JitNelderMead
from touchpath.method.params import MethodParams, preset
from touchpath.method.spline import evaluate
from touchpath.method.workspace import (
    PLANNING_MARGIN_M,
    Workspace,
    WorkspaceGuard,
    guard_rows,
    path_violation,
)

Array = NDArray[np.float64]
PE = preset("part_extraction")
PBU = preset("part_box_unloading")


def _wall_problem() -> tuple[Array, list[Contact]]:
    """Four control points along +x at 0.3 m, pressed back along -x by a wall at 0.2 m."""
    X = np.zeros((4, 6))
    X[:, 0] = np.linspace(0.0, 0.6, 4)
    X[:, 2] = 0.3
    return X, [Contact(np.r_[0.2, 0, 0.3, 0, 0, 0], np.r_[-10, 0, 0, 0, 0, 1.0])]


_STEP = np.tile([0.05] * 3 + [0.3] * 3, 2)  # a random step of the wall problem's z (12,)


def _random_guards(rng: np.random.Generator, poses: Array) -> Array:
    """Avoid rows centred near some poses, reach spheres that some poses leave, floors that
    some poses are below and corridors that some poses leave: every kind contributes."""
    rows = []
    for _ in range(4):
        r_p, r_o = rng.uniform(0.03, 0.2), rng.uniform(0.1, 0.6)
        offset = rng.normal(0.0, 0.2, 6) * np.r_[[r_p] * 3, [r_o] * 3]
        centre = poses[rng.integers(len(poses))] + offset
        rows.append(avoid_row(centre, r_p, r_o, rng.uniform(1.0, 200.0)))
    for _ in range(2):
        centre = poses[:, :3].mean(axis=0) + rng.normal(0.0, 0.05, 3)
        dist = np.linalg.norm(poses[:, :3] - centre, axis=1)
        radius = float(np.quantile(dist, rng.uniform(0.2, 0.8)))
        rows.append(reach_row(centre, radius, rng.uniform(1.0, 1e3)))
    z_lo, z_hi = poses[:, 2].min(), poses[:, 2].max()
    for _ in range(2):
        rows.append(floor_row(rng.uniform(z_lo, z_hi), rng.uniform(1.0, 1e3)))
    for _ in range(2):
        centre = poses[rng.integers(len(poses)), :3]
        radius = float(rng.uniform(0.1, 0.3))
        rows.append(local_floor_row(centre, radius, float(centre[2]) + 0.05, rng.uniform(1.0, 1e3)))
    for _ in range(2):
        centre = poses[rng.integers(len(poses)), :3] + rng.normal(0.0, 0.01, 3)
        axis = rng.normal(0.0, 1.0, 3)
        half, reach = float(rng.uniform(0.0, 0.02)), float(rng.uniform(0.05, 0.3))
        rows.append(corridor_row(centre, axis, half, reach, rng.uniform(1.0, 1e3)))
    return np.vstack(rows)


def _squared_distance(poses: Array, row: Array) -> Array:
    """d^2 of every pose (M, 6) to the avoid row's ellipsoid."""
    dp = np.sum((poses[:, :3] - row[1:4]) ** 2, axis=1) / row[7] ** 2
    return dp + np.sum((poses[:, 3:] - row[4:7]) ** 2, axis=1) / row[8] ** 2


@pytest.mark.parametrize("seed", range(10))
def test_compiled_guard_penalty_equals_the_numpy_reference(seed: int) -> None:
    """guard_total over random poses and random avoid/reach/floor/local-floor rows equals
    guard_penalty to 1e-12 relative, with each kind of row contributing."""
    rng = np.random.default_rng(seed)
    poses = rng.normal([0.4, 0.0, 0.3, 0, 0, 0], [0.1, 0.1, 0.1, 0.5, 0.5, 0.5], (101, 6))
    G = _random_guards(rng, poses)
    rows_of_poses = np.ascontiguousarray(poses.T)  # the compiled objective's layout (6, M)
    for row in G:  # each row alone, and all rows together
        one = row[None, :]
        ref = guard_penalty(poses, one)
        assert ref > 0.0
        assert guard_total(len(poses), rows_of_poses, one) == pytest.approx(ref, rel=1e-12)
    total = guard_total(len(poses), rows_of_poses, G)
    assert total == pytest.approx(guard_penalty(poses, G), rel=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_jit_cost_guard_term_equals_the_numpy_reference_on_its_evaluation_poses(seed: int) -> None:
    """JitCost.guard(z) equals guard_penalty of the path's evaluation poses, and the guarded
    L(z) exceeds the unguarded one by exactly that (to 1e-12)."""
    rng = np.random.default_rng(100 + seed)
    X, contacts = _wall_problem()
    plain = build_jit_cost(X, contacts, PE)
    z = plain.pack(X) + rng.normal(0.0, 1.0, plain.n_free) * _STEP
    G = _random_guards(rng, plain.poses(z))
    guarded = build_jit_cost(X, contacts, PE, G)
    ref = guard_penalty(guarded.poses(z), G)
    assert ref > 0.0
    assert guarded.guard(z) == pytest.approx(ref, rel=1e-12)
    assert guarded(z) - plain(z) == pytest.approx(ref, rel=1e-9)
    assert plain.guard(z) == 0.0


def _clear_guards() -> Array:
    """One row of each kind, all far from anything the wall problem's optimiser visits."""
    return np.vstack(
        [
            avoid_row(np.array([5.0, 5.0, 5.0, 0.0, 0.0, 0.0]), 0.05, 0.25),
            reach_row(np.zeros(3), 50.0, 1e3),
            floor_row(-50.0, 1e3),
            local_floor_row(np.zeros(3), 50.0, -50.0, 1e3),
            corridor_row(np.zeros(3), np.array([0.0, 0.0, 1.0]), 50.0, 50.0, 1e3),
        ]
    )


def test_guards_the_path_keeps_clear_of_cost_exactly_nothing() -> None:
    """With every evaluation pose outside the avoided ellipsoid, inside the reach sphere, above
    the floors and within the corridor, the penalty is exactly 0 and L(z) is bit-equal to the
    unguarded L(z)."""
    rng = np.random.default_rng(7)
    X, contacts = _wall_problem()
    plain = build_jit_cost(X, contacts, PE)
    guarded = build_jit_cost(X, contacts, PE, _clear_guards())
    for _ in range(20):
        z = plain.pack(X) + rng.normal(0.0, 1.0, plain.n_free) * _STEP
        assert guard_penalty(guarded.poses(z), guarded.G) == 0.0
        assert guarded.guard(z) == 0.0
        assert guarded(z) == plain(z)


def test_nelder_mead_with_clear_guards_takes_exactly_the_unguarded_steps() -> None:
    """JitNelderMead on a JitCost with guards that never bind gives bit-equal x, value,
    evaluations and iterations to the run without guards."""
    X, contacts = _wall_problem()
    plain = build_jit_cost(X, contacts, PE)
    guarded = plain.with_guards(_clear_guards())
    assert guarded.G.shape == (5, GUARD_COLS)
    sim = initial_simplex(plain.pack(X), PE)
    p = PE.replace(maxfev_per_dof=2 * PE.maxfev_per_dof)  # two via points
    a = _minimize(JitNelderMead(), plain, sim, p)
    b = _minimize(JitNelderMead(), guarded, sim, p)
    assert (a.nfev, a.nit, a.converged, a.fun) == (b.nfev, b.nit, b.converged, b.fun)
    np.testing.assert_array_equal(a.x, b.x)


def test_correction_with_clear_guards_equals_the_papers_correction() -> None:
    """correct() with guard rows that never bind returns bit-for-bit the paper's path."""
    X0, executor = wall_scene()
    contact = executor.follow(X0, 1).contact
    assert contact is not None
    plain = correct(X0, X0, [contact], PE)
    guarded = correct(X0, X0, [contact], PE, guards=_clear_guards())
    np.testing.assert_array_equal(guarded.X, plain.X)
    assert (guarded.nfev, guarded.cost_after) == (plain.nfev, plain.cost_after)


def test_correction_leaves_an_avoided_pose_its_unguarded_optimum_passes_through() -> None:
    """The wall scene's first correction lifts the path over the wall; avoiding the pose at
    the top of that lift, the guarded correction's whole path lies outside the ellipsoid
    (and still clears the wall)."""
    X0, executor = wall_scene()
    contact = executor.follow(X0, 1).contact
    assert contact is not None
    plain = correct(X0, X0, [contact], PE, insertion=False)
    top = evaluate(plain.X, PE.n_q)[PE.n_q // 2]
    row = avoid_row(top, 0.05, 0.25)
    assert _squared_distance(evaluate(plain.X, PE.n_q), row).min() == 0.0  # passes through
    guarded = correct(X0, X0, [contact], PE, guards=row[None, :], insertion=False)
    poses = evaluate(guarded.X, PE.n_q)
    assert _squared_distance(poses, row).min() >= 1.0
    assert guard_penalty(poses, row[None, :]) == 0.0
    assert _squared_distance(evaluate(guarded.X, 2001), row).min() >= 1.0  # between them too
    assert executor.follow(guarded.X, 2).reached


def test_avoided_pose_costs_the_full_weight_at_its_centre_and_nothing_at_its_surface() -> None:
    """One evaluation pose at the avoided pose costs AVOID_WEIGHT; just past the ellipsoid's
    surface (in position or in rotation) and beyond, 0; just inside, a vanishing amount (the
    penalty is continuous); halfway in, w (1 - 1/4)^2."""
    centre = np.array([0.3, 0.1, 0.2, 0.1, -0.2, 0.3])
    G = avoid_row(centre, 0.05, 0.25)[None, :]
    assert guard_penalty(centre[None, :], G) == AVOID_WEIGHT
    on_p = centre + np.array(
        [0.0500001, 0, 0, 0, 0, 0]
    )  # just outside, past the rounding of p - p_a
    on_r = centre + np.array([0, 0, 0, 0, 0.2500001, 0])
    beyond = centre + np.array([0, 0.04, 0, 0.2, 0, 0])  # d^2 = 0.64 + 0.64 > 1
    assert guard_penalty(np.vstack([on_p, on_r, beyond]), G) == 0.0
    inside_p = centre + np.array([0.0499, 0, 0, 0, 0, 0])
    assert 0.0 < guard_penalty(inside_p[None, :], G) < 1e-3 * AVOID_WEIGHT
    half = centre + np.array([0.025, 0, 0, 0, 0, 0])
    assert guard_penalty(half[None, :], G) == pytest.approx(AVOID_WEIGHT * 0.75**2, rel=1e-12)


def test_reach_and_floor_cost_their_weight_per_metre_outside() -> None:
    """A pose 0.1 m beyond a reach sphere costs 0.1 w; 0.2 m below a floor, 0.2 w; inside
    and above, nothing."""
    reach = reach_row(np.array([0.0, 0.0, 0.1]), 0.5, 1e3)[None, :]
    floor = floor_row(0.05, 10.0)[None, :]
    out = np.array([[0.6, 0.0, 0.1, 0, 0, 0]])
    inside = np.array([[0.3, 0.2, 0.1, 0, 0, 0]])
    below = np.array([[0.3, 0.2, -0.15, 0, 0, 0]])
    assert guard_penalty(out, reach) == pytest.approx(100.0, rel=1e-12)
    assert guard_penalty(inside, reach) == 0.0
    assert guard_penalty(below, floor) == pytest.approx(2.0, rel=1e-12)
    assert guard_penalty(inside, floor) == 0.0


def test_corridor_costs_its_weight_per_metre_beyond_its_half_width_near_its_axis() -> None:
    """On the axis line a pose 3 cm from the centre of a corridor 1 cm wide each side costs
    0.02 w; within the half-width nothing; half its reach off the axis, 3/4 of that; beyond
    its reach nothing, however far outside along the axis."""
    row = corridor_row(np.array([0.4, 0.0, 0.3]), np.array([2.0, 0.0, 0.0]), 0.01, 0.2, 1e3)
    G = row[None, :]
    assert row[4:7] == pytest.approx([1.0, 0.0, 0.0])
    on_axis = np.array([[0.43, 0.0, 0.3, 0, 0, 0]])
    assert guard_penalty(on_axis, G) == pytest.approx(20.0, rel=1e-12)
    assert guard_penalty(np.array([[0.391, 0.0, 0.3, 0, 0, 0]]), G) == 0.0
    half_off = np.array([[0.37, 0.1, 0.3, 0, 0, 0]])
    assert guard_penalty(half_off, G) == pytest.approx(20.0 * 0.75, rel=1e-12)
    assert guard_penalty(np.array([[0.9, 0.2, 0.3, 0, 0, 0]]), G) == 0.0
    compiled = guard_total(1, np.ascontiguousarray(half_off.T), G)
    assert compiled == pytest.approx(15.0, rel=1e-12)
    with pytest.raises(ValueError):
        corridor_row(np.zeros(3), np.zeros(3), 0.01, 0.2, 1.0)
    with pytest.raises(ValueError):
        corridor_row(np.zeros(3), np.ones(3), -0.01, 0.2, 1.0)


def test_guards_of_an_unknown_kind_are_refused_not_read_as_a_floor() -> None:
    """A row whose kind is none of the known ones is an error in the NumPy reference and when
    the compiled objective is built (it used to fall into the floor branch)."""
    X, contacts = _wall_problem()
    bad = floor_row(0.0, 1.0)
    bad[0] = 9.0
    with pytest.raises(ValueError, match="unknown guard kind"):
        guard_penalty(np.zeros((1, 6)), bad[None, :])
    with pytest.raises(ValueError, match="unknown guard kind"):
        check_guards(bad[None, :])
    with pytest.raises(ValueError, match="unknown guard kind"):
        JitCost(X, contacts, PE, bad[None, :])
    no_reach = corridor_row(np.zeros(3), np.ones(3), 0.01, 0.2, 1.0)
    no_reach[7] = 0.0
    with pytest.raises(ValueError, match="reach"):
        check_guards(no_reach[None, :])


def test_jit_cost_refuses_malformed_guards_and_with_guards_adds_rows() -> None:
    """Guards of the wrong width or with NaN are refused; with_guards keeps the existing rows
    and appends the new ones; no_guards is the empty (0, 10) array."""
    X, contacts = _wall_problem()
    assert no_guards().shape == (0, GUARD_COLS)
    with pytest.raises(ValueError):
        JitCost(X, contacts, PE, np.zeros((1, 9)))
    bad = floor_row(0.0, 1.0)
    bad[3] = np.nan
    with pytest.raises(ValueError):
        JitCost(X, contacts, PE, bad[None, :])
    one = build_jit_cost(X, contacts, PE, floor_row(0.0, 1.0)[None, :])
    two = one.with_guards(reach_row(np.zeros(3), 1.0, 1.0))
    np.testing.assert_array_equal(two.G, np.vstack([one.G, reach_row(np.zeros(3), 1.0, 1.0)]))
    np.testing.assert_array_equal(two.unpack(two.pack(X)), X)


def test_avoid_set_grows_the_region_containing_a_repeated_refusal() -> None:
    """A refused pose inside an avoided region multiplies that region's radii by
    AVOID_GROWTH (no new region); a pose outside every region starts a new one."""
    avoid = AvoidSet()
    first = np.array([0.4, 0.0, 0.3, 0.0, 0.0, 0.0])
    assert avoid.add(first) is False
    assert len(avoid.rows) == 1
    near = first + np.array([0.03, 0, 0, 0, 0.1, 0])  # d^2 = 0.36 + 0.16 < 1
    assert avoid.add(near) is True
    assert len(avoid.rows) == 1
    np.testing.assert_array_equal(avoid.array()[0, 1:7], first)  # the centre stays
    assert avoid.array()[0, 7] == pytest.approx(avoid.radius_m * AVOID_GROWTH)
    assert avoid.array()[0, 8] == pytest.approx(avoid.radius_rad * AVOID_GROWTH)
    # 0.07 m away: outside the first radius (0.05 m), inside the grown one (0.08 m)
    assert avoid.add(first + np.array([0, 0.07, 0, 0, 0, 0])) is True
    assert avoid.array()[0, 7] == pytest.approx(avoid.radius_m * AVOID_GROWTH**2)
    far = first + np.array([0.5, 0, 0, 0, 0, 0])
    assert avoid.add(far) is False
    assert len(avoid.rows) == 2
    np.testing.assert_array_equal(avoid.array()[1], avoid_row(far, 0.05, 0.25))
    # the grown region is what the objective sees: 0.1 m away it still costs something
    probe = (first + np.array([0, 0.1, 0, 0, 0, 0]))[None, :]
    assert guard_penalty(probe, avoid.array()[:1]) > 0.0
    assert guard_penalty(probe, avoid_row(first, 0.05, 0.25)[None, :]) == 0.0


def test_avoid_set_round_trips_through_json_and_keeps_behaving_the_same() -> None:
    """to_list/from_list through JSON keep the rows bit-for-bit, and the restored set grows
    and adds regions exactly as the original does."""
    avoid = AvoidSet()
    rng = np.random.default_rng(3)
    for pose in rng.normal(0.0, [0.1] * 3 + [0.5] * 3, (6, 6)):
        avoid.add(pose)
    avoid.add(np.asarray(avoid.rows[0][1:7]) + 1e-3)
    back = AvoidSet.from_list(json.loads(json.dumps(avoid.to_list())))
    np.testing.assert_array_equal(back.array(), avoid.array())
    for pose in [np.asarray(avoid.rows[1][1:7]), np.full(6, 3.0)]:
        assert back.add(pose) == avoid.add(pose)
    np.testing.assert_array_equal(back.array(), avoid.array())
    assert AvoidSet.from_list(None).array().shape == (0, GUARD_COLS)


def test_avoid_row_refuses_bad_poses_and_radii() -> None:
    """An avoided pose must be 6 finite numbers with positive radii and weight."""
    with pytest.raises(ValueError):
        avoid_row(np.zeros(3), 0.05, 0.25)
    with pytest.raises(ValueError):
        avoid_row(np.full(6, np.inf), 0.05, 0.25)
    with pytest.raises(ValueError):
        avoid_row(np.zeros(6), 0.0, 0.25)


def _floor_case() -> tuple[Array, list[Contact]]:
    """A path 0.12 m above a floor, pressed from above (the plain optimum dips below it)."""
    X = np.array([[0.4, -0.3, 0.12, 0, 0, 0], [0.4, 0.0, 0.12, 0, 0, 0], [0.4, 0.3, 0.12, 0, 0, 0]])
    return X, [Contact(pose=X[1], wrench=np.r_[0, 0, -10.0, 0, 0, 0])]


class _MustNotRun:
    """A fallback optimiser that fails the test when called."""

    def minimize(
        self,
        fun: Callable[[Array], float],
        simplex: Array,
        *,
        maxfev: int,
        fatol: float,
        xatol: float,
    ) -> OptimResult:
        raise AssertionError("the Python fallback ran; the compiled guards should have")


def _minimize(
    opt: Optimizer, fun: Callable[[Array], float], sim: Array, p: MethodParams
) -> OptimResult:
    """``opt`` on ``fun`` from ``sim`` with the budget and tolerances of a one-via-point path."""
    return opt.minimize(fun, sim, maxfev=p.maxfev_per_dof, fatol=p.fatol, xatol=p.xatol)


def test_workspace_guard_on_a_jit_cost_runs_the_compiled_guards() -> None:
    """WorkspaceGuard around JitNelderMead on a JitCost re-optimises with the workspace as
    compiled guard rows (not the Python fallback): the optimum lies inside the workspace,
    equals JitNelderMead on cost.with_guards(guard_rows(workspace)), its value is the
    unguarded L there, and nfev counts both runs."""
    X, contacts = _floor_case()
    ws = Workspace(
        center=(0.0, 0.0, 0.106), radius_m=0.95, z_min_m=0.05, margin_m=PLANNING_MARGIN_M
    )
    cost = build_jit_cost(X, contacts, PBU)
    sim = initial_simplex(cost.pack(X), PBU)
    guard = WorkspaceGuard(ws, inner=JitNelderMead(), fallback=_MustNotRun())
    res = _minimize(guard, cost, sim, PBU)
    assert guard.engaged == 1
    first = _minimize(JitNelderMead(), cost, sim, PBU)
    assert path_violation(ws, cost.unpack(first.x)) > 0.0  # the paper's optimum leaves it
    again = _minimize(JitNelderMead(), cost.with_guards(guard_rows(ws)), sim, PBU)
    np.testing.assert_array_equal(res.x, again.x)
    assert res.nfev == first.nfev + again.nfev
    assert res.fun == cost(res.x)
    path = evaluate(cost.unpack(res.x), 201)
    assert path[:, 2].min() >= ws.z_min_m
    assert path_violation(ws, cost.unpack(res.x)) < 1e-6  # inside the 2 cm margin, to rounding


def test_workspace_guard_on_a_python_cost_still_uses_the_fallback() -> None:
    """A cost without with_guards (a plain callable with unpack) is guarded by the Python
    fallback, which also ends inside the workspace."""
    X, contacts = _floor_case()
    ws = Workspace(
        center=(0.0, 0.0, 0.106), radius_m=0.95, z_min_m=0.05, margin_m=PLANNING_MARGIN_M
    )
    jit = build_jit_cost(X, contacts, PBU)

    class PlainCost:
        unpack = staticmethod(jit.unpack)

        def __call__(self, z: Array) -> float:
            return jit(z)

    sim = initial_simplex(jit.pack(X), PBU)
    guard = WorkspaceGuard(ws, inner=LeanNelderMead())
    res = _minimize(guard, PlainCost(), sim, PBU)
    assert guard.engaged == 1
    assert evaluate(jit.unpack(res.x), 201)[:, 2].min() >= ws.z_min_m
