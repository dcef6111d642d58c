"""The departure floor (docs/method.md section 14): near the start, corrected paths stay at or
above the taught path's lowest point there unless the cell pushes the object down, and the
guard costs the taught path nothing."""

import numpy as np
import pytest

from touchpath.method.contact import Contact
from touchpath.method.errors import PlannerError
from touchpath.method.guards import (
    DEPARTURE_MARGIN_M,
    GUARD_COLS,
    departure_floor,
    departure_floor_row,
    guard_penalty,
)
from touchpath.method.objective_jit import guard_total
from touchpath.method.spline import evaluate

X_TAUGHT = np.array(
    [[0.30, 0.0, 0.35, 0, 0, 0], [0.45, 0.0, 0.37, 0, 0, 0], [0.60, 0.0, 0.35, 0, 0, 0]]
)


def test_departure_floor_costs_the_taught_path_nothing() -> None:
    """The taught path never lies below its own departure floor, also when it first dips
    below its start within the radius (the floor sits under its lowest point there)."""
    row = departure_floor_row(X_TAUGHT, 0.15)
    assert guard_penalty(evaluate(X_TAUGHT, 101), row[None, :]) == 0.0
    dipping = np.array(
        [[0.30, 0.0, 0.35, 0, 0, 0], [0.36, 0.0, 0.30, 0, 0, 0], [0.60, 0.0, 0.40, 0, 0, 0]]
    )
    row = departure_floor_row(dipping, 0.15)
    P = evaluate(dipping, 201)
    near = np.linalg.norm(P[:, :3] - P[0, :3], axis=1) < 0.15
    assert row[5] == pytest.approx(P[near, 2].min() - DEPARTURE_MARGIN_M)
    assert row[5] < 0.30
    assert guard_penalty(evaluate(dipping, 101), row[None, :]) == 0.0


def test_departure_floor_penalises_a_path_that_dips_near_the_start_only() -> None:
    """A correction that lowers the first via point 5 cm pays for the poses within the radius
    of the start that sink below the floor; the same dip beyond the radius pays nothing."""
    row = departure_floor_row(X_TAUGHT, 0.10)
    assert row[5] == pytest.approx(0.35 - DEPARTURE_MARGIN_M)
    dipped = X_TAUGHT.copy()
    dipped[1, 2] -= 0.05
    P = evaluate(dipped, 101)
    penalty = guard_penalty(P, row[None, :])
    near = np.linalg.norm(P[:, :3] - X_TAUGHT[0, :3], axis=1) < 0.10
    expected = float(np.sum(np.where(near, np.maximum(row[5] - P[:, 2], 0.0), 0.0))) * row[9]
    assert penalty == pytest.approx(expected) and penalty > 0.0
    compiled = guard_total(len(P), np.ascontiguousarray(P.T), row[None, :])
    assert compiled == pytest.approx(penalty, rel=1e-12)
    far = departure_floor_row(X_TAUGHT, 0.02)  # the dip starts beyond 2 cm of the start
    assert guard_penalty(evaluate(dipped, 101)[20:], far[None, :]) == 0.0


def test_departure_floor_refuses_a_bad_radius() -> None:
    """A radius that is not a positive finite length is an error, not a silent no-op."""
    for bad in (0.0, -0.1, float("nan")):
        with pytest.raises(PlannerError):
            departure_floor_row(X_TAUGHT, bad)


def _contact(position: list[float], force: list[float]) -> Contact:
    return Contact(np.r_[position, 0, 0, 0], np.r_[force, 0, 0, 0])


def test_departure_floor_gives_way_when_the_cell_pushes_the_object_down_near_the_start() -> None:
    """A support met near the start (force up) keeps the floor; a contact near the start that
    pushes the object down (a bore's upper wall) lifts it; one pushing down far away does not."""
    assert departure_floor(X_TAUGHT, [], 0.1).shape == (1, GUARD_COLS)
    support = _contact([0.31, 0.0, 0.345], [0.0, 0.0, 8.0])
    assert departure_floor(X_TAUGHT, [support], 0.1).shape == (1, GUARD_COLS)
    roof = _contact([0.32, 0.0, 0.352], [0.5, 0.0, -6.0])
    assert departure_floor(X_TAUGHT, [support, roof], 0.1).shape == (0, GUARD_COLS)
    for deg, kept in ((50.0, True), (40.0, False)):  # the give-way cone: about 45 degrees
        a = np.radians(deg)
        tilted = _contact([0.32, 0.0, 0.352], [6.0 * np.sin(a), 0.0, -6.0 * np.cos(a)])
        assert (departure_floor(X_TAUGHT, [tilted], 0.1).shape[0] == 1) is kept
    far_roof = _contact([0.55, 0.0, 0.36], [0.0, 0.0, -6.0])
    assert departure_floor(X_TAUGHT, [support, far_roof], 0.1).shape == (1, GUARD_COLS)
