"""The compiled Nelder-Mead takes SciPy's steps and is the default of correct()."""

from __future__ import annotations

import numpy as np
import pytest

from touchpath.bench.optimizer import load_cases
from touchpath.method.contact import Contact, contacts_from_json
from touchpath.method.correction import correct
from touchpath.method.cost_jit import build_jit_cost
from touchpath.method.cost_kernel import build_cost
from touchpath.method.errors import PlannerError
from touchpath.method.optimizer import (
    LeanNelderMead,
    ScipyNelderMead,
    initial_simplex,
    make_optimizer,
    per_kind_simplex,
)
from touchpath.method.optimizer_jit import JitNelderMead
from touchpath.method.params import preset


def _case(case):
    params = preset(case["preset"], **case.get("overrides", {}))
    X_init, X = np.array(case["X_init"]), np.array(case["X"])
    contacts = contacts_from_json(case["contacts"])
    jit = build_jit_cost(X_init, contacts, params)
    z0 = jit.pack(X)
    settings = dict(
        maxfev=params.maxfev_per_dof * (z0.size // 6), fatol=params.fatol, xatol=params.xatol
    )
    return X_init, contacts, params, jit, initial_simplex(z0, params), settings


@pytest.mark.parametrize("name", [c["name"] for c in load_cases()])
def test_compiled_nelder_mead_matches_scipy_on_the_bench_cases(name: str) -> None:
    """On each stored case, compiled Nelder-Mead on the compiled cost gives SciPy's nfev,
    nit and value (SciPy on the same cost, called from Python); x too, except where the
    final simplex holds vertices of exactly equal value: NumPy's argsort (AVX-512, not
    stable) and our stable sort may then name a different one of them first."""
    (case,) = [c for c in load_cases() if c["name"] == name]
    X_init, contacts, params, jit, sim, settings = _case(case)
    a = ScipyNelderMead().minimize(lambda z: jit(z), sim, **settings)
    b = JitNelderMead().minimize(jit, sim, **settings)
    assert (a.nfev, a.nit, a.converged) == (b.nfev, b.nit, b.converged)
    assert a.fun == b.fun
    if np.abs(a.x - b.x).max() > 1e-9:  # a tie: both points have the minimum value
        assert jit(a.x) == jit(b.x) == b.fun
        assert np.abs(a.x - b.x).max() <= params.xatol
    # against SciPy on the NumPy kernel (the reference path): the same budget spent and
    # the same optimum; the cost's last-digit differences may steer the path elsewhere
    kernel = build_cost(X_init, contacts, params)
    c = ScipyNelderMead().minimize(kernel, sim, **settings)
    assert c.nfev == b.nfev
    assert b.fun == pytest.approx(c.fun, rel=1e-9, abs=1e-6)
    if name != "wall_n3_c1":
        np.testing.assert_allclose(b.x, c.x, rtol=0, atol=1e-9)


def test_compiled_nelder_mead_counts_the_budget_as_scipy() -> None:
    """When maxfev runs out inside an iteration (any of reflection, expansion, contraction,
    shrink), the compiled Nelder-Mead stops where SciPy does, with the same point."""
    (case,) = [c for c in load_cases() if c["name"] == "slot_n5_c6"]
    _, _, _, jit, sim, _ = _case(case)
    for maxfev in [1, 13, 25, 26, 77, 78, 79, 80, 150, 151, 152, 153, 300]:
        a = ScipyNelderMead().minimize(lambda z: jit(z), sim, maxfev=maxfev, fatol=1e-4, xatol=1e-4)
        b = JitNelderMead().minimize(jit, sim, maxfev=maxfev, fatol=1e-4, xatol=1e-4)
        assert (a.nfev, a.nit, a.converged, a.fun) == (b.nfev, b.nit, b.converged, b.fun)
        np.testing.assert_array_equal(a.x, b.x)


def test_compiled_nelder_mead_refuses_a_python_callable() -> None:
    """A plain Python objective is an error for the compiled optimiser (no silent Python
    fallback); LeanNelderMead, the same steps in Python, minimises it."""
    sim = per_kind_simplex(np.zeros(6), 0.05, 0.3)

    def fun(z: np.ndarray) -> float:
        return float(np.sum((z - np.arange(6) * 0.1) ** 2))

    with pytest.raises(PlannerError, match="JitCost"):
        JitNelderMead().minimize(fun, sim, maxfev=3000, fatol=1e-8, xatol=1e-8)
    b = LeanNelderMead().minimize(fun, sim, maxfev=3000, fatol=1e-8, xatol=1e-8)
    np.testing.assert_allclose(b.x, np.arange(6) * 0.1, atol=1e-4)


def test_jit_is_the_default_and_scipy_and_lean_stay_selectable() -> None:
    """params.optimizer defaults to "jit"; "scipy" and "lean" pick the Python optimisers;
    each declares its backend; for the baseline "jit" names LeanNelderMead."""
    assert isinstance(make_optimizer(preset("part_extraction")), JitNelderMead)
    assert make_optimizer(preset("part_extraction")).backend == "compiled"
    assert isinstance(make_optimizer(preset("part_extraction"), "baseline"), LeanNelderMead)
    assert make_optimizer(preset("part_extraction", optimizer="scipy")).backend == "numpy"
    assert isinstance(make_optimizer(preset("part_extraction", optimizer="scipy")), ScipyNelderMead)
    assert isinstance(make_optimizer(preset("part_extraction", optimizer="lean")), LeanNelderMead)


def test_default_correction_is_scipys_nelder_mead_on_the_compiled_cost() -> None:
    """correct() with default params gives the nfev, cost and positions of SciPy's
    Nelder-Mead on the compiled objective; the NumPy kernel differs in the last digits,
    which here steers Nelder-Mead elsewhere (both converge, the compiled run lower)."""
    X = np.zeros((4, 6))
    X[:, 0] = np.linspace(0.0, 0.6, 4)
    X[:, 2] = 0.3
    c = Contact(np.r_[0.2, 0, 0.3, 0, 0, 0], [-10, 0, 0, 0, 0, 1.0])
    # The paper's full step from its one start: the optimiser's own optimum (sections 17, 18 off).
    params = preset("part_extraction", insertion=False, limit_turn_step=False, moment_start=False)
    rep = correct(X, X, [c], params)
    jit = build_jit_cost(X, [c], params)
    res = ScipyNelderMead().minimize(
        lambda z: jit(z),
        initial_simplex(jit.pack(X), params),
        maxfev=2000 * 2,
        fatol=1e-4,
        xatol=1e-4,
    )
    assert (rep.nfev, rep.nit, rep.converged) == (res.nfev, res.nit, res.converged)
    assert rep.cost_after == res.fun
    # Vertices of exactly equal value occur here (the problem is symmetric in rx and ry
    # to the last bit); NumPy's argsort (AVX-512, not stable) and our stable sort order
    # them differently, so the two runs are mirror images in (rx, ry): same evaluations,
    # same value, same positions.
    np.testing.assert_allclose(rep.X[:, :3], jit.unpack(res.x)[:, :3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(rep.X, jit.unpack(res.x), rtol=0, atol=1e-3)
    assert jit(jit.pack(rep.X)) == res.fun
    ref = correct(X, X, [c], params.replace(optimizer="scipy"))
    assert ref.converged and rep.converged and rep.cost_after < ref.cost_after


def test_baseline_with_default_params_runs_its_python_cost() -> None:
    """method="baseline" (a Python IK in its cost) works with the default optimiser and
    gives the same correction as with SciPy's."""
    X = np.zeros((3, 6))
    X[:, 0] = [0.0, 0.3, 0.6]

    def ik(poses: np.ndarray) -> np.ndarray:
        return np.asarray(poses)[:, :3] * 2.0  # a toy "joint space"

    c = Contact(np.r_[0.3, 0, 0, 0, 0, 0], [0, 0, 10.0, 0, 0, 0], joint_positions=[0.6, 0, 0])
    params = preset("part_box_unloading", maxfev_per_dof=300)
    a = correct(X, X, [c], params, method="baseline", ik=ik)
    b = correct(X, X, [c], params.replace(optimizer="scipy"), method="baseline", ik=ik)
    assert a.nfev == b.nfev
    np.testing.assert_array_equal(a.X, b.X)
    with pytest.raises(PlannerError, match="no compiled form"):
        correct(X, X, [c], params, method="baseline", ik=ik, optimizer=JitNelderMead())
