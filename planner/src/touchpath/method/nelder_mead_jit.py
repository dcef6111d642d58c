"""SciPy's Nelder-Mead compiled with the compiled objective (see
:mod:`touchpath.method.optimizer_jit`): :func:`nelder_mead` evaluates
:func:`touchpath.method.objective_jit.jit_cost` directly, with no Python call per evaluation.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from touchpath.method import jit_cache, jit_target
from touchpath.method.objective_jit import jit_cost

Array = NDArray[np.float64]

__all__ = ["nelder_mead"]

jit_target.require_configured()  # configure() ran: the CPU features are chosen
jit_cache.install()  # one cache stamp for all the objective's files (see jit_cache)


@numba.njit(cache=True)
def _less(a: float, b: float) -> bool:
    """a before b in NumPy's sort order (NaN last)."""
    return a < b or (b != b and a == a)


@numba.njit(cache=True)
def _sort_order(order: NDArray[np.int64], fsim: Array) -> None:
    """Sort the vertex order by value, in place; stable (insertion sort, a few compares
    when one vertex moved, as after every step but a shrink). The vertices themselves
    stay where they are: vertex i in sorted order is sim[order[i]]."""
    for i in range(1, order.shape[0]):
        o = order[i]
        v = fsim[o]
        j = i
        while j > 0 and _less(v, fsim[order[j - 1]]):
            order[j] = order[j - 1]
            j -= 1
        order[j] = o


@numba.njit(cache=True)
def _converged(
    sim: Array, fsim: Array, order: NDArray[np.int64], fatol: float, xatol: float
) -> bool:
    """SciPy's test max|sim[1:] - sim[0]| <= xatol and max|f[0] - f[1:]| <= fatol in
    sorted order, as "every difference is within its tolerance" (a NaN fails it, as it
    fails np.max's): it stops at the first that is not, mostly after a few compares."""
    m, n = sim.shape
    f0 = fsim[order[0]]
    for i in range(1, m):
        if not abs(f0 - fsim[order[i]]) <= fatol:
            return False
    best = sim[order[0]]
    for i in range(1, m):
        row = sim[order[i]]
        for k in range(n):
            if not abs(row[k] - best[k]) <= xatol:
                return False
    return True


# Over 80 lines on purpose: split into helpers it ran 10-15 % slower per evaluation (issue #14).
@numba.njit(cache=True)
def nelder_mead(
    simplex: Array,
    maxfev: int,
    fatol: float,
    xatol: float,
    X: Array,
    BT: Array,
    z_init: Array,
    C: Array,
    prm: Array,
    scratch: Array,
    bnd: Array,
    G: Array,
) -> tuple[Array, float, int, int, bool]:
    """SciPy's Nelder-Mead on jit_cost(., X, BT, z_init, C, prm, scratch, bnd, G); returns
    (x, fun, nfev, nit, converged). See :mod:`touchpath.method.optimizer_jit`.

    The simplex is kept sorted through an index (``order``) rather than by moving its rows;
    every trial point is computed from the rows in sorted order with SciPy's arithmetic.
    """
    rho, chi, psi, sigma = 1.0, 2.0, 0.5, 0.5
    sim = simplex.copy()
    m, n = sim.shape
    fsim = np.full(m, np.inf)
    order = np.arange(m)
    xbar = np.empty(n)
    xr = np.empty(n)
    xe = np.empty(n)
    xc = np.empty(n)
    nfev = 0
    for k in range(m):
        if nfev >= maxfev:
            break
        nfev += 1
        fsim[k] = jit_cost(sim[k], X, BT, z_init, C, prm, scratch, bnd, G)
    _sort_order(order, fsim)
    nit = 1
    converged = False
    while nfev < maxfev:
        if _converged(sim, fsim, order, fatol, xatol):
            converged = True
            break
        xbar[:] = 0.0
        for i in range(n):  # np.add.reduce(sim[:-1], 0): rows in sorted order
            row = sim[order[i]]
            for k in range(n):
                xbar[k] += row[k]
        for k in range(n):
            xbar[k] /= n
        worst = sim[order[m - 1]]
        f_worst = fsim[order[m - 1]]
        f_best = fsim[order[0]]
        f_second = fsim[order[m - 2]]
        for k in range(n):
            xr[k] = (1 + rho) * xbar[k] - rho * worst[k]
        nfev += 1  # nfev < maxfev here
        fxr = jit_cost(xr, X, BT, z_init, C, prm, scratch, bnd, G)
        spent = False
        shrink = False
        new_f = f_worst
        if fxr < f_best:
            for k in range(n):
                xe[k] = (1 + rho * chi) * xbar[k] - rho * chi * worst[k]
            if nfev >= maxfev:
                spent = True
            else:
                nfev += 1
                fxe = jit_cost(xe, X, BT, z_init, C, prm, scratch, bnd, G)
                if fxe < fxr:
                    worst[:] = xe
                    new_f = fxe
                else:
                    worst[:] = xr
                    new_f = fxr
        elif fxr < f_second:
            worst[:] = xr
            new_f = fxr
        elif fxr < f_worst:
            for k in range(n):
                xc[k] = (1 + psi * rho) * xbar[k] - psi * rho * worst[k]
            if nfev >= maxfev:
                spent = True
            else:
                nfev += 1
                fxc = jit_cost(xc, X, BT, z_init, C, prm, scratch, bnd, G)
                if fxc <= fxr:
                    worst[:] = xc
                    new_f = fxc
                else:
                    shrink = True
        else:
            for k in range(n):
                xc[k] = (1 - psi) * xbar[k] + psi * worst[k]
            if nfev >= maxfev:
                spent = True
            else:
                nfev += 1
                fxcc = jit_cost(xc, X, BT, z_init, C, prm, scratch, bnd, G)
                if fxcc < f_worst:
                    worst[:] = xc
                    new_f = fxcc
                else:
                    shrink = True
        fsim[order[m - 1]] = new_f
        if shrink:
            best = sim[order[0]]
            for j in range(1, m):
                row = sim[order[j]]
                for k in range(n):
                    row[k] = best[k] + sigma * (row[k] - best[k])
                if nfev >= maxfev:
                    spent = True
                    break
                nfev += 1
                fsim[order[j]] = jit_cost(row, X, BT, z_init, C, prm, scratch, bnd, G)
        if not spent:
            nit += 1
        _sort_order(order, fsim)
    fun = fsim[order[0]]  # np.min(fsim): NaN if any is NaN
    for i in range(1, m):
        fi = fsim[order[i]]
        if fi != fi:
            fun = fi
            break
        fun = min(fun, fi)
    return sim[order[0]].copy(), fun, nfev, nit, converged
