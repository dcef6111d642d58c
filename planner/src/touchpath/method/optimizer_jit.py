"""Nelder-Mead compiled together with the compiled objective of :mod:`touchpath.method.cost_jit`.

:class:`JitNelderMead` runs SciPy's Nelder-Mead (``scipy.optimize.minimize(method=
"Nelder-Mead")`` with ``adaptive=False``) step for step inside one numba function that
evaluates :func:`touchpath.method.objective_jit.jit_cost` directly, with no Python call per
evaluation:

* coefficients rho = 1, chi = 2, psi = 0.5, sigma = 0.5, and SciPy's arithmetic for each
  trial point (``(1 + rho) xbar - rho x_n`` and so on, ``xbar`` the row sum of the n best
  vertices in order, divided by n);
* the simplex sorted by value after the initial evaluations and after every iteration (an
  index array, the vertices staying in place);
* the stopping test ``max|sim[1:] - sim[0]| <= xatol and max|f[0] - f[1:]| <= fatol``
  before each iteration, and the budget counted as SciPy's wrapper does: an evaluation
  that would be the (maxfev + 1)-th is not made, the rest of that iteration is dropped (a
  shrink already under way keeps its moved vertices with their old values, as in SciPy),
  the iteration is not counted and the loop ends;
* ``converged`` when the stopping test ended the loop (SciPy's ``success``).

Ties in the sort are broken by the vertex's place before the sort (a stable sort). NumPy's
``argsort`` does the same for arrays of up to 16 values (insertion sort) and makes no
promise above; exact ties between distinct vertices do not occur on the stored problems
(a test checks nfev and x against SciPy on every one).

The compiled loop itself is :func:`touchpath.method.nelder_mead_jit.nelder_mead`. numba's cache
is invalidated by a change to the file that defines a function, and a cached function
carries the compiled code of what it calls, so a Nelder-Mead cached from its own file would
keep running an objective since edited: :mod:`touchpath.method.jit_cache` stamps the cache of
all the objective's files with one hash of them all.

An objective that is not a :class:`touchpath.method.cost_jit.JitCost` (the baseline's, which calls a
Python IK) is refused: :func:`touchpath.method.optimizer.make_optimizer` gives the baseline
:class:`touchpath.method.optimizer.LeanNelderMead`, the same algorithm on a Python callable.

Importing this module needs :func:`touchpath.method.jit_target.configure` to have run.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from touchpath.method import nelder_mead_jit, objective_jit
from touchpath.method.cost_jit import JitCost
from touchpath.method.errors import PlannerError
from touchpath.method.optimizer import Backend, OptimResult

Array = NDArray[np.float64]

__all__ = ["JitNelderMead", "jit_compile_stats"]


class JitNelderMead:
    """SciPy's Nelder-Mead compiled with the compiled objective (module docstring);
    an :class:`touchpath.method.optimizer.Optimizer` of the "compiled" backend: ``fun`` must be
    a :class:`touchpath.method.cost_jit.JitCost` (anything else raises PlannerError)."""

    backend: Backend = "compiled"

    def minimize(
        self,
        fun: Callable[[Array], float],
        simplex: Array,
        *,
        maxfev: int,
        fatol: float,
        xatol: float,
    ) -> OptimResult:
        """Minimise ``fun`` from ``simplex`` (n+1, n) within ``maxfev`` evaluations."""
        if not isinstance(fun, JitCost):
            raise PlannerError(
                f"JitNelderMead runs the compiled objective (JitCost), got {type(fun).__name__}; "
                "a Python objective needs a 'numpy' optimiser (LeanNelderMead, ScipyNelderMead)"
            )
        sim = np.ascontiguousarray(simplex, dtype=float)
        if sim.shape != (fun.n_free + 1, fun.n_free):
            raise ValueError(f"simplex must be ({fun.n_free + 1}, {fun.n_free}), got {sim.shape}")
        x, f, nfev, nit, conv = nelder_mead_jit.nelder_mead(
            sim, int(maxfev), float(fatol), float(xatol), *fun.args
        )
        return OptimResult(np.asarray(x), float(f), int(nfev), int(nit), bool(conv))


def jit_compile_stats() -> dict[str, int]:
    """How many of the compiled functions' signatures numba has compiled and how many it
    loaded from its cache in this process (``compiled`` grows when the cache missed)."""
    funcs: list[Any] = [
        nelder_mead_jit.nelder_mead,
        objective_jit.jit_cost,
        objective_jit.jit_terms,
    ]
    hits = sum(sum(f.stats.cache_hits.values()) for f in funcs)
    misses = sum(sum(f.stats.cache_misses.values()) for f in funcs)
    return {"loaded": int(hits), "compiled": int(misses)}
