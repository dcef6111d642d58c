"""The correction loop against the kinematic executor, and its resumable state."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from touchpath.bench.kinematic_scenes import slot_scene, wall_scene
from touchpath.method.contact import Contact
from touchpath.method.loop import FollowOutcome, LoopEvent, LoopState, run_correction_loop
from touchpath.method.params import preset

PE = preset("part_extraction")
PAPER_STEP = PE.replace(limit_turn_step=False, moment_start=False)


def test_wall_across_the_path_is_cleared_by_moving_position_within_5_attempts() -> None:
    """A cube carried into a wall reaches the goal within 5 attempts, by moving its via point
    (not by turning)."""
    X0, executor = wall_scene()
    res = run_correction_loop(X0, PE, executor, max_attempts=5)
    assert res.reached and res.attempts <= 5
    assert res.corrections == len(res.state.contacts) == res.attempts - 1
    moved = np.linalg.norm(res.state.X[1:-1, :3] - X0[1:-1, :3], axis=1).max()
    assert moved > 0.03
    assert np.abs(res.state.X[:, 3:]).max() < PE.b_psi


def test_slot_is_passed_with_orientation_terms_and_not_without() -> None:
    """A bar that only fits through a slot once turned reaches the goal within 20 attempts
    with the paper's orientation terms on; with w_1^o = 0 it does not. The paper's full
    step: with section 17's turn limit this slot is not passed (docs/method.md section 17)."""
    X0, executor = slot_scene()
    on = run_correction_loop(X0, PAPER_STEP, executor, max_attempts=20)
    assert on.reached and on.attempts <= 20
    assert np.linalg.norm(on.state.X[1:-1, 3:], axis=1).max() > 0.9  # turned about 55 deg+
    X0, executor = slot_scene()
    off = run_correction_loop(X0, PAPER_STEP.replace(w1_o=0.0), executor, max_attempts=20)
    assert not off.reached and off.state.status == "gave_up" and off.attempts == 20


def test_loop_reports_events_and_corrections_count_optimisations() -> None:
    """Each attempt emits "followed"; each contact an optimisation and "corrected"; the end
    "finished"; corrections equals the contacts recorded."""
    X0, executor = wall_scene()
    events: list[LoopEvent] = []
    res = run_correction_loop(X0, PE, executor, on_event=events.append)
    kinds = [e.kind for e in events]
    assert kinds[-1] == "finished" and kinds.count("followed") == res.attempts
    assert kinds.count("corrected") == res.corrections == len(res.state.contacts)
    assert all(r.nfev is not None for r in res.state.history[:-1])


class _StopError(Exception):
    pass


@pytest.mark.parametrize("stop_after", ["followed", "corrected"])
def test_state_round_trips_through_json_and_a_resumed_loop_ends_where_an_uninterrupted_one_does(
    stop_after: str,
) -> None:
    """Interrupted after its third event of a kind, saved as JSON and resumed, the loop ends
    with exactly the X (and history) of an uninterrupted run."""
    X0, executor = slot_scene()
    full = run_correction_loop(X0, PE, executor, max_attempts=5)

    saved: list[str] = []

    def interrupt(event: LoopEvent) -> None:
        saved.append(event.state.to_json())
        if event.kind == stop_after and sum(s == stop_after for s in kinds) == 2:
            raise _StopError
        kinds.append(event.kind)

    kinds: list[str] = []
    X0, executor = slot_scene()
    with pytest.raises(_StopError):
        run_correction_loop(X0, PE, executor, max_attempts=5, on_event=interrupt)
    state = LoopState.from_json(json.loads(json.dumps(saved[-1])))
    assert LoopState.from_json(state.to_json()).to_dict() == state.to_dict()
    X0, executor = slot_scene()
    resumed = run_correction_loop(X0, PE, executor, max_attempts=5, state=state)
    np.testing.assert_array_equal(resumed.state.X, full.state.X)
    assert resumed.state.contacts == full.state.contacts
    assert [h.nfev for h in resumed.state.history] == [h.nfev for h in full.state.history]


def test_follower_that_neither_reaches_nor_touches_fails_the_loop() -> None:
    """An executor refusal (no goal, no contact) stops the loop as "failed"."""

    class Refuses:
        def follow(self, X: np.ndarray, attempt: int) -> FollowOutcome:
            return FollowOutcome(False, None, 0.0)

    X0, _ = wall_scene()
    res = run_correction_loop(X0, PE, Refuses())
    assert not res.reached and res.state.status == "failed" and res.corrections == 0


def test_two_point_path_gets_a_via_point_to_optimise() -> None:
    """With only start and goal, the first correction inserts the midpoint and moves it."""
    X0, executor = wall_scene()
    res = run_correction_loop(X0[[0, -1]], PE, executor, max_attempts=5)
    assert res.reached and res.state.X.shape[0] >= 3
    assert res.state.X_init.shape == res.state.X.shape


def test_contact_value_object_validates_and_round_trips() -> None:
    """Contact rejects wrong lengths and NaN, and round-trips through its dict."""
    c = Contact([0, 0, 0.3, 0, 0, 0.1], [1, 2, 3, 0.1, 0.2, 0.3], [0.1] * 6)
    assert Contact.from_dict(json.loads(json.dumps(c.to_dict()))) == c
    with pytest.raises(ValueError):
        Contact([0, 0, 0], [0] * 6)
    with pytest.raises(ValueError):
        Contact([0] * 6, [np.nan] * 6)


_finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=50, deadline=None)
@given(
    X=st.lists(st.lists(_finite, min_size=6, max_size=6), min_size=2, max_size=6),
    wrench=st.lists(_finite, min_size=6, max_size=6),
    joints=st.one_of(st.none(), st.lists(_finite, min_size=1, max_size=7)),
)
def test_any_state_round_trips_through_json_bit_for_bit(X, wrench, joints) -> None:
    """Every finite float of a loop state survives to_json/from_json exactly."""
    state = LoopState.start(np.array(X))
    state.contacts.append(Contact(X[0], wrench, joints))
    back = LoopState.from_json(state.to_json())
    np.testing.assert_array_equal(back.X, state.X)
    assert back.contacts == state.contacts and back.to_dict() == state.to_dict()
