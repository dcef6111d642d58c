"""Nelder-Mead compiled together with the compiled objective of :mod:`planner.cost_jit`.

:class:`JitNelderMead` runs SciPy's Nelder-Mead (``scipy.optimize.minimize(method=
"Nelder-Mead")`` with ``adaptive=False``) step for step inside one numba function that
evaluates :func:`planner.cost_jit.jit_cost` directly, with no Python call per evaluation:

* coefficients rho = 1, chi = 2, psi = 0.5, sigma = 0.5, and SciPy's arithmetic for each
  trial point (``(1 + rho) xbar - rho x_n`` and so on, ``xbar`` the row sum of the n best
  vertices in order, divided by n);
* the simplex sorted by value after the initial evaluations and after every iteration;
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

An objective that is not a :class:`planner.cost_jit.JitCost` (the baseline's, which calls a
Python IK) goes through :class:`planner.optimizer.LeanNelderMead`, the same algorithm on a
Python callable.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from planner.cost_jit import JitCost, jit_cost
from planner.optimizer import LeanNelderMead, OptimResult

Array = NDArray[np.float64]

__all__ = ["JitNelderMead", "jit_compile_stats"]


@numba.njit(cache=True)
def _less(a: float, b: float) -> bool:
    """a before b in NumPy's sort order (NaN last)."""
    return a < b or (b != b and a == a)


@numba.njit(cache=True)
def _sort_simplex(sim: Array, fsim: Array, order: NDArray[np.int64], tmp: Array) -> None:
    """Sort the vertices by value, in place; stable (insertion sort of the indices)."""
    m = fsim.shape[0]
    for i in range(m):
        order[i] = i
    for i in range(1, m):
        o = order[i]
        v = fsim[o]
        j = i
        while j > 0 and _less(v, fsim[order[j - 1]]):
            order[j] = order[j - 1]
            j -= 1
        order[j] = o
    n = sim.shape[1]
    for i in range(m):
        tmp[i, n] = fsim[order[i]]
        for k in range(n):
            tmp[i, k] = sim[order[i], k]
    for i in range(m):
        fsim[i] = tmp[i, n]
        for k in range(n):
            sim[i, k] = tmp[i, k]


@numba.njit(cache=True)
def _converged(sim: Array, fsim: Array, fatol: float, xatol: float) -> bool:
    """SciPy's test: max|sim[1:] - sim[0]| <= xatol and max|f[0] - f[1:]| <= fatol (a NaN
    in either maximum fails it, as with np.max)."""
    m, n = sim.shape
    dx = 0.0
    for i in range(1, m):
        for k in range(n):
            d = abs(sim[i, k] - sim[0, k])
            if not d <= dx:  # also takes a NaN
                dx = d
    if not dx <= xatol:
        return False
    df = 0.0
    for i in range(1, m):
        d = abs(fsim[0] - fsim[i])
        if not d <= df:
            df = d
    return df <= fatol


@numba.njit(cache=True)
def _nelder_mead(
    simplex: Array,
    maxfev: int,
    fatol: float,
    xatol: float,
    X: Array,
    B: Array,
    z_init: Array,
    C: Array,
    prm: Array,
    xq: Array,
    scratch: Array,
) -> tuple[Array, float, int, int, bool]:
    """SciPy's Nelder-Mead on jit_cost(., X, B, z_init, C, prm, xq, scratch); returns
    (x, fun, nfev, nit, converged)."""
    rho, chi, psi, sigma = 1.0, 2.0, 0.5, 0.5
    sim = simplex.copy()
    m, n = sim.shape
    fsim = np.full(m, np.inf)
    order = np.empty(m, dtype=np.int64)
    tmp = np.empty((m, n + 1))
    xbar = np.empty(n)
    xr = np.empty(n)
    xe = np.empty(n)
    xc = np.empty(n)
    nfev = 0
    for k in range(m):
        if nfev >= maxfev:
            break
        nfev += 1
        fsim[k] = jit_cost(sim[k], X, B, z_init, C, prm, xq, scratch)
    _sort_simplex(sim, fsim, order, tmp)
    nit = 1
    converged = False
    while nfev < maxfev:
        if _converged(sim, fsim, fatol, xatol):
            converged = True
            break
        for k in range(n):
            acc = 0.0
            for i in range(n):  # np.add.reduce(sim[:-1], 0): rows in order
                acc += sim[i, k]
            xbar[k] = acc / n
        for k in range(n):
            xr[k] = (1 + rho) * xbar[k] - rho * sim[-1, k]
        nfev += 1  # nfev < maxfev here
        fxr = jit_cost(xr, X, B, z_init, C, prm, xq, scratch)
        spent = False
        shrink = False
        if fxr < fsim[0]:
            for k in range(n):
                xe[k] = (1 + rho * chi) * xbar[k] - rho * chi * sim[-1, k]
            if nfev >= maxfev:
                spent = True
            else:
                nfev += 1
                fxe = jit_cost(xe, X, B, z_init, C, prm, xq, scratch)
                if fxe < fxr:
                    sim[-1] = xe
                    fsim[-1] = fxe
                else:
                    sim[-1] = xr
                    fsim[-1] = fxr
        elif fxr < fsim[-2]:
            sim[-1] = xr
            fsim[-1] = fxr
        elif fxr < fsim[-1]:
            for k in range(n):
                xc[k] = (1 + psi * rho) * xbar[k] - psi * rho * sim[-1, k]
            if nfev >= maxfev:
                spent = True
            else:
                nfev += 1
                fxc = jit_cost(xc, X, B, z_init, C, prm, xq, scratch)
                if fxc <= fxr:
                    sim[-1] = xc
                    fsim[-1] = fxc
                else:
                    shrink = True
        else:
            for k in range(n):
                xc[k] = (1 - psi) * xbar[k] + psi * sim[-1, k]
            if nfev >= maxfev:
                spent = True
            else:
                nfev += 1
                fxcc = jit_cost(xc, X, B, z_init, C, prm, xq, scratch)
                if fxcc < fsim[-1]:
                    sim[-1] = xc
                    fsim[-1] = fxcc
                else:
                    shrink = True
        if shrink:
            for j in range(1, m):
                for k in range(n):
                    sim[j, k] = sim[0, k] + sigma * (sim[j, k] - sim[0, k])
                if nfev >= maxfev:
                    spent = True
                    break
                nfev += 1
                fsim[j] = jit_cost(sim[j], X, B, z_init, C, prm, xq, scratch)
        if not spent:
            nit += 1
        _sort_simplex(sim, fsim, order, tmp)
    fun = fsim[0]  # np.min(fsim): NaN if any is NaN
    for i in range(1, m):
        if fsim[i] != fsim[i]:
            fun = fsim[i]
            break
        fun = min(fun, fsim[i])
    return sim[0].copy(), fun, nfev, nit, converged


class JitNelderMead:
    """SciPy's Nelder-Mead compiled with the compiled objective (module docstring);
    an :class:`planner.optimizer.Optimizer`. A ``fun`` that is not a
    :class:`planner.cost_jit.JitCost` is minimised by :class:`LeanNelderMead` instead."""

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
            return LeanNelderMead().minimize(fun, simplex, maxfev=maxfev, fatol=fatol, xatol=xatol)
        sim = np.ascontiguousarray(simplex, dtype=float)
        if sim.shape != (fun.n_free + 1, fun.n_free):
            raise ValueError(f"simplex must be ({fun.n_free + 1}, {fun.n_free}), got {sim.shape}")
        x, f, nfev, nit, conv = _nelder_mead(
            sim, int(maxfev), float(fatol), float(xatol), *fun.args
        )
        return OptimResult(np.asarray(x), float(f), int(nfev), int(nit), bool(conv))


def jit_compile_stats() -> dict[str, int]:
    """How many of the compiled functions' signatures numba has compiled and how many it
    loaded from its cache in this process (``compiled`` grows when the cache missed)."""
    from planner import cost_jit

    funcs: list[Any] = [_nelder_mead, _sort_simplex, _converged, _less]
    funcs += [cost_jit.jit_cost, cost_jit.jit_terms]
    hits = sum(sum(f.stats.cache_hits.values()) for f in funcs)
    misses = sum(sum(f.stats.cache_misses.values()) for f in funcs)
    return {"loaded": int(hits), "compiled": int(misses)}
