"""Nelder-Mead over the interior control points, with the paper's settings (5.1).

The paper ran MATLAB's ``fminsearch`` with MaxFunEvals = 2000 D and TolFun = TolX = 1e-4.
SciPy's ``minimize(method="Nelder-Mead")`` has the same algorithm and the same stopping rule
(``maxfev``, ``fatol``, ``xatol``); we call it with exactly those settings by default.

The initial simplex is ours (docs/method.md section 3): each variable steps by a length of its own
kind, ``step_position_m`` for positions and ``step_orientation_rad`` for rotation vectors.
MATLAB's default (5 % of each non-zero component, 0.00025 for zeros) is kept as
``simplex="matlab"`` to show why not: it scales with the distance to the world origin and
barely moves a zero orientation.

:class:`LeanNelderMead` is the same algorithm (SciPy's non-adaptive coefficients, same
ordering, same stopping tests, same budget) without SciPy's per-iteration bookkeeping; it runs
the baseline, whose objective calls a Python IK. Both satisfy the :class:`Optimizer` protocol,
as does the default, :class:`touchpath.method.optimizer_jit.JitNelderMead` (the same algorithm
compiled with the compiled objective of :mod:`touchpath.method.cost_jit`). Each declares the
objective it runs as its ``backend`` (:data:`Backend`), which
:func:`touchpath.method.correction.correct` builds for it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal, NamedTuple, Protocol

import numpy as np
import scipy.optimize
from numpy.typing import NDArray

from touchpath.method.errors import PlannerError
from touchpath.method.params import MethodParams

Array = NDArray[np.float64]

__all__ = [
    "BACKENDS",
    "Backend",
    "LeanNelderMead",
    "OptimResult",
    "Optimizer",
    "ScipyNelderMead",
    "initial_simplex",
    "make_optimizer",
    "matlab_simplex",
    "per_kind_simplex",
]


class OptimResult(NamedTuple):
    """Outcome of one minimisation: best point (n,), its value, evaluations, iterations."""

    x: Array
    fun: float
    nfev: int
    nit: int
    converged: bool


Backend = Literal["compiled", "numpy"]
"""The objective an optimiser runs: "compiled", :class:`touchpath.method.cost_jit.JitCost` (numba,
the proposed method only); "numpy", a Python callable such as the NumPy kernel
:class:`touchpath.method.cost_kernel.CostFunction` (both methods; the baseline's only)."""

BACKENDS: tuple[Backend, ...] = ("compiled", "numpy")


class Optimizer(Protocol):
    """Minimises ``fun`` from an initial simplex (n+1, n) within ``maxfev`` evaluations;
    ``backend`` names the objective ``fun`` must be (:data:`Backend`)."""

    @property
    def backend(self) -> Backend: ...

    def minimize(
        self,
        fun: Callable[[Array], float],
        simplex: Array,
        *,
        maxfev: int,
        fatol: float,
        xatol: float,
    ) -> OptimResult: ...


def per_kind_simplex(z0: Array, step_position_m: float, step_orientation_rad: float) -> Array:
    """Simplex (n+1, n) around z0 = interior control points raveled (6 D,): vertex j+1 moves
    variable j by the step of its kind (m for positions, rad for rotation-vector parts)."""
    z0 = np.asarray(z0, dtype=float)
    if z0.size % 6:
        raise PlannerError(f"free variables come in sixes (x, y, z, rx, ry, rz), got {z0.size}")
    steps = np.tile([step_position_m] * 3 + [step_orientation_rad] * 3, z0.size // 6)
    return np.vstack([z0, z0 + np.diag(steps)])


def matlab_simplex(z0: Array) -> Array:
    """MATLAB fminsearch's (and SciPy's) default simplex: +5 % of each non-zero component,
    0.00025 for zero ones."""
    z0 = np.asarray(z0, dtype=float)
    steps = np.where(z0 != 0.0, 0.05 * z0, 0.00025)
    return np.vstack([z0, z0 + np.diag(steps)])


def initial_simplex(z0: Array, params: MethodParams) -> Array:
    """The simplex chosen by ``params.simplex`` ("per_kind" or "matlab")."""
    if params.simplex == "matlab":
        return matlab_simplex(z0)
    return per_kind_simplex(z0, params.step_position_m, params.step_orientation_rad)


class ScipyNelderMead:
    """``scipy.optimize.minimize(method="Nelder-Mead")`` with an explicit initial simplex."""

    backend: Backend = "numpy"

    def minimize(
        self,
        fun: Callable[[Array], float],
        simplex: Array,
        *,
        maxfev: int,
        fatol: float,
        xatol: float,
    ) -> OptimResult:
        """Run SciPy's Nelder-Mead; ``x0`` is the simplex's first vertex."""
        simplex = np.asarray(simplex, dtype=float)
        res = scipy.optimize.minimize(
            fun,
            simplex[0],
            method="Nelder-Mead",
            options={
                "initial_simplex": simplex,
                "maxfev": int(maxfev),
                "fatol": float(fatol),
                "xatol": float(xatol),
            },
        )
        return OptimResult(
            np.asarray(res.x, dtype=float), float(res.fun), int(res.nfev), int(res.nit),
            bool(res.success),
        )  # fmt: skip


class _BudgetSpentError(Exception):
    """Raised by the evaluation counter when maxfev evaluations have been made."""


class LeanNelderMead:
    """Nelder-Mead with SciPy's semantics, step for step: adaptive=False coefficients
    (rho=1, chi=2, psi=0.5, sigma=0.5), the same ordering (``np.argsort`` after each
    iteration), the same stopping test (max|x_i - x_0| <= xatol and max|f_i - f_0| <= fatol)
    and never more than ``maxfev`` evaluations. Only SciPy's per-call wrapping, result
    objects and callback checks are left out, so on the same input it returns the same point.
    """

    backend: Backend = "numpy"

    def minimize(
        self,
        fun: Callable[[Array], float],
        simplex: Array,
        *,
        maxfev: int,
        fatol: float,
        xatol: float,
    ) -> OptimResult:
        """Minimise ``fun`` from ``simplex`` (n+1, n)."""
        # SciPy's adaptive=False coefficients; rho = 1 is used in the simplified forms below.
        chi, psi, sigma = 2.0, 0.5, 0.5
        rho = 1.0
        sim = np.array(simplex, dtype=float)  # (n+1, n)
        n = sim.shape[1]
        fsim = np.full(n + 1, np.inf)
        calls = [0]

        def f(x: Array) -> float:
            if calls[0] >= maxfev:
                raise _BudgetSpentError
            calls[0] += 1
            return float(fun(x))

        try:
            for k in range(n + 1):
                fsim[k] = f(sim[k])
        except _BudgetSpentError:
            pass
        ind = np.argsort(fsim)
        sim, fsim = sim[ind], fsim[ind]
        nit = 1
        converged = False
        while calls[0] < maxfev:
            try:
                # SciPy tests max|x_i - x_0| <= xatol and max|f_0 - f_i| <= fatol. With fsim
                # sorted the second is f_n - f_0 <= fatol (also for inf and nan), a scalar
                # test, so it goes first; the outcome is the same.
                if fsim[-1] - fsim[0] <= fatol and np.max(np.abs(sim[1:] - sim[0])) <= xatol:
                    converged = True
                    break
                xbar = np.add.reduce(sim[:-1], 0) / n
                worst = sim[-1]
                # rho = 1: (1 + rho) xbar - rho x_n = 2 xbar - x_n, bit for bit.
                xr = 2.0 * xbar - worst
                fxr = f(xr)
                shrink = False
                if fxr < fsim[0]:
                    xe = (1 + rho * chi) * xbar - rho * chi * worst
                    fxe = f(xe)
                    if fxe < fxr:
                        sim[-1], fsim[-1] = xe, fxe
                    else:
                        sim[-1], fsim[-1] = xr, fxr
                elif fxr < fsim[-2]:
                    sim[-1], fsim[-1] = xr, fxr
                elif fxr < fsim[-1]:
                    xc = (1 + psi * rho) * xbar - psi * rho * worst
                    fxc = f(xc)
                    if fxc <= fxr:
                        sim[-1], fsim[-1] = xc, fxc
                    else:
                        shrink = True
                else:
                    xcc = (1 - psi) * xbar + psi * worst
                    fxcc = f(xcc)
                    if fxcc < fsim[-1]:
                        sim[-1], fsim[-1] = xcc, fxcc
                    else:
                        shrink = True
                if shrink:
                    for j in range(1, n + 1):
                        sim[j] = sim[0] + sigma * (sim[j] - sim[0])
                        fsim[j] = f(sim[j])
                nit += 1
            except _BudgetSpentError:
                pass
            ind = np.argsort(fsim)
            sim, fsim = sim[ind], fsim[ind]
        return OptimResult(sim[0].copy(), float(np.min(fsim)), calls[0], nit, converged)


def make_optimizer(params: MethodParams, method: str = "proposed") -> Optimizer:
    """The optimiser ``params.optimizer`` names for ``method``: "jit" (the default,
    :class:`touchpath.method.optimizer_jit.JitNelderMead`), "scipy" or "lean".

    The baseline's objective calls a Python IK and has no compiled form, so for
    ``method="baseline"`` "jit" names :class:`LeanNelderMead`, the same steps in Python (a
    choice made here, by name; the compiled optimiser refuses a Python objective).
    """
    if params.optimizer == "jit" and method != "baseline":
        from touchpath.method import jit_target

        jit_target.configure()  # before the compiled modules are imported
        from touchpath.method.optimizer_jit import JitNelderMead  # imports this module

        return JitNelderMead()
    return ScipyNelderMead() if params.optimizer == "scipy" else LeanNelderMead()
