"""Re-planning state (touchpath.method.loop): the re-planning fields round-trip through JSON,
states stored before re-planning existed still load and resume, and a loop resumed during a
re-plan ends where an uninterrupted one does."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from tests.support.replan import (
    NEW_KEYS,
    PE,
    CheckingFollower,
    _ball_on_first_correction,
    _samples,
    _StopError,
)
from touchpath.bench.kinematic_executor import KinematicExecutor
from touchpath.bench.kinematic_scenes import slot_scene, wall_scene
from touchpath.method.loop import (
    MAX_REPLANS,
    FollowOutcome,
    Infeasible,
    LoopEvent,
    LoopState,
    run_correction_loop,
)

Array = NDArray[np.float64]


def _replanned_run() -> LoopState:
    centre, radius = _ball_on_first_correction()
    X0, ex = wall_scene()
    return run_correction_loop(X0, PE, CheckingFollower(ex, centre, radius)).state


def test_state_round_trips_the_replanning_fields_through_json() -> None:
    """avoid, axis_modes, replans, reason and X_moved survive to_json/from_json exactly."""
    st = _replanned_run()
    st.axis_modes = [3]
    st.reason = "a reason"
    assert st.replans >= 1 and st.avoid.rows and st.X_moved is not None
    back = LoopState.from_json(json.loads(json.dumps(st.to_json())))
    assert back.to_dict() == st.to_dict()
    np.testing.assert_array_equal(back.avoid.array(), st.avoid.array())
    assert back.X_moved is not None
    np.testing.assert_array_equal(back.X_moved, st.X_moved)
    assert (back.axis_modes, back.replans, back.reason) == ([3], st.replans, "a reason")
    assert [r.replans for r in back.history] == [r.replans for r in st.history]
    assert [r.rejected for r in back.history] == [r.rejected for r in st.history]


def _old_format(state: LoopState) -> dict[str, Any]:
    """The state as the code before re-planning stored it: no new keys, records without
    ``rejected`` and ``replans``."""
    d = json.loads(state.to_json())
    for key in NEW_KEYS:
        d.pop(key)
    for r in d["history"]:
        r.pop("rejected")
        r.pop("replans")
    return d


def test_a_state_stored_before_replanning_existed_still_loads() -> None:
    """A stored state without the new keys loads with nothing avoided, mode 0 per contact, no
    re-plans, no reason and no moved path, and keeps everything it had."""
    st = _replanned_run()
    old = _old_format(st)
    back = LoopState.from_dict(old)
    assert back.avoid.rows == [] and back.replans == 0
    assert back.axis_modes == [0] * len(st.contacts)  # padded: one mode per contact
    assert back.reason == "" and back.X_moved is None
    np.testing.assert_array_equal(back.X, st.X)
    assert back.contacts == st.contacts and back.status == st.status
    assert [r.nfev for r in back.history] == [r.nfev for r in st.history]
    assert all(not r.rejected and r.replans == 0 for r in back.history)


def test_a_state_stored_before_replanning_existed_resumes_with_a_dry_run() -> None:
    """An old-format state (slot scene, a contact awaiting its correction) resumed with a
    follower whose dry run refuses the first correction (which turns the bar) re-plans and
    carries on instead of crashing."""
    X0, ex = slot_scene()
    saved: list[LoopState] = []

    def stop_at_first_contact(event: LoopEvent) -> None:
        if event.kind == "followed" and event.state.phase == "correct":
            saved.append(LoopState.from_json(event.state.to_json()))
            raise _StopError

    with pytest.raises(_StopError):
        run_correction_loop(X0, PE, ex, on_event=stop_at_first_contact)
    old = LoopState.from_dict(_old_format(saved[0]))

    class RefuseFirstCheck:
        def __init__(self) -> None:
            self.n = 0

        def check(self, X: Array, attempt: int) -> Infeasible | None:
            self.n += 1
            if self.n > 1:
                return None
            poses = _samples(ex, X)
            k = len(poses) // 2
            return Infeasible(poses[k].copy(), k, "singularity", "near a singularity")

        def follow(self, X: Array, attempt: int) -> FollowOutcome:
            return ex.follow(X, attempt)

    res = run_correction_loop(X0, PE, RefuseFirstCheck(), state=old, max_attempts=3)
    assert res.state.replans == 1


@pytest.mark.parametrize("stop_after", ["replanned", "corrected"])
def test_a_loop_resumed_after_a_replan_ends_where_an_uninterrupted_one_does(
    stop_after: str,
) -> None:
    """Interrupted right after its first "replanned" (or "corrected") event, saved as JSON
    and resumed, the re-planning loop ends with exactly the X, contacts, avoided poses and
    re-plan counts of an uninterrupted run."""
    centre, radius = _ball_on_first_correction()
    X0, ex = wall_scene()
    full = run_correction_loop(X0, PE, CheckingFollower(ex, centre, radius))
    assert full.state.replans >= 1

    saved: list[str] = []

    def interrupt(event: LoopEvent) -> None:
        if event.kind == stop_after:
            saved.append(event.state.to_json())
            raise _StopError

    X0, ex = wall_scene()
    with pytest.raises(_StopError):
        run_correction_loop(X0, PE, CheckingFollower(ex, centre, radius), on_event=interrupt)
    state = LoopState.from_json(saved[0])
    X0, ex = wall_scene()
    resumed_follower = CheckingFollower(ex, centre, radius)
    resumed = run_correction_loop(X0, PE, resumed_follower, state=state)
    assert resumed.reached == full.reached
    np.testing.assert_array_equal(resumed.state.X, full.state.X)
    assert resumed.state.contacts == full.state.contacts
    np.testing.assert_array_equal(resumed.state.avoid.array(), full.state.avoid.array())
    assert resumed.state.replans == full.state.replans
    assert [r.replans for r in resumed.state.history] == [r.replans for r in full.state.history]
    assert [r.nfev for r in resumed.state.history] == [r.nfev for r in full.state.history]
    assert all(resumed_follower.refusal(X) is None for X in resumed_follower.followed)


class NearTaught:
    """A dry run that accepts only paths whose via points moved at most ``d_max`` (m) from
    the taught ones: only a shortened step gets through."""

    def __init__(self, ex: KinematicExecutor, X0: Array, d_max: float) -> None:
        self.ex, self.X0, self.d_max = ex, X0, d_max

    def check(self, X: Array, attempt: int) -> Infeasible | None:
        near = (
            X.shape == self.X0.shape and np.abs(X[1:-1, :3] - self.X0[1:-1, :3]).max() <= self.d_max
        )
        if not near:
            poses = _samples(self.ex, X)
            k = len(poses) // 2
            return Infeasible(poses[k].copy(), k, "speed", "too far from the taught path")
        return None

    def follow(self, X: Array, attempt: int) -> FollowOutcome:
        return self.ex.follow(X, attempt)


def test_a_loop_resumed_during_step_shortening_ends_where_an_uninterrupted_one_does() -> None:
    """Interrupted at its 4th "replanned" event (the step-shortening phase), the resumed
    loop ends with the X of an uninterrupted run."""
    X0, ex = wall_scene()
    full = run_correction_loop(X0, PE, NearTaught(ex, X0, 0.021), max_attempts=3)
    saved: list[str] = []

    def interrupt(event: LoopEvent) -> None:
        rec = event.record
        if event.kind == "replanned" and rec is not None and rec.replans == MAX_REPLANS - 1:
            saved.append(event.state.to_json())
            raise _StopError

    X0, ex = wall_scene()
    with pytest.raises(_StopError):
        run_correction_loop(X0, PE, NearTaught(ex, X0, 0.021), max_attempts=3, on_event=interrupt)
    X0, ex = wall_scene()
    state = LoopState.from_json(saved[0])
    resumed = run_correction_loop(X0, PE, NearTaught(ex, X0, 0.021), max_attempts=3, state=state)
    assert resumed.state.status == full.state.status
    np.testing.assert_array_equal(resumed.state.X, full.state.X)
