"""A contact met again where the last correction left the path unmoved gets the path a new control
point on the segment that met it (touchpath.method.explore, touchpath.method.loop; method.md §9)."""

from __future__ import annotations

import numpy as np

from touchpath.method.contact import Contact
from touchpath.method.explore import (
    MAX_CONTROL_POINTS,
    insert_at_segment,
    moved_near,
    repeats_earlier,
    segment_of,
)
from touchpath.method.loop import FollowOutcome, LoopState, run_correction_loop
from touchpath.method.params import preset

PE = preset("part_extraction")
X3 = np.array([[0.0, 0, 0, 0, 0, 0], [0.3, 0, 0, 0, 0, 0], [0.6, 0, 0, 0, 0, 0]])


def _contact(p: tuple[float, float, float], f: tuple[float, float, float]) -> Contact:
    return Contact([*p, 0, 0, 0], [*f, 0, 0, 0])


def test_a_contact_repeats_the_previous_one_only_at_the_same_place_and_force() -> None:
    """Same place (within 1 cm) and force direction: a repeat; moved 2 cm or force turned
    away: not; a contact is never compared with older ones than the one before."""
    a = _contact((0.1, 0, 0), (-1, 0, 0))
    assert repeats_earlier([a, _contact((0.105, 0, 0), (-2, 0.1, 0))])
    assert not repeats_earlier([a, _contact((0.12, 0, 0), (-1, 0, 0))])
    assert not repeats_earlier([a, _contact((0.1, 0, 0), (0, 1, 0))])
    far = _contact((0.5, 0, 0), (0, 0, 1))
    assert not repeats_earlier([a, far, _contact((0.1, 0, 0), (-1, 0, 0))])
    assert not repeats_earlier([a])


def test_the_segment_nearest_a_contact_gets_the_mean_of_its_ends() -> None:
    """A point near the first segment is on segment 0; the new point is the 6-D mean of
    control points 0 and 1 and joins X_init, unchanged, at the same row."""
    assert segment_of(X3, np.array([0.05, 0.01, 0.0])) == 0
    assert segment_of(X3, np.array([0.5, 0.0, 0.0])) == 1
    grown = insert_at_segment(X3, X3 + 1.0, 0)
    assert grown is not None
    X, X_init = grown
    np.testing.assert_array_equal(X[1], 0.5 * (X3[0] + X3[1]))
    np.testing.assert_array_equal(X_init[1], X[1])  # as 4.5: G2 holds it where it was put
    np.testing.assert_array_equal(X_init[[0, 2, 3]], X3 + 1.0)
    assert X.shape == X_init.shape == (4, 6)


def test_no_point_is_inserted_on_a_tiny_segment_or_a_full_path() -> None:
    """Segments under 2 cm and paths of MAX_CONTROL_POINTS points are left as they are."""
    tiny = np.array([[0.0, 0, 0, 0, 0, 0], [0.01, 0, 0, 0, 0, 0], [0.6, 0, 0, 0, 0, 0]])
    assert insert_at_segment(tiny, tiny, 0) is None
    full = np.column_stack([np.linspace(0, 1, MAX_CONTROL_POINTS), np.zeros((12, 5))])
    assert insert_at_segment(full, full, 3) is None


def test_moved_near_measures_the_shift_at_the_contact() -> None:
    """Lifting the via by 3 cm moves the path by about 3 cm at the middle, not at the ends."""
    lifted = X3.copy()
    lifted[1, 2] += 0.03
    assert abs(moved_near(X3, lifted, np.array([0.3, 0.0, 0.03])) - 0.03) < 1e-9
    assert moved_near(X3, lifted, np.array([0.0, 0.0, 0.0])) < 1e-9


class _StuckAtStart:
    """An obstacle right next to the fixed start: every follow meets it 1 cm along, whatever
    the via does, until the path has a control point on the first segment."""

    def __init__(self) -> None:
        self.paths: list[np.ndarray] = []

    def follow(self, X: np.ndarray, attempt: int) -> FollowOutcome:
        self.paths.append(X.copy())
        if X.shape[0] > 3:
            return FollowOutcome(True, None, 0.6)
        return FollowOutcome(False, _contact((0.01, 0.0, 0.0), (0.0, 0.0, 1.0)), 0.01)


def test_a_path_stuck_at_the_same_contact_gains_a_control_point_there() -> None:
    """The second identical contact, met where the path did not move, inserts a point on the
    first segment (recorded on that attempt), and the loop goes on with four points."""
    follower = _StuckAtStart()
    X0 = X3.copy()
    X0[1, 2] = 0.05  # the via is off the obstacle's line, so corrections barely move it
    res = run_correction_loop(X0, PE, follower, max_attempts=5)
    inserted = [r for r in res.state.history if r.inserted]
    assert inserted and inserted[0].insert_index == 1
    assert any(p.shape[0] == 4 for p in follower.paths)
    assert res.reached


def test_a_state_with_an_inserted_point_resumes_with_the_same_points() -> None:
    """The insertion happens before the state is saved, so a resumed loop has it too."""
    follower = _StuckAtStart()
    X0 = X3.copy()
    X0[1, 2] = 0.05
    saved: list[str] = []
    res = run_correction_loop(
        X0, PE, follower, max_attempts=5, on_event=lambda e: saved.append(e.state.to_json())
    )
    back = LoopState.from_json(saved[-1])
    np.testing.assert_array_equal(back.X, res.state.X)
