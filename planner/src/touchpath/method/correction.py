"""One path correction (paper 4.3-4.5): optimise the control points against the contact
history, then maybe insert one control point. Transport-agnostic and pure apart from the
optional IK callable the baseline needs."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import NDArray

from touchpath.method import jit_target
from touchpath.method.baseline import IK, build_baseline_cost
from touchpath.method.contact import Contact, without_short_levers
from touchpath.method.cost_kernel import CostFunction, build_cost
from touchpath.method.errors import PlannerError
from touchpath.method.guards import check_guards, guard_penalty, no_guards
from touchpath.method.insertion import decide_insertion, insert_control_point
from touchpath.method.moment_start import moment_start, start_turn_rad
from touchpath.method.optimizer import BACKENDS, Backend, Optimizer, initial_simplex, make_optimizer
from touchpath.method.params import MethodParams
from touchpath.method.turn_step import limit_turn, turn_limit_rad

if TYPE_CHECKING:
    from touchpath.method.cost_jit import JitCost

Array = NDArray[np.float64]
Method = Literal["proposed", "baseline"]

__all__ = ["METHODS", "CorrectionReport", "Method", "build_method_cost", "correct"]

METHODS: tuple[str, ...] = ("proposed", "baseline")


@dataclass(frozen=True)
class CorrectionReport:
    """What one correction did. X, X_init (N', 6): control points after optimisation and
    insertion; cost_* are L of (7) at the start point and at the optimum (its step shortened
    by the turn limit, before insertion);
    insert_index is the new point's row in X when ``inserted`` (for a two-point path, the
    midpoint added before optimising, unless 4.5 then inserts another)."""

    X: Array
    X_init: Array
    X_opt: Array
    """(N, 6) the optimum before any insertion (same rows as the X corrected), its step
    shortened by the turn limit (``turn_share``)."""
    cost_before: float
    cost_after: float
    nfev: int
    nit: int
    converged: bool
    inserted: bool
    insert_index: int | None
    e_max: float
    seconds: float
    method: str
    turn_share: float = 1.0
    """Share of the optimiser's step kept so that no control point turns by more than
    touchpath.method.turn_step.turn_limit_rad (1.0: the full step; docs/method.md §17)."""
    turned_start: bool = False
    """The optimum came from the second start, turned about the newest contact's moment
    (touchpath.method.moment_start, docs/method.md §18); nfev and nit count both starts."""


def build_method_cost(
    X_init: Array,
    contacts: Sequence[Contact],
    params: MethodParams,
    method: str = "proposed",
    ik: IK | None = None,
    *,
    backend: Backend,
    guards: Array | None = None,
) -> CostFunction | JitCost | GuardedCost:
    """The objective of ``method`` ("proposed" or "baseline"; the baseline needs ``ik``) in
    the form ``backend`` names (:data:`touchpath.method.optimizer.Backend`), the one an
    optimiser declares as its ``backend``.

    "compiled": :class:`touchpath.method.cost_jit.JitCost` (for
    :class:`touchpath.method.optimizer_jit.JitNelderMead`), the proposed method only: the
    baseline's calls a Python IK, asking for it compiled is an error. "numpy": the NumPy
    kernel's :class:`touchpath.method.cost_kernel.CostFunction` (the baseline's with its
    joint-space G1), with the guards as a :class:`GuardedCost` when there are any.
    """
    if backend not in BACKENDS:
        raise PlannerError(f"unknown backend {backend!r}; valid: {list(BACKENDS)}")
    has_guards = guards is not None and len(guards) > 0
    if method == "proposed":
        if backend == "compiled":
            jit_target.configure()  # before the compiled modules are imported
            from touchpath.method.cost_jit import build_jit_cost

            return build_jit_cost(X_init, contacts, params, guards)
        cost = build_cost(X_init, contacts, params)
        return GuardedCost(cost, guards) if has_guards else cost
    if method == "baseline":
        if ik is None:
            raise PlannerError("method 'baseline' needs an ik(poses (M, 6)) -> joints callable")
        if backend == "compiled":
            raise PlannerError(
                "the baseline's objective calls a Python IK and has no compiled form; use a "
                "'numpy' optimiser (make_optimizer(params, 'baseline') gives one)"
            )
        cost = build_baseline_cost(X_init, contacts, params, ik)
        return GuardedCost(cost, guards) if has_guards else cost
    raise PlannerError(f"unknown method {method!r}; valid: {list(METHODS)}")


class GuardedCost:
    """A NumPy objective plus the guards of :mod:`touchpath.method.guards` (the compiled objective
    takes them itself); the interface of :class:`touchpath.method.cost_kernel.CostFunction`."""

    def __init__(self, cost: CostFunction, guards: Array | None) -> None:
        self.cost = cost
        self.G = check_guards(guards) if guards is not None else no_guards()
        self.pack, self.unpack, self.poses = cost.pack, cost.unpack, cost.poses

    def __call__(self, z: Array) -> float:
        """L(z) of (7) plus the guards' penalty."""
        return float(self.cost(z)) + guard_penalty(self.cost.poses(z), self.G)

    def with_guards(self, extra: Array) -> GuardedCost:
        """The same objective with guard rows ``extra`` added."""
        return GuardedCost(self.cost, np.vstack([self.G, np.asarray(extra).reshape(-1, 10)]))


def correct(
    X: Array,
    X_init: Array,
    contacts: Sequence[Contact],
    params: MethodParams,
    method: str = "proposed",
    ik: IK | None = None,
    optimizer: Optimizer | None = None,
    *,
    guards: Array | None = None,
    insertion: bool = True,
) -> CorrectionReport:
    """Correct control points X (N, 6) against the contact history (paper (6)).

    Start and goal stay fixed; the N - 2 interior points are optimised by Nelder-Mead from
    X with maxfev = maxfev_per_dof * D, by ``optimizer`` or the one ``params.optimizer``
    names for ``method`` (:func:`touchpath.method.optimizer.make_optimizer`: by default the
    compiled one for the proposed method, LeanNelderMead for the baseline), on the objective
    in the form the optimiser's ``backend`` names. The proposed method with
    ``params.moment_start`` runs it a second time, with the same budget, from X turned about
    the newest contact's moment (touchpath.method.moment_start, docs/method.md §18), and
    keeps the lower optimum; the report's nfev and nit count both runs, ``converged`` is the
    kept run's. With only start and
    goal (N = 2) there is nothing to move, so the segment's midpoint is inserted first (into
    X and X_init). Afterwards the insertion test of 4.5 may add one point
    (``params.insertion`` and ``insertion``), tested on the optimum after the proposed
    method's turn limit has shortened its step (``params.limit_turn_step``,
    touchpath.method.turn_step, docs/method.md §17). ``guards`` (K, 10): rows of
    :mod:`touchpath.method.guards` (refused poses, workspace, departure floor, corridors) added
    to the objective; none gives the paper's cost exactly.
    """
    t0 = time.perf_counter()
    X = np.array(X, dtype=float)
    X_init = np.array(X_init, dtype=float)
    if X.shape != X_init.shape or X.ndim != 2 or X.shape[1] != 6:
        raise PlannerError(f"X and X_init must both be (N, 6), got {X.shape}, {X_init.shape}")
    inserted, index, e_max = False, None, 0.0
    contacts = without_short_levers(contacts, params.min_lever_m)
    if X.shape[0] == 2:
        X = np.vstack([X[0], 0.5 * (X[0] + X[1]), X[1]])
        X_init = np.vstack([X_init[0], 0.5 * (X_init[0] + X_init[1]), X_init[1]])
        inserted, index = True, 1
    opt = optimizer if optimizer is not None else make_optimizer(params, method)
    # The objective is built in the form the optimiser declares (wrappers such as
    # touchpath.method.workspace.WorkspaceGuard forward their inner optimiser's).
    cost = build_method_cost(
        X_init, contacts, params, method, ik, backend=opt.backend, guards=guards
    )
    z0 = cost.pack(X)
    d = X.shape[0] - 2
    res = opt.minimize(
        cost,
        initial_simplex(z0, params),
        maxfev=params.maxfev_per_dof * d,
        fatol=params.fatol,
        xatol=params.xatol,
    )
    nfev, nit, turned_start = res.nfev, res.nit, False
    X_turned = (
        moment_start(X, contacts, start_turn_rad(params))
        if method == "proposed" and params.moment_start
        else None
    )
    if X_turned is not None:
        res2 = opt.minimize(
            cost,
            initial_simplex(cost.pack(X_turned), params),
            maxfev=params.maxfev_per_dof * d,
            fatol=params.fatol,
            xatol=params.xatol,
        )
        nfev, nit = nfev + res2.nfev, nit + res2.nit
        if res2.fun < res.fun:
            res, turned_start = res2, True
    cost_before = float(cost(z0))
    cost_after = float(res.fun)
    X_new = cost.unpack(res.x)
    share = 1.0
    if method == "proposed" and params.limit_turn_step:
        X_new, share = limit_turn(X, X_new, turn_limit_rad(params))
        if share < 1.0:
            cost_after = float(cost(cost.pack(X_new)))
    X_opt = X_new.copy()
    if params.insertion and insertion:
        decision = decide_insertion(X_new, contacts, params)
        e_max = decision.e_max
        if decision.insert:
            X_new, X_init = insert_control_point(X_new, X_init, decision)
            inserted, index = True, decision.new_index
    return CorrectionReport(
        X=X_new,
        X_init=X_init,
        X_opt=X_opt,
        cost_before=cost_before,
        cost_after=cost_after,
        nfev=nfev,
        nit=nit,
        converged=res.converged,
        inserted=inserted,
        insert_index=index,
        e_max=float(e_max),
        seconds=time.perf_counter() - t0,
        method=method,
        turn_share=share,
        turned_start=turned_start,
    )
