"""The workspace guard keeps a corrected path inside the executor's limits."""

from __future__ import annotations

import numpy as np

from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.optimizer import ScipyNelderMead
from touchpath.method.params import preset
from touchpath.method.spline import evaluate
from touchpath.method.workspace import (
    PLANNING_MARGIN_M,
    Workspace,
    WorkspaceGuard,
    path_violation,
)

PARAMS = preset("part_box_unloading")  # sigma_p = 0.5 m: no cheap sideways escape


def _floor_case() -> tuple[np.ndarray, list[Contact]]:
    # A path 0.12 m above a floor, pressed from above: the force points down, so the paper's
    # cost moves the path down, through the floor.
    X = np.array([[0.4, -0.3, 0.12, 0, 0, 0], [0.4, 0.0, 0.12, 0, 0, 0], [0.4, 0.3, 0.12, 0, 0, 0]])
    contact = Contact(pose=[0.4, 0.0, 0.12, 0, 0, 0], wrench=[0, 0, -10.0, 0, 0, 0])
    return X, [contact]


def test_unguarded_correction_leaves_the_workspace_and_the_guard_keeps_it_inside() -> None:
    """Pressed down near a floor, the plain optimum dips under it; the guarded one does not."""
    X, contacts = _floor_case()
    params = PARAMS
    plain = correct(X, X, contacts, params, optimizer=ScipyNelderMead())
    assert evaluate(plain.X, 201)[:, 2].min() < 0.05
    ws = Workspace(
        center=(0.0, 0.0, 0.106), radius_m=0.95, z_min_m=0.05, margin_m=PLANNING_MARGIN_M
    )
    guard = WorkspaceGuard(ws, inner=ScipyNelderMead())
    guarded = correct(X, X, contacts, params, optimizer=guard)
    assert guard.engaged == 1
    assert evaluate(guarded.X, 201)[:, 2].min() >= 0.05
    assert path_violation(ws, guarded.X) < 1e-6  # inside the 2 cm margin, to rounding


def test_guard_changes_nothing_when_the_workspace_does_not_bind() -> None:
    """With the limits far away the guarded correction equals the paper's."""
    X, contacts = _floor_case()
    X[:, 2] += 1.2  # far above the floor; the reach sphere made huge so it cannot bind
    contacts = [Contact(pose=X[1], wrench=[0, 0, -10.0, 0, 0, 0])]
    ws = Workspace(
        center=(0.0, 0.0, 0.106), radius_m=10.0, z_min_m=-1.0, margin_m=PLANNING_MARGIN_M
    )
    guard = WorkspaceGuard(ws, inner=ScipyNelderMead())
    guarded = correct(X, X, contacts, PARAMS, optimizer=guard)
    plain = correct(X, X, contacts, PARAMS, optimizer=ScipyNelderMead())
    np.testing.assert_array_equal(guarded.X, plain.X)
    assert guard.engaged == 0


def test_guard_around_the_compiled_optimiser_keeps_the_path_inside() -> None:
    """With the default (compiled) optimiser inside, the guard still holds the floor."""
    from touchpath.method.optimizer import make_optimizer

    X, contacts = _floor_case()
    ws = Workspace(
        center=(0.0, 0.0, 0.106), radius_m=0.95, z_min_m=0.05, margin_m=PLANNING_MARGIN_M
    )
    guard = WorkspaceGuard(ws, inner=make_optimizer(PARAMS))
    assert guard.backend == "compiled"
    guarded = correct(X, X, contacts, PARAMS, optimizer=guard)
    assert guard.engaged == 1
    assert evaluate(guarded.X, 201)[:, 2].min() >= 0.05


def test_the_method_s_workspace_is_the_geometry_s() -> None:
    """One Workspace type: touchpath.method.workspace re-imports touchpath.geometry's, which the
    simulator's executor checks against."""
    import touchpath.geometry

    assert Workspace is touchpath.geometry.Workspace
