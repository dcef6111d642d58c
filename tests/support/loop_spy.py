"""A scripted follower and a spy on the loop's corrections, for the tests of what each
correction of run_correction_loop is given (tests/method/test_shape_in_loop.py,
tests/method/test_corridor.py)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

import touchpath.method.replan as replan
from touchpath.method.contact import Contact
from touchpath.method.loop import FollowOutcome


class ScriptedFollower:
    """Stops the first follows on the given contacts, one per follow (0.05 m along), then
    reaches the goal (0.4 m)."""

    def __init__(self, contacts: Sequence[Contact]) -> None:
        self.contacts = list(contacts)
        self.calls = 0

    def follow(self, X: np.ndarray, attempt: int) -> FollowOutcome:
        self.calls += 1
        if self.calls > len(self.contacts):
            return FollowOutcome(True, None, 0.4)
        return FollowOutcome(False, self.contacts[self.calls - 1], 0.05)


def spy_on_correct(monkeypatch: Any) -> list[tuple[list[Contact], np.ndarray]]:
    """Record the contacts and guards every correction of the loop is given."""
    seen: list[tuple[list[Contact], np.ndarray]] = []
    real = replan.correct

    def spy(X, X_init, contacts, params, *args, guards=None, **kw):  # type: ignore[no-untyped-def]
        seen.append((list(contacts), np.asarray(guards)))
        return real(X, X_init, contacts, params, *args, guards=guards, **kw)

    monkeypatch.setattr(replan, "correct", spy)
    return seen
