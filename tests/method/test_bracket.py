"""Opposed moments that bracket an attitude (docs/method.md section 16): which contacts
bracket, what the cost then sees, and that a correction stops turning the object past the
attitude where the other contact said the turn was too far."""

from __future__ import annotations

import numpy as np

from tests.support.loop_spy import ScriptedFollower, spy_on_correct
from touchpath.method.bracket import MOMENT_OPPOSED_COS, bracketed, without_bracketed_moments
from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.loop import LoopState, run_correction_loop
from touchpath.method.params import preset
from touchpath.method.spline import evaluate

# A cone pulled off a peg that rises towards the robot (-x): the taught path, Table 1 (b).
X_TAUGHT = np.array(
    [
        [0.3527, -0.3, 0.5718, 0, 0, 0],
        [0.3057, -0.3, 0.5889, 0, 0, 0],
        [0.26, -0.3, 0.57, 0, 0.2, 0],
        [0.25, -0.3, 0.38, 0, 1.22173, 0],
    ]
)
PARAMS = preset("yarn_cone_removal")
REACH_M = 2.0 * PARAMS.b_p
# Pitched nose-up (+0.19 rad about y) the bore's front meets the peg from below: pushed up
# and back, turned -y.
HIGH = Contact([0.261, -0.3, 0.572, 0, 0.186, 0], [-5.1, 0, 4.6, 0, -0.7, 0])
# Pitched the other way (-0.05 rad) near the start, the bore meets the peg from above:
# pushed down, turned +y.
LOW = Contact([0.354, -0.3, 0.593, 0, -0.05, 0], [-0.6, 0, -2.8, 0, 0.5, 0])


def _pitched(c: Contact, pitch: float) -> Contact:
    return Contact(np.r_[c.position, 0.0, pitch, 0.0], c.wrench)


def test_opposed_moments_and_forces_around_an_attitude_bracket_it_in_either_order() -> None:
    """The nose-up contact turned -y and the nose-down one turned +y, pushed from opposite
    sides, bracket the attitude between them, whichever came first."""
    assert bracketed([HIGH, LOW], REACH_M, PARAMS.b_psi) == {0, 1}
    assert bracketed([LOW, HIGH], REACH_M, PARAMS.b_psi) == {0, 1}


def test_a_bracket_needs_both_turns_towards_the_other_attitude_in_either_order() -> None:
    """A contact whose moment is opposed (cosine -0.87) but whose turn from its attitude (also
    rolled 0.3 rad) heads mostly past the other's attitude, by less than b_psi towards it,
    brackets nothing, whichever contact came first; turned 30 degrees the other way about z,
    its turn heads towards the other's attitude and both orders bracket."""
    rolled = np.r_[LOW.position, 0.3, -0.05, 0.0]
    past = Contact(rolled, np.r_[LOW.force, 0.5 * 0.5, 0.5 * 0.866, 0.0])
    assert bracketed([HIGH, past], REACH_M, PARAMS.b_psi) == set()
    assert bracketed([past, HIGH], REACH_M, PARAMS.b_psi) == set()
    towards = Contact(rolled, np.r_[LOW.force, -0.5 * 0.5, 0.5 * 0.866, 0.0])
    assert bracketed([HIGH, towards], REACH_M, PARAMS.b_psi) == {0, 1}
    assert bracketed([towards, HIGH], REACH_M, PARAMS.b_psi) == {0, 1}


def test_diverging_turns_agreeing_forces_narrow_or_distant_contacts_bracket_nothing() -> None:
    """Not a bracket: each contact's turn pointing away from the other's attitude (the
    attitudes swapped), forces from the same side (two walls of a corner), attitudes closer
    than b_psi (one attitude pressed on two features), contacts farther apart than the reach,
    moments not opposed, or a contact without a moment."""
    swapped = [_pitched(HIGH, -0.05), _pitched(LOW, 0.186)]
    assert bracketed(swapped, REACH_M, PARAMS.b_psi) == set()
    same_side = Contact(LOW.pose, [-0.6, 0, 2.8, 0, 0.5, 0])
    assert bracketed([HIGH, same_side], REACH_M, PARAMS.b_psi) == set()
    narrow = _pitched(LOW, HIGH.pose[4] - 0.9 * PARAMS.b_psi)
    assert bracketed([HIGH, narrow], REACH_M, PARAMS.b_psi) == set()
    shifted = HIGH.position + np.array([REACH_M + 0.01, 0.0, 0.0])
    far = Contact(np.r_[shifted, LOW.pose[3:]], LOW.wrench)
    assert bracketed([HIGH, far], REACH_M, PARAMS.b_psi) == set()
    # A moment 45 degrees off the opposite of HIGH's (cosine -0.71 > MOMENT_OPPOSED_COS).
    oblique = Contact(LOW.pose, [-0.6, 0, -2.8, 0.5, 0.5, 0])
    assert MOMENT_OPPOSED_COS < -0.72
    assert bracketed([HIGH, oblique], REACH_M, PARAMS.b_psi) == set()
    still = Contact(LOW.pose, [-0.6, 0, -2.8, 0, 0, 0])
    assert bracketed([HIGH, still], REACH_M, PARAMS.b_psi) == set()


def test_bracketing_contacts_keep_their_forces_and_lose_their_moments() -> None:
    """The cost sees both bracketing contacts with their forces and no moment; a third
    contact outside the bracket keeps its whole wrench."""
    third = Contact([0.25, -0.3, 0.40, 0, 1.2, 0], [0, 0, 3.0, 0, 0.2, 0])
    contacts = [HIGH, LOW, third]
    seen = without_bracketed_moments(contacts, REACH_M, PARAMS.b_psi)
    for c, s in zip(contacts[:2], seen[:2], strict=True):
        np.testing.assert_array_equal(s.force, c.force)
        assert np.all(s.moment == 0)
        np.testing.assert_array_equal(s.pose, c.pose)
    np.testing.assert_array_equal(seen[2].wrench, third.wrench)


def _pitch_early(X: np.ndarray) -> np.ndarray:
    """The pitch (rad) of the path's first 40 % of poses: the cone still on the peg."""
    return evaluate(X, 101)[:40, 4]


def test_after_the_bracket_the_correction_stops_turning_the_cone_further_nose_down() -> None:
    """The first correction answers the nose-up contact by pitching the cone nose-down (past
    0, by 0.25 rad and more: the paper's orientation term asks for a turn well beyond
    b_psi). When the cone then meets the peg from above at -0.05 rad, the paper's cost turns
    it further nose-down still (0.4 rad and more), away from both contacts' attitudes; with
    the bracket the cone's pitch stays within b_psi of the bracket [-0.05, 0.19]."""
    first = correct(X_TAUGHT, X_TAUGHT, [HIGH], PARAMS)
    assert _pitch_early(first.X).min() < -0.25
    contacts = [HIGH, LOW]
    paper = correct(first.X, first.X_init, contacts, PARAMS)
    assert _pitch_early(paper.X).min() < -0.4
    seen = without_bracketed_moments(contacts, REACH_M, PARAMS.b_psi)
    ours = correct(first.X, first.X_init, seen, PARAMS)
    pitch = _pitch_early(ours.X)
    assert pitch.min() > LOW.pose[4] - PARAMS.b_psi, pitch.min()
    assert pitch.max() < HIGH.pose[4] + PARAMS.b_psi, pitch.max()


def test_the_loop_corrects_after_the_second_contact_without_the_pair_s_moments(
    monkeypatch,  # type: ignore[no-untyped-def]
) -> None:
    """In the loop with Table 1's preset, the first correction sees the nose-up contact's
    moment; the second sees both contacts' forces and neither moment."""
    seen = spy_on_correct(monkeypatch)
    result = run_correction_loop(X_TAUGHT, PARAMS, ScriptedFollower([HIGH, LOW]), max_attempts=4)
    assert result.reached
    (first, _), (second, _) = seen[0], seen[-1]
    np.testing.assert_array_equal(first[0].moment, HIGH.moment)
    assert [np.all(c.moment == 0) for c in second] == [True, True]
    np.testing.assert_array_equal(second[1].force, LOW.force)


def test_a_bracketed_newest_contact_has_no_rotation_to_explore() -> None:
    """The re-plan explores the newest contact's rotation only when the cost sees its turn:
    not when the newest contact is in a bracket."""
    from touchpath.method.replan import _latest_bracketed

    st = LoopState.start(X_TAUGHT)
    st.contacts = [HIGH]
    assert not _latest_bracketed(st, PARAMS)
    st.contacts = [HIGH, LOW]
    assert _latest_bracketed(st, PARAMS)
