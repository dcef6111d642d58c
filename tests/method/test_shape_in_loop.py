"""The loop with a held object's shape: each contact's verdict is recorded when it is met, the
cost sees the verdict's moment, and every correction carries the departure floor measured on
the taught points."""

from __future__ import annotations

import numpy as np

import touchpath.method.replan as replan
from touchpath.method.contact import Contact
from touchpath.method.guards import GUARD_LOCAL_FLOOR
from touchpath.method.loop import FollowOutcome, run_correction_loop
from touchpath.method.params import preset
from touchpath.method.turn_sense import DROP, shape_of

IDENTITY = [0.0, 0.0, 0.0, 1.0]
X_TAUGHT = np.array([[0.2, 0.0, 0.4, 0, 0, 0], [0.4, 0.0, 0.42, 0, 0, 0], [0.6, 0.0, 0.4, 0, 0, 0]])


class _CornerThenClear:
    """Stops the first follow on a crate corner struck head-on (a DROP verdict), then reaches."""

    def __init__(self) -> None:
        self.calls = 0

    def follow(self, X: np.ndarray, attempt: int) -> FollowOutcome:
        self.calls += 1
        if self.calls > 1:
            return FollowOutcome(True, None, 0.4)
        f = np.array([-10.0, 0.0, 0.0])
        n = np.cross([0.07, -0.06, 0.0], f)
        return FollowOutcome(False, Contact(np.r_[0.4, 0.0, 0.42, 0, 0, 0], np.r_[f, n]), 0.2)


def _spy_on_correct(monkeypatch) -> list[tuple[list[Contact], np.ndarray]]:  # type: ignore[no-untyped-def]
    """Record the contacts and guards every correction of the loop is given."""
    seen: list[tuple[list[Contact], np.ndarray]] = []
    real = replan.correct

    def spy(X, X_init, contacts, params, *args, guards=None, **kw):  # type: ignore[no-untyped-def]
        seen.append((list(contacts), np.asarray(guards)))
        return real(X, X_init, contacts, params, *args, guards=guards, **kw)

    monkeypatch.setattr(replan, "correct", spy)
    return seen


def test_a_corner_contact_is_recorded_dropped_and_corrected_with_the_floor(monkeypatch) -> None:
    """The crate's corner contact gets a DROP verdict in the state; the correction it causes
    sees it without its moment but with its force, and with one local-floor guard row under
    the taught start."""
    seen = _spy_on_correct(monkeypatch)
    crate = shape_of([("box", [0.07, 0.06, 0.05], [0, 0, 0], IDENTITY)], IDENTITY)
    result = run_correction_loop(
        X_TAUGHT, preset("part_extraction"), _CornerThenClear(), shape=crate, max_attempts=3
    )
    assert result.reached
    assert result.state.turn_verdicts == [DROP]
    contacts, guards = seen[0]
    np.testing.assert_array_equal(contacts[0].moment, np.zeros(3))
    np.testing.assert_array_equal(contacts[0].force, [-10.0, 0.0, 0.0])
    floors = guards[guards[:, 0] == GUARD_LOCAL_FLOOR]
    assert len(floors) == 1
    np.testing.assert_allclose(floors[0, 1:4], X_TAUGHT[0, :3])


def test_without_a_shape_the_loop_keeps_the_papers_cost(monkeypatch) -> None:
    """No shape: the verdict is KEEP, the measured moment reaches the cost, and no floor row."""
    seen = _spy_on_correct(monkeypatch)
    result = run_correction_loop(
        X_TAUGHT, preset("part_extraction"), _CornerThenClear(), max_attempts=3
    )
    assert result.state.turn_verdicts == [0]
    contacts, guards = seen[0]
    assert np.linalg.norm(contacts[0].moment) > 0
    assert len(guards) == 0 or not np.any(guards[:, 0] == GUARD_LOCAL_FLOOR)
