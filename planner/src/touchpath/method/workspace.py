"""Keeping corrected paths inside the executor's workspace (ours, not the paper's).

The paper's cost knows nothing of the arm's reach, and a correction can move a path out of it;
the executor then rejects the trajectory before moving (a safety check every executor keeps),
and the run learns nothing. An executor that publishes its workspace (``ExecutorInfo.workspace``:
a reach sphere about the shoulder above a floor) lets the planner keep the path inside.

``WorkspaceGuard`` wraps the optimiser: it first runs the paper's optimisation unchanged; only
if the optimum's path leaves the workspace (less a margin) does it optimise again from the same
start with a penalty on the evaluation poses outside it. So when the workspace does not bind,
results are exactly the paper's method.

``Workspace`` is :class:`touchpath.geometry.workspace.Workspace` (the type the simulator's
executor checks against), re-imported here; the planner builds it with
``margin_m=PLANNING_MARGIN_M``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from touchpath.geometry.workspace import Workspace
from touchpath.method.optimizer import (
    Backend,
    LeanNelderMead,
    Optimizer,
    OptimResult,
    ScipyNelderMead,
)
from touchpath.method.spline import basis

Array = NDArray[np.float64]

PENALTY_PER_M = 1.0e3
"""Cost added per metre of violation summed over evaluation poses: far above any G1-G4 change."""


PLANNING_MARGIN_M = 0.02
"""The margin (m) the planner keeps its paths inside the executor's workspace
(``Workspace(..., margin_m=PLANNING_MARGIN_M)``), for the tracking and sampling differences
between the planner's spline and the executor's samples."""


def guard_rows(workspace: Workspace) -> Array:
    """The workspace as compiled-objective guards (touchpath.method.guards): reach and floor,
    shrunk by its margin, ``PENALTY_PER_M`` per metre of violation per evaluation pose."""
    from touchpath.method.guards import floor_row, reach_row

    ws = workspace
    return np.vstack(
        [
            reach_row(np.asarray(ws.center), ws.radius_m - ws.margin_m, PENALTY_PER_M),
            floor_row(ws.z_min_m + ws.margin_m, PENALTY_PER_M),
        ]
    )


def path_violation(workspace: Workspace, X: Array, n_samples: int = 201) -> float:
    """Summed violation (m) of the spline through control points X (N, 6) of the workspace
    shrunk by its margin."""
    p = basis(X.shape[0], n_samples) @ X[:, :3]  # (n_samples, 3)
    return float(workspace.outside_m(p).sum())


class WorkspaceGuard:
    """An Optimizer that keeps the optimum's path inside ``workspace`` (see module docstring).

    ``fun`` must expose ``unpack(z) -> X (N, 6)`` (the planner's cost functions do).
    """

    def __init__(
        self,
        workspace: Workspace,
        inner: Optimizer | None = None,
        fallback: Optimizer | None = None,
    ) -> None:
        self.workspace = workspace
        self.inner = inner
        self.fallback = fallback if fallback is not None else LeanNelderMead()
        self.engaged = 0
        """How many optimisations needed the penalty (for logs and tests)."""

    @property
    def backend(self) -> Backend:
        """The objective the inner optimiser runs (touchpath.method.optimizer.Backend; the
        default inner, SciPy's, runs the NumPy one): correct() builds that one."""
        return self.inner.backend if self.inner is not None else ScipyNelderMead.backend

    def minimize(
        self,
        fun: Callable[[Array], float],
        simplex: Array,
        *,
        maxfev: int,
        fatol: float,
        xatol: float,
    ) -> OptimResult:
        """Minimise ``fun``; re-minimise with the workspace penalty if the optimum leaves it."""
        inner = self.inner if self.inner is not None else ScipyNelderMead()
        res = inner.minimize(fun, simplex, maxfev=maxfev, fatol=fatol, xatol=xatol)
        unpack = fun.unpack  # type: ignore[attr-defined]
        if path_violation(self.workspace, unpack(res.x)) == 0.0:
            return res
        self.engaged += 1
        with_guards = getattr(fun, "with_guards", None)
        if with_guards is not None:
            # The compiled objective takes the same penalty as guard rows: no Python per call.
            guarded_fun = with_guards(guard_rows(self.workspace))
            again = inner.minimize(guarded_fun, simplex, maxfev=maxfev, fatol=fatol, xatol=xatol)
            return again._replace(fun=float(fun(again.x)), nfev=res.nfev + again.nfev)

        def guarded(z: Array) -> float:
            return float(fun(z)) + PENALTY_PER_M * path_violation(self.workspace, unpack(z), 101)

        again = self.fallback.minimize(guarded, simplex, maxfev=maxfev, fatol=fatol, xatol=xatol)
        # Report the method's own cost at the guarded optimum, so costs stay comparable.
        return again._replace(fun=float(fun(again.x)), nfev=res.nfev + again.nfev)
