"""Nelder-Mead: the paper's settings, the initial simplex, and the lean twin of SciPy's."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import scipy.optimize

from touchpath.method import nelder_mead_jit
from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.cost_kernel import build_cost
from touchpath.method.optimizer import (
    LeanNelderMead,
    ScipyNelderMead,
    matlab_simplex,
    per_kind_simplex,
)
from touchpath.method.params import preset


def _line(n: int) -> np.ndarray:
    X = np.zeros((n, 6))
    X[:, 0] = np.linspace(0.0, 0.6, n)
    X[:, 2] = 0.3
    return X


def _check_paper_settings(maxfev: int, fatol: float, xatol: float, sim: np.ndarray) -> None:
    assert maxfev == 2000 * 2 and fatol == 1e-4 and xatol == 1e-4
    assert sim.shape == (13, 12)
    steps = np.diag(sim[1:] - sim[0])
    np.testing.assert_allclose(steps, [0.05] * 3 + [0.3] * 3 + [0.05] * 3 + [0.3] * 3)


def test_default_optimizer_gets_paper_budget_and_tolerances(monkeypatch) -> None:
    """correct() with default params runs the compiled Nelder-Mead on the compiled cost with
    maxfev = 2000 D, fatol = xatol = 1e-4 and a per-kind simplex (D = 2 via points), from
    each of its two starts (the path, and the path turned about the moment: section 18)."""
    calls: list[tuple[Any, ...]] = []
    real = nelder_mead_jit.nelder_mead

    def spy(simplex, maxfev, fatol, xatol, *args):
        calls.append((simplex, maxfev, fatol, xatol))
        return real(simplex, maxfev, fatol, xatol, *args)

    monkeypatch.setattr(nelder_mead_jit, "nelder_mead", spy)
    scipy_calls: list[Any] = []
    monkeypatch.setattr(scipy.optimize, "minimize", lambda *a, **k: scipy_calls.append(a))
    assert preset("part_extraction").optimizer == "jit"
    X = _line(4)
    c = Contact(np.r_[0.2, 0, 0.3, 0, 0, 0], [-10, 0, 0, 0, 0, 1.0])
    rep = correct(X, X, [c], preset("part_extraction"))
    assert len(calls) == 2 and not scipy_calls
    for sim, maxfev, fatol, xatol in calls:
        _check_paper_settings(maxfev, fatol, xatol, sim)
    assert rep.nfev <= 2 * 4000 and rep.cost_after < rep.cost_before


def test_nelder_mead_is_called_with_paper_budget_and_tolerances(monkeypatch) -> None:
    """With optimizer="scipy", correct() calls scipy.optimize.minimize(method="Nelder-Mead")
    with maxfev = 2000 D, fatol = xatol = 1e-4 and a per-kind initial simplex (D = 2), once
    per start (section 18: the path, and the path turned about the moment)."""
    calls: list[dict[str, Any]] = []
    real = scipy.optimize.minimize

    def spy(fun, x0, **kwargs):
        calls.append(kwargs)
        return real(fun, x0, **kwargs)

    monkeypatch.setattr(scipy.optimize, "minimize", spy)
    X = _line(4)
    c = Contact(np.r_[0.2, 0, 0.3, 0, 0, 0], [-10, 0, 0, 0, 0, 1.0])
    rep = correct(X, X, [c], preset("part_extraction", optimizer="scipy"))
    assert len(calls) == 2
    for kw in calls:
        assert kw["method"] == "Nelder-Mead"
        opts = kw["options"]
        _check_paper_settings(opts["maxfev"], opts["fatol"], opts["xatol"], opts["initial_simplex"])
    assert rep.nfev <= 2 * 4000 and rep.cost_after < rep.cost_before


def test_matlab_simplex_is_five_percent_or_tiny() -> None:
    """MATLAB's default simplex steps 5 % of non-zero components and 0.00025 for zeros."""
    z0 = np.array([0.3, 0.0, -0.2, 0.0, 0.0, 1.0])
    np.testing.assert_allclose(
        np.diag(matlab_simplex(z0)[1:] - z0), [0.015, 0.00025, -0.01, 0.00025, 0.00025, 0.05]
    )


def test_lean_nelder_mead_matches_scipy_step_for_step() -> None:
    """The lean Nelder-Mead returns SciPy's point, value and evaluation count."""
    rng = np.random.default_rng(5)
    X = _line(5)
    contacts = [Contact(np.r_[0.3, 0, 0.3, 0, 0, 0] + rng.normal(0, 0.03, 6), rng.normal(0, 5, 6))
                for _ in range(4)]  # fmt: skip
    cost = build_cost(X, contacts, preset("part_extraction"))
    sim = per_kind_simplex(cost.pack(X), 0.05, 0.3)
    a = ScipyNelderMead().minimize(cost, sim, maxfev=6000, fatol=1e-4, xatol=1e-4)
    b = LeanNelderMead().minimize(cost, sim, maxfev=6000, fatol=1e-4, xatol=1e-4)
    assert a.nfev == b.nfev and a.fun == b.fun
    np.testing.assert_array_equal(a.x, b.x)
    # and under a budget that runs out mid-iteration
    a = ScipyNelderMead().minimize(cost, sim, maxfev=77, fatol=1e-4, xatol=1e-4)
    b = LeanNelderMead().minimize(cost, sim, maxfev=77, fatol=1e-4, xatol=1e-4)
    assert a.nfev == b.nfev == 77 and a.fun == b.fun


@pytest.mark.parametrize("simplex", ["per_kind", "matlab"])
def test_moment_makes_the_via_point_turn_about_its_axis_only_with_per_kind_steps(
    simplex: str,
) -> None:
    """From a via point at zero orientation, one contact with a moment about z: with steps
    per variable kind the optimiser turns the point about z by more than b_psi; with MATLAB's
    default simplex it barely turns it at all (docs/method.md section 3's toy; one start, as
    the paper's: section 18's second start would turn it whatever the simplex)."""
    X = _line(3)
    contact = Contact(np.r_[0.3, 0, 0.3, 0, 0, 0], [-10, 0, 0, 0, 0, 2.0])
    params = preset("part_extraction", simplex=simplex, insertion=False, moment_start=False)
    r = correct(X, X, [contact], params).X[1, 3:]
    psi = float(np.linalg.norm(r))
    if simplex == "per_kind":
        assert psi > params.b_psi
        assert r[2] / psi > 0.95  # about +z, the moment's axis
    else:
        assert psi < 0.01


def test_lean_optimizer_is_chosen_by_parameter_and_gives_the_same_correction() -> None:
    """params.optimizer = "lean" runs LeanNelderMead, with the same corrected X as SciPy's."""
    X = _line(4)
    c = Contact(np.r_[0.2, 0, 0.3, 0, 0, 0], [-10, 0, 0, 0, 0, 1.0])
    a = correct(X, X, [c], preset("part_extraction", optimizer="scipy"))
    b = correct(X, X, [c], preset("part_extraction", optimizer="lean"))
    np.testing.assert_array_equal(a.X, b.X)
    assert a.nfev == b.nfev
