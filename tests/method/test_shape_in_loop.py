"""The loop with a held object's shape: each contact's verdict is recorded when it is met, the
cost sees the verdict's moment, and every correction carries the departure floor measured on
the taught points."""

from __future__ import annotations

import numpy as np

from tests.support.loop_spy import ScriptedFollower, spy_on_correct
from touchpath.method.contact import Contact
from touchpath.method.guards import GUARD_LOCAL_FLOOR
from touchpath.method.loop import run_correction_loop
from touchpath.method.params import preset
from touchpath.method.turn_sense import DROP, shape_of

IDENTITY = [0.0, 0.0, 0.0, 1.0]
X_TAUGHT = np.array([[0.2, 0.0, 0.4, 0, 0, 0], [0.4, 0.0, 0.42, 0, 0, 0], [0.6, 0.0, 0.4, 0, 0, 0]])


def _corner() -> Contact:
    """A crate corner struck head-on (a DROP verdict)."""
    f = np.array([-10.0, 0.0, 0.0])
    n = np.cross([0.07, -0.06, 0.0], f)
    return Contact(np.r_[0.4, 0.0, 0.42, 0, 0, 0], np.r_[f, n])


def test_a_corner_contact_is_recorded_dropped_and_corrected_with_the_floor(monkeypatch) -> None:
    """The crate's corner contact gets a DROP verdict in the state; the correction it causes
    sees it without its moment but with its force, and with one local-floor guard row under
    the taught start."""
    seen = spy_on_correct(monkeypatch)
    crate = shape_of([("box", [0.07, 0.06, 0.05], [0, 0, 0], IDENTITY)], IDENTITY)
    result = run_correction_loop(
        X_TAUGHT,
        preset("part_extraction"),
        ScriptedFollower([_corner()]),
        shape=crate,
        max_attempts=3,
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
    seen = spy_on_correct(monkeypatch)
    result = run_correction_loop(
        X_TAUGHT, preset("part_extraction"), ScriptedFollower([_corner()]), max_attempts=3
    )
    assert result.state.turn_verdicts == [0]
    contacts, guards = seen[0]
    assert np.linalg.norm(contacts[0].moment) > 0
    assert len(guards) == 0 or not np.any(guards[:, 0] == GUARD_LOCAL_FLOOR)
