"""Moments of short lever arm (MethodParams.min_lever_m, docs/method.md section 11): a contact
whose force passes near the TCP makes the correction translate without turning the object; an
off-centre contact still turns it about the moment."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from touchpath.method.auto_params import MIN_LEVER_FRACTION, auto_params
from touchpath.method.contact import Contact, without_short_levers
from touchpath.method.correction import correct

X_TAUGHT = np.array(
    [[0.40, -0.20, 0.30, 0, 0, 0], [0.40, 0.00, 0.30, 0, 0, 0], [0.40, 0.20, 0.30, 0, 0, 0]],
    dtype=float,
)
SIZE_M = 0.2


def _hit(lever_m: float) -> Contact:
    """Wall ahead of the path (+y), struck at the middle: force -y of 10 N whose line passes
    ``lever_m`` beside the TCP along x, so the moment r x f is about +z."""
    f = np.array([0.0, -10.0, 0.0])
    n = np.cross(np.array([lever_m, 0.0, 0.0]), f)
    return Contact(np.array([0.40, 0.0, 0.30, 0, 0, 0]), np.concatenate([f, n]))


def _largest_turn(X: np.ndarray) -> float:
    return float(np.max(Rotation.from_rotvec(X[:, 3:]).magnitude()))


def test_short_levers_lose_their_moment_and_keep_their_force() -> None:
    """Below min_lever_m the moment is dropped, at or above it kept; 0 changes nothing."""
    near, far = _hit(0.01), _hit(0.08)
    kept = without_short_levers([near, far], 0.05)
    np.testing.assert_array_equal(kept[0].moment, np.zeros(3))
    np.testing.assert_array_equal(kept[0].force, near.force)
    np.testing.assert_array_equal(kept[1].wrench, far.wrench)
    same = without_short_levers([near, far], 0.0)
    assert all(np.array_equal(a.wrench, b.wrench) for a, b in zip(same, [near, far], strict=True))


def test_auto_preset_sets_the_lever_threshold_from_the_held_objects_size_only() -> None:
    """min_lever_m = MIN_LEVER_FRACTION * L for the held object's size; 0 (every moment kept)
    for a size estimated from the contacts' lever arms or an unknown size."""
    assert auto_params(SIZE_M).min_lever_m == MIN_LEVER_FRACTION * SIZE_M == 0.05
    assert auto_params(SIZE_M, measured=False).min_lever_m == 0.0
    assert auto_params(None).min_lever_m == 0.0


def test_a_near_central_hit_is_corrected_without_turning_the_object() -> None:
    """A 1 cm lever on a 0.2 m object: the corrected path moves but does not turn (< 0.01
    rad); with the paper's rule (min_lever_m = 0) the same contact turns it by more than
    0.1 rad."""
    params = auto_params(SIZE_M)
    contacts = [_hit(0.01)]
    quiet = correct(X_TAUGHT, X_TAUGHT, contacts, params)
    turned = correct(X_TAUGHT, X_TAUGHT, contacts, params.replace(min_lever_m=0.0))
    assert np.max(np.abs(quiet.X[:, :3] - X_TAUGHT[:, :3])) > 0.02
    assert _largest_turn(quiet.X) < 0.01
    assert _largest_turn(turned.X) > 0.1


def test_an_off_centre_hit_still_turns_the_object_about_the_moment_axis() -> None:
    """An 8 cm lever (above L / 4): the moment is kept, and the correction turns the object
    about z (the moment's axis) by more than 0.1 rad at some control point; with that moment
    left out it does not (< 0.01 rad about z). (Which sense the optimum turns is h^v's
    business, tested in test_cost.py.)"""
    params = auto_params(SIZE_M)
    rep = correct(X_TAUGHT, X_TAUGHT, [_hit(0.08)], params)
    unturned = correct(X_TAUGHT, X_TAUGHT, [_hit(0.08)], params.replace(min_lever_m=1.0))
    assert float(np.max(np.abs(rep.X[:, 5]))) > 0.1
    assert float(np.max(np.abs(unturned.X[:, 5]))) < 0.01
