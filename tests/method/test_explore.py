"""Rotation exploration (touchpath.method.explore): the axis each mode makes the cost use, the
contacts as the cost sees them, and when a streak of contacts says the turn is the wrong way."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from touchpath.method.contact import Contact
from touchpath.method.explore import (
    MAX_MODE,
    MIN_TURN_RAD,
    SIMILAR_COS,
    axis_for_mode,
    explored_contacts,
    rotation_change,
    should_reverse,
    turn_about,
)

Array = NDArray[np.float64]
MODES = range(MAX_MODE + 1)


def _wrenches(seed: int, n: int = 20) -> list[tuple[Array, Array]]:
    rng = np.random.default_rng(seed)
    return [(rng.normal(0.0, 10.0, 3), rng.normal(0.0, 1.0, 3)) for _ in range(n)]


@pytest.mark.parametrize("seed", range(3))
def test_every_mode_gives_a_unit_axis_measured_reversed_or_perpendicular(seed: int) -> None:
    """Mode 0 is the moment's unit axis v, mode 1 is -v, modes 2-5 are unit axes
    perpendicular to v; 2/3 (+-e1) are also perpendicular to the force, 4/5 are +-(v x e1),
    and each pair is opposite."""
    for f, n in _wrenches(seed):
        v = n / np.linalg.norm(n)
        axes = {m: axis_for_mode(f, n, m) for m in MODES}
        for a in axes.values():
            assert np.linalg.norm(a) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(axes[0], v, atol=1e-15)
        np.testing.assert_allclose(axes[1], -v, atol=1e-15)
        for m in (2, 3, 4, 5):
            assert abs(axes[m] @ v) < 1e-12
        assert abs(axes[2] @ f) < 1e-9 * np.linalg.norm(f)
        np.testing.assert_allclose(axes[3], -axes[2], atol=1e-15)
        np.testing.assert_allclose(axes[5], -axes[4], atol=1e-15)
        np.testing.assert_allclose(axes[4], np.cross(v, axes[2]), atol=1e-12)


@pytest.mark.parametrize(
    "force",
    [np.zeros(3), np.array([0.0, 0.0, 4.0]), np.array([0.0, 0.0, -2.0])],
    ids=["no force", "force along the moment", "force against the moment"],
)
def test_perpendicular_modes_still_give_perpendicular_unit_axes_without_a_usable_force(
    force: Array,
) -> None:
    """With no force, or a force parallel to the moment (no plane to take e1 from), modes
    2-5 are still four distinct unit axes perpendicular to the moment."""
    n = np.array([0.0, 0.0, 0.5])
    axes = [axis_for_mode(force, n, m) for m in (2, 3, 4, 5)]
    for a in axes:
        assert np.linalg.norm(a) == pytest.approx(1.0, abs=1e-12)
        assert abs(a[2]) < 1e-12
    assert len({tuple(np.round(a, 9)) for a in axes}) == 4


def test_a_contact_without_a_moment_has_no_axis_in_any_mode() -> None:
    """A zero moment gives the zero axis whatever the mode (there is nothing to turn about)."""
    for m in MODES:
        np.testing.assert_array_equal(axis_for_mode(np.array([1.0, 0, 0]), np.zeros(3), m), 0.0)


def _contact(
    rotvec: Array | Sequence[float],
    moment: Array | Sequence[float],
    force: Array | Sequence[float] = (-5.0, 0.0, 0.0),
    position: Array | Sequence[float] = (0.3, 0.0, 0.3),
) -> Contact:
    """A contact at ``position`` with orientation ``rotvec`` and wrench (force, moment)."""
    pose = np.r_[np.asarray(position, float), np.asarray(rotvec, float)]
    return Contact(pose, np.r_[np.asarray(force, float), np.asarray(moment, float)], np.zeros(6))


def test_explored_contacts_turn_only_the_moment() -> None:
    """In modes 1-5 a contact keeps its pose, force, joints and moment magnitude and its
    moment points along the mode's axis; in mode 0 the contact is returned unchanged (the
    same object); modes missing at the end count as 0."""
    rng = np.random.default_rng(5)
    cs = [
        _contact(rng.normal(0, 0.3, 3), rng.normal(0, 1, 3), rng.normal(0, 10, 3))
        for _ in range(MAX_MODE + 2)
    ]
    modes = list(MODES)  # one contact per mode; the last contact has no mode
    seen = explored_contacts(cs, modes)
    assert len(seen) == len(cs)
    assert seen[0] is cs[0] and seen[-1] is cs[-1]
    for c, s, m in zip(cs[1:-1], seen[1:-1], modes[1:], strict=True):
        np.testing.assert_array_equal(s.pose, c.pose)
        np.testing.assert_array_equal(s.force, c.force)
        assert s.joint_positions is not None and c.joint_positions is not None
        np.testing.assert_array_equal(s.joint_positions, c.joint_positions)
        assert np.linalg.norm(s.moment) == pytest.approx(np.linalg.norm(c.moment), rel=1e-12)
        unit = s.moment / np.linalg.norm(s.moment)
        np.testing.assert_allclose(unit, axis_for_mode(c.force, c.moment, m), atol=1e-12)
    # mode 1 reverses the moment exactly
    np.testing.assert_allclose(seen[1].moment, -cs[1].moment, rtol=1e-12)
    # the stored contacts are untouched
    assert all(c is d for c, d in zip(explored_contacts(cs, []), cs, strict=True))


def _streak(angles: list[float], moments: list[Array] | None = None) -> list[Contact]:
    """Contacts whose object orientation is a rotation about z by each angle, with moments
    (default: all along +z, 1 N m)."""
    ms = moments if moments is not None else [np.array([0.0, 0.0, 1.0])] * len(angles)
    return [_contact([0.0, 0.0, a], m) for a, m in zip(angles, ms, strict=True)]


def test_turning_with_the_moment_and_meeting_it_again_is_a_reason_to_reverse() -> None:
    """Three contacts with the same moment (+z), each after the object turned 0.3 rad about
    +z (the sense the mode-0 cost asks for), with no weaker moment: reverse."""
    cs = _streak([0.0, 0.3, 0.6])
    assert should_reverse(cs, [0, 0, 0])
    assert turn_about(cs[0], cs[1], np.array([0.0, 0.0, 1.0])) == pytest.approx(0.3)


def test_the_turn_counts_in_the_sense_of_the_mode_the_cost_used() -> None:
    """The same +z turn under mode 1 (the cost asked for -z) is not a reason to reverse; a
    -z turn under mode 1 is."""
    assert not should_reverse(_streak([0.0, 0.3, 0.6]), [1, 1, 1])
    assert should_reverse(_streak([0.0, -0.3, -0.6]), [1, 1, 1])
    assert not should_reverse(_streak([0.0, -0.3, -0.6]), [0, 0, 0])


def test_a_moment_that_changed_direction_is_no_reason_to_reverse() -> None:
    """When the last moment points elsewhere (here along x, cosine 0 < SIMILAR_COS), the
    turn found a different contact: no reversal."""
    z, x = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    assert not should_reverse(_streak([0.0, 0.3, 0.6], [z, z, x]), [0, 0, 0])
    # just inside the "similar" cone still counts as the same moment
    tilt = np.arccos(SIMILAR_COS) * 0.9
    near = np.array([np.sin(tilt), 0.0, np.cos(tilt)])
    assert should_reverse(_streak([0.0, 0.3, 0.6], [z, z, near]), [0, 0, 0])
    tilt = np.arccos(SIMILAR_COS) * 1.1
    off = np.array([np.sin(tilt), 0.0, np.cos(tilt)])
    assert not should_reverse(_streak([0.0, 0.3, 0.6], [z, z, off]), [0, 0, 0])


def test_a_turn_smaller_than_min_turn_is_no_reason_to_reverse() -> None:
    """Turns below MIN_TURN_RAD between contacts do not count; just above it they do."""
    small = 0.9 * MIN_TURN_RAD
    assert not should_reverse(_streak([0.0, small, 2 * small]), [0, 0, 0])
    big = 1.1 * MIN_TURN_RAD
    assert should_reverse(_streak([0.0, big, 2 * big]), [0, 0, 0])
    # one small step in the streak is enough to say no
    assert not should_reverse(_streak([0.0, big, big + small]), [0, 0, 0])


def test_a_weakening_moment_is_no_reason_to_reverse() -> None:
    """When the moment fell below 0.8 of its predecessor's, turning was easing the contact:
    no reversal; a moment as strong or stronger keeps the verdict."""
    z = np.array([0.0, 0.0, 1.0])
    assert not should_reverse(_streak([0.0, 0.3, 0.6], [z, z, 0.7 * z]), [0, 0, 0])
    assert should_reverse(_streak([0.0, 0.3, 0.6], [z, z, 1.5 * z]), [0, 0, 0])


def test_too_few_contacts_are_no_reason_to_reverse() -> None:
    """A streak of 2 needs 3 contacts; with fewer the answer is no."""
    assert not should_reverse(_streak([0.0, 0.3]), [0, 0])
    assert should_reverse(_streak([0.0, 0.3]), [0, 0], streak=1)


def test_turn_is_measured_about_the_base_axis_whatever_the_start_orientation() -> None:
    """turn_about gives the signed rotation about a base-frame axis between two contact
    orientations, also when the object started tilted."""
    tilt = Rotation.from_rotvec([0.4, 0.0, 0.0])
    after = Rotation.from_rotvec([0.0, 0.0, 0.5]) * tilt
    a, b = _contact(tilt.as_rotvec(), [0, 0, 1.0]), _contact(after.as_rotvec(), [0, 0, 1.0])
    assert turn_about(a, b, np.array([0.0, 0.0, 1.0])) == pytest.approx(0.5, abs=1e-12)
    assert turn_about(a, b, np.array([0.0, 0.0, -1.0])) == pytest.approx(-0.5, abs=1e-12)


def test_rotation_change_is_the_largest_rotation_between_matching_control_points() -> None:
    """Between a path and itself, 0; turning one via point by 0.5 rad (about any axis,
    also from a tilted orientation) and another by 0.2 rad gives 0.5; paths of different
    lengths are compared on their common rows."""
    X = np.zeros((4, 6))
    X[:, 0] = np.linspace(0.0, 0.6, 4)
    X[1, 3:] = [0.3, -0.2, 0.1]
    assert rotation_change(X, X) == 0.0
    Y = X.copy()
    Y[1, 3:] = (Rotation.from_rotvec([0.0, 0.5, 0.0]) * Rotation.from_rotvec(X[1, 3:])).as_rotvec()
    Y[2, 3:] = [0.0, 0.0, 0.2]
    Y[:, :3] += 0.1  # positions do not count
    assert rotation_change(X, Y) == pytest.approx(0.5, abs=1e-12)
    assert rotation_change(Y, X) == pytest.approx(0.5, abs=1e-12)
    longer = np.vstack([Y, [1.0, 0, 0, 0, 0, 2.0]])
    assert rotation_change(X, longer) == pytest.approx(0.5, abs=1e-12)
    assert rotation_change(X[:0], Y[:0]) == 0.0
