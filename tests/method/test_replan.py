"""Re-planning in the correction loop (touchpath.method.loop): corrected paths the executor would
refuse (its dry run, or a rejection before motion) are optimised again, never followed."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from touchpath.bench.kinematic_executor import KinematicExecutor
from touchpath.bench.kinematic_scenes import slot_scene, wall_scene
from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.explore import explored_contacts
from touchpath.method.guards import AvoidSet
from touchpath.method.loop import (
    MAX_REPLANS,
    FollowOutcome,
    Infeasible,
    LoopEvent,
    LoopState,
    run_correction_loop,
)
from touchpath.method.params import preset
from touchpath.method.spline import sample_for_execution

Array = NDArray[np.float64]
PE = preset("part_extraction")
NEW_KEYS = ("avoid", "axis_modes", "replans", "reason", "X_moved")


class _StopError(Exception):
    """Raised from on_event to interrupt a loop."""


def _samples(ex: KinematicExecutor, X: Array) -> Array:
    """The poses the executor would follow along X (as the kinematic executor samples)."""
    poses, _ = sample_for_execution(X, ex.step_m, ex.speed_m_s)
    return poses


def _first_contact(ex: KinematicExecutor, X0: Array) -> Contact:
    c = ex.follow(X0, 1).contact
    assert c is not None
    ex.followed.clear()
    return c


def _ball_on_first_correction(radius: float = 0.03) -> tuple[Array, float]:
    """A forbidden ball (centre, radius m) around the top of the wall scene's first
    (unguarded) correction, which lifts the path over the wall."""
    X0, ex = wall_scene()
    rep = correct(X0, X0, [_first_contact(ex, X0)], PE)
    poses = _samples(ex, rep.X)
    return poses[int(np.argmax(poses[:, 2])), :3].copy(), radius


class CheckingFollower:
    """The kinematic executor with a dry run that refuses any path whose samples enter a
    forbidden ball (as a singular region in joint space would); records every call."""

    def __init__(self, ex: KinematicExecutor, centre: Array, radius: float) -> None:
        self.ex, self.centre, self.radius = ex, centre, radius
        self.followed: list[Array] = []
        self.checked: list[Array] = []

    def refusal(self, X: Array) -> Infeasible | None:
        """What the dry run says of X: the first sample inside the ball, or None."""
        poses = _samples(self.ex, X)
        inside = np.linalg.norm(poses[:, :3] - self.centre, axis=1) < self.radius
        if not inside.any():
            return None
        k = int(np.argmax(inside))
        return Infeasible(poses[k].copy(), k, "singularity", f"wrist singular at sample {k}")

    def check(self, X: Array, attempt: int) -> Infeasible | None:
        self.checked.append(np.array(X))
        return self.refusal(X)

    def follow(self, X: Array, attempt: int) -> FollowOutcome:
        self.followed.append(np.array(X))
        return self.ex.follow(X, attempt)


class RefuseAllChecks:
    """A dry run that refuses every path it is asked about (at its middle sample)."""

    def __init__(self, ex: KinematicExecutor, kind: str = "joint_limit") -> None:
        self.ex, self.kind = ex, kind
        self.followed: list[Array] = []
        self.checked: list[Array] = []

    def check(self, X: Array, attempt: int) -> Infeasible | None:
        self.checked.append(np.array(X))
        poses = _samples(self.ex, X)
        k = len(poses) // 2
        return Infeasible(poses[k].copy(), k, self.kind, "joint 5 at its limit")

    def follow(self, X: Array, attempt: int) -> FollowOutcome:
        self.followed.append(np.array(X))
        return self.ex.follow(X, attempt)


class RejectingFollower:
    """A follower without a dry run whose executor rejects some attempts before moving
    (``refused``), and otherwise moves; stops the test after ``limit`` follows."""

    def __init__(self, ex: KinematicExecutor, reject: Any, limit: int = 40) -> None:
        self.ex, self.reject, self.limit = ex, reject, limit
        self.calls: list[tuple[int, Array, Infeasible | None]] = []

    def follow(self, X: Array, attempt: int) -> FollowOutcome:
        if len(self.calls) >= self.limit:
            raise RuntimeError(f"{self.limit} follows: the loop does not stop re-planning")
        if self.reject(attempt):
            poses = _samples(self.ex, X)
            k = len(poses) // 2
            bad = Infeasible(poses[k].copy(), k, "ik", "unreachable at the middle")
            self.calls.append((attempt, np.array(X), bad))
            return FollowOutcome(False, None, 0.0, bad)
        self.calls.append((attempt, np.array(X), None))
        return self.ex.follow(X, attempt)


def test_the_forbidden_ball_blocks_the_first_correction_but_not_the_taught_path() -> None:
    """The geometry the re-plan tests rely on: the taught path clears the ball, the
    unguarded first correction enters it."""
    centre, radius = _ball_on_first_correction()
    X0, ex = wall_scene()
    f = CheckingFollower(ex, centre, radius)
    assert f.refusal(X0) is None
    rep = correct(X0, X0, [_first_contact(ex, X0)], PE)
    bad = f.refusal(rep.X)
    assert bad is not None and bad.kind == "singularity"
    assert np.linalg.norm(bad.pose[:3] - centre) < radius


def test_loop_replans_a_correction_the_dry_run_refuses_and_reaches_the_goal() -> None:
    """The first correction enters the forbidden region: the loop re-plans it (counted in the
    state and the record, announced by a "replanned" event with a detail line), follows only
    paths the dry run accepts, and reaches the goal."""
    centre, radius = _ball_on_first_correction()
    X0, ex = wall_scene()
    f = CheckingFollower(ex, centre, radius)
    events: list[LoopEvent] = []
    res = run_correction_loop(X0, PE, f, on_event=events.append)
    assert res.reached and res.state.status == "reached"
    st = res.state
    assert st.replans >= 1 and st.history[0].replans >= 1
    replanned = [e for e in events if e.kind == "replanned"]
    assert len(replanned) == st.replans
    assert replanned[0].record is st.history[0]
    assert "re-plan 1/5" in replanned[0].detail and "singularity" in replanned[0].detail
    assert f.checked and f.refusal(f.checked[0]) is not None  # the refused correction
    np.testing.assert_array_equal(f.followed[0], X0)
    assert all(f.refusal(X) is None for X in f.followed)
    assert not any(np.array_equal(X, f.checked[0]) for X in f.followed)
    assert len(st.avoid.rows) >= 1
    # re-plans are neither attempts nor corrections
    assert res.attempts == len(f.followed) == len(st.history)
    assert res.corrections == len(st.contacts)


def test_checker_refusing_every_correction_ends_failed_after_max_replans() -> None:
    """When the dry run refuses every corrected path, the first correction is re-planned
    exactly MAX_REPLANS times, the run ends "failed" with a reason naming the refusal kind,
    and no refused path is followed (the arm moved only along the taught path)."""
    X0, ex = wall_scene()
    f = RefuseAllChecks(ex, "joint_limit")
    events: list[LoopEvent] = []
    res = run_correction_loop(X0, PE, f, on_event=events.append)
    st = res.state
    assert MAX_REPLANS == 5
    assert not res.reached and st.status == "failed"
    assert st.replans == MAX_REPLANS and st.history[-1].replans == MAX_REPLANS
    assert [e.kind for e in events].count("replanned") == MAX_REPLANS
    assert len(f.checked) == MAX_REPLANS + 1
    assert len(f.followed) == 1 and np.array_equal(f.followed[0], X0)
    assert "joint_limit" in st.reason and f"{MAX_REPLANS} re-plans" in st.reason
    assert res.corrections == 0 and res.attempts == 1
    np.testing.assert_array_equal(st.X, X0)  # the path stays the last one that moved
    assert events[-1].kind == "finished"


def test_max_replans_is_the_loops_limit_per_correction() -> None:
    """max_replans=2 ends the same run after exactly 2 re-plans (3 dry runs)."""
    X0, ex = wall_scene()
    f = RefuseAllChecks(ex, "ik")
    res = run_correction_loop(X0, PE, f, max_replans=2)
    assert res.state.status == "failed" and res.state.replans == 2
    assert len(f.checked) == 3 and "(ik)" in res.state.reason


def test_the_last_two_replans_move_half_then_a_quarter_of_the_way_to_the_optimum() -> None:
    """Re-plans MAX_REPLANS-1 and MAX_REPLANS shorten the step: the path moves half, then a
    quarter of the way from the path that moved to the optimum of the correction with every
    pose avoided so far (no insertion), as _replan's docstring says."""
    X0, ex = wall_scene()
    f = RefuseAllChecks(ex)
    states: list[LoopState] = []

    def keep(event: LoopEvent) -> None:
        if event.kind == "replanned":
            states.append(LoopState.from_json(event.state.to_json()))

    run_correction_loop(X0, PE, f, on_event=keep)
    for n, share in ((MAX_REPLANS - 1, 0.5), (MAX_REPLANS, 0.25)):
        st = states[n - 1]  # the state right before candidate n was proposed
        contacts = explored_contacts(st.contacts, st.axis_modes)
        full = correct(X0, st.X_init, contacts, PE, guards=st.avoid.array(), insertion=False)
        np.testing.assert_allclose(f.checked[n] - X0, share * (full.X_opt - X0), atol=1e-15)


def test_a_rejected_follow_is_replanned_from_the_path_that_moved() -> None:
    """A follower without a dry run whose executor rejects the first corrected path before
    moving: the record says rejected and is not an attempt, the refused pose is avoided, and
    the next path followed is the correction of the last path that moved (the taught one)
    with that pose as a guard; the run reaches the goal."""
    X0, ex = wall_scene()
    contact = _first_contact(ex, X0)
    f = RejectingFollower(ex, lambda attempt: attempt == 2)
    snapshots: list[tuple[str, bool, LoopState]] = []  # the state as each event saw it

    def snapshot(event: LoopEvent) -> None:
        rejected = event.record is not None and event.record.rejected
        snapshots.append((event.kind, rejected, LoopState.from_json(event.state.to_json())))

    res = run_correction_loop(X0, PE, f, on_event=snapshot)
    st = res.state
    assert res.reached
    refused = f.calls[1][2]
    assert refused is not None
    assert [r.rejected for r in st.history] == [False, True, False]
    assert res.attempts == st.moved_attempts == 2
    assert st.replans == 1
    np.testing.assert_array_equal(st.avoid.array()[0, 1:7], refused.pose)
    # right after the rejection the loop is back on the path that moved, to correct it again
    (after,) = [state for kind, rej, state in snapshots if kind == "followed" and rej]
    assert after.phase == "correct"
    assert after.X_moved is not None
    np.testing.assert_array_equal(after.X_moved, X0)
    np.testing.assert_array_equal(after.X, X0)
    avoid = AvoidSet()
    avoid.add(refused.pose)
    expected = correct(X0, X0, [contact], PE, guards=avoid.array())
    np.testing.assert_array_equal(f.calls[2][1], expected.X)
    assert not np.array_equal(f.calls[2][1], f.calls[1][1])


def test_rejections_of_every_corrected_path_end_failed_after_max_replans() -> None:
    """An executor that rejects every corrected path (no dry run) ends the run "failed"
    after MAX_REPLANS re-plans of the first correction, naming the rejection's kind."""
    X0, ex = wall_scene()
    f = RejectingFollower(ex, lambda attempt: attempt > 1, limit=4 * MAX_REPLANS)
    res = run_correction_loop(X0, PE, f)
    assert res.state.status == "failed" and "(ik)" in res.state.reason
    assert res.state.replans == MAX_REPLANS
    assert len(f.calls) == 1 + MAX_REPLANS + 1  # taught, re-plans, the last refused one


def test_a_rejection_replan_is_not_counted_as_a_correction() -> None:
    """After a rejected follow and its re-plan, corrections still equals the contacts."""
    X0, ex = wall_scene()
    f = RejectingFollower(ex, lambda attempt: attempt == 2)
    res = run_correction_loop(X0, PE, f)
    assert res.reached
    assert res.corrections == len(res.state.contacts)


def test_a_rejected_path_that_gained_a_control_point_is_replanned() -> None:
    """A two-point taught path gets a via point in its first correction; when the executor
    rejects that path, the loop re-plans from the two-point path and reaches the goal."""
    X0, ex = wall_scene()
    f = RejectingFollower(ex, lambda attempt: attempt == 2)
    res = run_correction_loop(X0[[0, -1]], PE, f, max_attempts=5)
    assert res.reached
    assert res.state.X_init.shape == res.state.X.shape


def test_a_rejection_replan_is_announced_as_replanned() -> None:
    """A re-plan after an executor's rejection emits a "replanned" event, as one after a
    refused dry run does."""
    X0, ex = wall_scene()
    events: list[LoopEvent] = []
    run_correction_loop(X0, PE, RejectingFollower(ex, lambda a: a == 2), on_event=events.append)
    assert [e.kind for e in events].count("replanned") == 1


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
