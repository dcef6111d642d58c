"""Re-planning in the correction loop (touchpath.method.loop): corrected paths the executor would
refuse (its dry run, or a rejection before motion) are optimised again, never followed."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from tests.support.replan import (
    PE,
    CheckingFollower,
    RefuseAllChecks,
    RejectingFollower,
    _ball_on_first_correction,
    _first_contact,
)
from touchpath.bench.kinematic_scenes import wall_scene
from touchpath.method.correction import correct
from touchpath.method.explore import explored_contacts
from touchpath.method.guards import AvoidSet
from touchpath.method.loop import (
    MAX_REPLANS,
    LoopEvent,
    LoopState,
    run_correction_loop,
)

Array = NDArray[np.float64]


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
    res = run_correction_loop(X0[[0, -1]], PE, f, max_attempts=10)
    assert res.reached
    assert res.state.X_init.shape == res.state.X.shape


def test_a_rejection_replan_is_announced_as_replanned() -> None:
    """A re-plan after an executor's rejection emits a "replanned" event, as one after a
    refused dry run does."""
    X0, ex = wall_scene()
    events: list[LoopEvent] = []
    run_correction_loop(X0, PE, RejectingFollower(ex, lambda a: a == 2), on_event=events.append)
    assert [e.kind for e in events].count("replanned") == 1
