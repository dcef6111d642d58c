"""The held object's shape judges each contact's turn (docs/method.md section 13): yield,
turn the other way, or do not turn, by the object's width across the way it moves."""

import numpy as np
import pytest

from touchpath.method.contact import Contact
from touchpath.method.turn_sense import (
    DROP,
    KEEP,
    REVERSE,
    apply_verdicts,
    shape_of,
    turn_verdict,
)

IDENTITY = [0.0, 0.0, 0.0, 1.0]
# A straight path along +x through the contact region (base frame).
X_ALONG_X = np.array([[0.2, 0.0, 0.4, 0, 0, 0], [0.4, 0.0, 0.4, 0, 0, 0], [0.6, 0.0, 0.4, 0, 0, 0]])


def _contact_at(touch: np.ndarray, force: np.ndarray) -> Contact:
    """A contact at TCP (0.4, 0, 0.4), unrotated, whose force acts at ``touch`` (from the TCP)."""
    moment = np.cross(touch, force)
    return Contact(np.r_[0.4, 0.0, 0.4, 0, 0, 0], np.r_[force, moment])


def test_a_crate_hit_on_its_leading_corner_is_not_turned() -> None:
    """A box aligned with its travel gets wider across it whichever way it yaws: the corner
    contact keeps its force and loses its turn."""
    crate = shape_of([("box", [0.07, 0.06, 0.05], [0, 0, 0], IDENTITY)], IDENTITY)
    c = _contact_at(np.array([0.07, -0.06, 0.0]), np.array([-10.0, 0.0, 0.0]))
    assert turn_verdict(X_ALONG_X, c, crate) == DROP


def test_a_slanted_bar_whose_end_meets_a_post_turns_on_against_the_moment() -> None:
    """A bar slanted 0.5 rad from across its travel, hit head-on at its leading end: yielding
    turns it back across the travel (wider), the other sense narrows it: REVERSE."""
    a = 0.5
    quat = [0.0, 0.0, np.sin(-a / 2), np.cos(-a / 2)]  # the bar's long TCP y axis slanted toward +x
    bar = shape_of([("box", [0.02, 0.2, 0.025], [0, 0, 0], quat)], IDENTITY)
    end = np.array([np.sin(a), np.cos(a), 0.0]) * 0.2
    c = _contact_at(end, np.array([-10.0, 0.0, 0.0]))
    assert turn_verdict(X_ALONG_X, c, bar) == REVERSE


def test_a_bar_across_its_travel_yields_as_the_paper_does() -> None:
    """A bar straight across its travel, hit at its end: yielding turns it narrower across the
    travel, so the measured moment is kept."""
    bar = shape_of([("box", [0.02, 0.2, 0.025], [0, 0, 0], IDENTITY)], IDENTITY)
    c = _contact_at(np.array([0.0, 0.2, 0.0]), np.array([-10.0, 0.0, 0.0]))
    assert turn_verdict(X_ALONG_X, c, bar) == KEEP


def test_no_moment_or_a_force_through_the_travel_line_keeps_the_contact() -> None:
    """Without a moment, or with the force's line within a centimetre of the line of travel,
    there is no side to judge by: KEEP."""
    crate = shape_of([("box", [0.07, 0.06, 0.05], [0, 0, 0], IDENTITY)], IDENTITY)
    no_moment = Contact(np.r_[0.4, 0.0, 0.4, 0, 0, 0], np.r_[-10.0, 0.0, 0.0, 0, 0, 0])
    assert turn_verdict(X_ALONG_X, no_moment, crate) == KEEP
    central = _contact_at(np.array([0.07, 0.005, 0.0]), np.array([-10.0, 0.0, 0.0]))
    assert turn_verdict(X_ALONG_X, central, crate) == KEEP


def test_apply_verdicts_negates_or_drops_moments_and_keeps_forces() -> None:
    """REVERSE negates the moment, DROP zeroes it, KEEP and a missing verdict leave it; the
    force and pose are unchanged throughout."""
    c = _contact_at(np.array([0.0, 0.2, 0.0]), np.array([-10.0, 0.0, 0.0]))
    out = apply_verdicts([c, c, c, c], [KEEP, REVERSE, DROP])
    np.testing.assert_array_equal(out[0].moment, c.moment)
    np.testing.assert_array_equal(out[1].moment, -c.moment)
    np.testing.assert_array_equal(out[2].moment, np.zeros(3))
    np.testing.assert_array_equal(out[3].moment, c.moment)
    for o in out:
        np.testing.assert_array_equal(o.force, c.force)
        np.testing.assert_array_equal(o.pose, c.pose)


def test_widths_are_exact_for_every_primitive_kind() -> None:
    """A box's width along an axis is its full size; a cylinder's across its axis is its
    diameter at any turn about that axis, along it its length; a capsule adds its caps; a
    sphere is its diameter whichever way it is turned."""
    from scipy.spatial.transform import Rotation

    ex, ez = np.array([1.0, 0, 0]), np.array([0, 0, 1.0])
    box = shape_of([("box", [0.1, 0.2, 0.3], [0, 0, 0.1], IDENTITY)], IDENTITY)
    assert box.width(Rotation.identity(), ez) == pytest.approx(0.6)
    assert box.size_m == pytest.approx(0.1 + float(np.linalg.norm([0.1, 0.2, 0.3])))
    cyl = shape_of([("cylinder", [0.06, 0.015], [0, 0, 0], IDENTITY)], IDENTITY)
    for a in np.linspace(0, 1.0, 7):  # turning a disc about its own axis changes nothing
        R = Rotation.from_rotvec([0, 0, a])
        assert cyl.width(R, ex) == pytest.approx(0.12)
        assert cyl.width(R, ez) == pytest.approx(0.03)
    cap = shape_of([("capsule", [0.02, 0.08], [0, 0, 0], IDENTITY)], IDENTITY)
    assert cap.width(Rotation.identity(), ez) == pytest.approx(0.20)
    sph = shape_of([("sphere", [0.05], [0.0, 0.0, 0.0], IDENTITY)], IDENTITY)
    assert sph.width(Rotation.from_rotvec([0.3, -0.7, 1.1]), ex) == pytest.approx(0.10)
    with pytest.raises(ValueError):
        shape_of([], IDENTITY)


def test_a_round_part_turned_about_its_own_axis_is_always_kept() -> None:
    """A disc (gear) held flat and struck on its rim: a yaw about its own axis changes no
    width, so its contacts keep the paper's turn whatever the travel direction."""
    gear = shape_of([("cylinder", [0.06, 0.015], [0, 0, 0.02], IDENTITY)], IDENTITY)
    for ang in np.linspace(0, np.pi, 9):
        t = np.array([np.cos(ang), np.sin(ang), 0.0])
        side = np.array([-t[1], t[0], 0.0])
        X = np.vstack([[0.4, 0, 0.4] - 0.2 * t, [0.4, 0, 0.4], [0.4, 0, 0.4] + 0.2 * t])
        X = np.hstack([X, np.zeros((3, 3))])
        c = _contact_at(0.06 * side + 0.02 * t, -10.0 * t)
        assert turn_verdict(X, c, gear) == KEEP


def test_the_verdict_follows_the_contacts_orientation_and_r_ref() -> None:
    """The slanted-bar case built with a non-identity R_ref (TCP x along base z) and the
    contact's own rotation carrying the slant: still REVERSE; the frames compose as
    Rot(r) R_ref."""
    from scipy.spatial.transform import Rotation

    a = 0.5
    r_ref = Rotation.from_rotvec([0, -np.pi / 2, 0])  # TCP x -> base z, TCP z -> base x
    bar_tcp = [("box", [0.025, 0.2, 0.02], [0, 0, 0], IDENTITY)]  # long along TCP y
    shape = shape_of(bar_tcp, r_ref.as_quat())
    slant = np.array([0.0, 0.0, -a])  # about base z: the leading (+y) end swings to +x
    end = Rotation.from_rotvec(slant).apply([0.0, 0.2, 0.0])
    f = np.array([-10.0, 0.0, 0.0])
    c = Contact(np.r_[0.4, 0.0, 0.4, slant], np.r_[f, np.cross(end, f)])
    assert end[0] > 0  # the end leads
    assert turn_verdict(X_ALONG_X, c, shape) == REVERSE


def test_loop_state_keeps_each_contacts_verdict_through_json() -> None:
    """Verdicts are part of the loop state (judged once, when the contact is met), so a
    resumed run corrects with the same ones; older states without them load as KEEP."""
    from touchpath.method.loop import LoopState

    c = _contact_at(np.array([0.0, 0.2, 0.0]), np.array([-10.0, 0.0, 0.0]))
    st = LoopState.start(X_ALONG_X)
    st.contacts, st.axis_modes, st.turn_verdicts = [c, c], [0, 0], [REVERSE, DROP]
    back = LoopState.from_json(st.to_json())
    assert back.turn_verdicts == [REVERSE, DROP]
    old = st.to_dict()
    del old["turn_verdicts"]
    assert LoopState.from_dict(old).turn_verdicts == [KEEP, KEEP]
