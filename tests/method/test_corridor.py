"""Passages between opposed contacts (docs/method.md section 15): which contact pairs make a
corridor, what the cost then sees, and that a correction keeps the path between the walls
where the paper's cost sends it into the other one."""

from __future__ import annotations

import numpy as np
import pytest

from tests.support.loop_spy import ScriptedFollower, spy_on_correct
from touchpath.method.auto_params import auto_params
from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.corridor import (
    CORRIDOR_SHARE,
    MIN_HALF_WIDTH_M,
    SAME_ATTITUDE_RAD,
    corridors,
    opposed_pairs,
)
from touchpath.method.guards import GUARD_CORRIDOR
from touchpath.method.loop import run_correction_loop
from touchpath.method.spline import evaluate
from touchpath.method.turn_sense import shape_of

# A cartridge slid +y out of a slot whose walls leave the TCP x in [0.44, 0.455] (the walls'
# contacts below); the taught path drifts towards the robot (-x) while still in the slot.
X_TAUGHT = np.array(
    [[0.45, 0.025, 0.3, 0, 0, 0], [0.41, 0.23, 0.31, 0, 0, 0], [0.36, 0.44, 0.3, 0, 0, 0]]
)
FRONT = Contact([0.44, 0.08, 0.305, 0, 0, 0], [2.2, -0.7, 0.0, 0.0, 0.0, 0.2])
REAR = Contact([0.455, 0.031, 0.304, 0, 0, 0.02], [-2.6, -0.3, -0.5, 0.1, 0.1, -0.5])
REACH_M = 0.2


def test_two_walls_pushing_towards_each_other_make_one_pair_with_their_gap() -> None:
    """The front wall's contact (pushed +x) and the rear wall's (pushed -x, lying +x of it)
    are one pair, whatever their order, with the gap between the TCP positions along the
    forces' axis: 1.5 cm along x, plus what friction tilts that axis towards y."""
    for contacts in ([FRONT, REAR], [REAR, FRONT]):
        ((i, j, gap, axis),) = opposed_pairs(contacts, REACH_M)
        assert (i, j) == (0, 1)
        assert 0.015 < gap < 0.025
        assert abs(axis[0]) > 0.98 and np.linalg.norm(axis) == pytest.approx(1.0)


def test_a_pillar_between_the_contacts_or_a_turned_object_makes_no_pair() -> None:
    """Forces that point away from each other (the second contact lies behind the first's
    force: an obstacle between them, not a passage), forces at 90 degrees, contacts farther
    apart across the axis than the reach, and contacts at attitudes more than
    SAME_ATTITUDE_RAD apart are not pairs."""
    left = Contact([0.40, 0.0, 0.3, 0, 0, 0], [-3.0, 0, 0, 0, 0, 0])
    right = Contact([0.45, 0.0, 0.3, 0, 0, 0], [3.0, 0, 0, 0, 0, 0])
    assert opposed_pairs([left, right], REACH_M) == []
    up = Contact([0.45, 0.0, 0.3, 0, 0, 0], [0, 0, 3.0, 0, 0, 0])
    assert opposed_pairs([FRONT, up], REACH_M) == []
    far = Contact([0.455, 0.031 + 0.25, 0.304, 0, 0, 0], REAR.wrench)
    assert opposed_pairs([FRONT, far], REACH_M) == []
    turned = Contact(np.r_[REAR.position, 0.0, 0.0, SAME_ATTITUDE_RAD + 0.05], REAR.wrench)
    assert opposed_pairs([FRONT, turned], REACH_M) == []


def test_a_pair_loses_its_forces_and_moments_and_becomes_a_corridor_at_its_midpoint() -> None:
    """The cost sees both walls' contacts without force or moment (a third contact keeps
    its wrench), and one corridor guard centred between them along x, half-width a share of
    half the gap, reaching as far as the object's size."""
    third = Contact([0.45, 0.2, 0.35, 0, 0, 0], [0.0, 0.0, -4.0, 0.1, 0.0, 0.0])
    seen, rows = corridors([FRONT, REAR, third], REACH_M)
    assert np.all(seen[0].wrench == 0) and np.all(seen[1].wrench == 0)
    np.testing.assert_array_equal(seen[2].wrench, third.wrench)
    np.testing.assert_array_equal(seen[0].pose, FRONT.pose)
    (row,) = rows
    assert row[0] == GUARD_CORRIDOR
    np.testing.assert_allclose(row[1:4], 0.5 * (FRONT.position + REAR.position))
    assert abs(row[4]) > 0.99  # the axis is (nearly) x
    gap = opposed_pairs([FRONT, REAR], REACH_M)[0][2]
    assert row[8] == pytest.approx(CORRIDOR_SHARE * 0.5 * gap)
    touching = Contact(np.r_[FRONT.position + np.array([0.001, 0, 0]), 0, 0, 0], REAR.wrench)
    (tight,) = corridors([FRONT, touching], REACH_M)[1]
    assert tight[8] == MIN_HALF_WIDTH_M  # a 1 mm gap: the floor of the half-width
    assert row[7] == REACH_M
    unpaired, none = corridors([FRONT, third], REACH_M)
    assert none.shape == (0, 10)
    assert all(
        np.array_equal(a.wrench, b.wrench) for a, b in zip(unpaired, [FRONT, third], strict=True)
    )


def _offsets_in_slot(X: np.ndarray, row: np.ndarray) -> np.ndarray:
    """The offsets (m) along the corridor's axis from its centre of the path's poses in the
    slot (y in [0.03, 0.15]: the cartridge is in the slot up to y = 0.225)."""
    P = evaluate(X, 401)
    inside = (P[:, 1] >= 0.03) & (P[:, 1] <= 0.15)
    return (P[inside, :3] - row[1:4]) @ row[4:7]


def test_a_correction_between_two_walls_keeps_the_path_in_the_middle_of_the_passage() -> None:
    """With the corridor, the corrected path stays within the corridor's half-width (plus
    1 mm) of its centre along the whole slot, where the taught path drifts 3 cm towards the
    robot. Without the corridor it does not: the contacts merely left out leave the taught
    drift, and the paper's cost on the two walls' contacts pushes the path 8 cm and more off
    (its position terms reach 5 cm along each force, far more than the 1.5 cm of play)."""
    params = auto_params(REACH_M, scale=0.25)
    contacts = [FRONT, REAR]
    seen, rows = corridors(contacts, REACH_M)
    h = rows[0, 8]
    with_corridor = correct(X_TAUGHT, X_TAUGHT, seen, params, guards=rows, insertion=False)
    left_out = correct(X_TAUGHT, X_TAUGHT, seen, params, insertion=False)
    paper = correct(X_TAUGHT, X_TAUGHT, contacts, params, insertion=False)
    off = _offsets_in_slot(with_corridor.X, rows[0])
    assert np.abs(off).max() < h + 0.001, (off.min(), off.max(), h)
    for X in (X_TAUGHT, left_out.X, paper.X):
        assert np.abs(_offsets_in_slot(X, rows[0])).max() > h + 0.01


def test_each_contact_pairs_with_its_nearest_opposite_wall() -> None:
    """A wall contact with two opposite contacts (1 cm and 4 cm away) pairs with the nearer
    one, and the farther one pairs with it too (it is that contact's nearest opposite wall):
    every contact with an opposite wall leaves the cost. A gap at or above ``max_gap_m``
    makes no pair."""
    a = Contact([0.40, 0.0, 0.3, 0, 0, 0], [3.0, 0, 0, 0, 0, 0])
    near = Contact([0.41, 0.0, 0.3, 0, 0, 0], [-3.0, 0, 0, 0, 0, 0])
    far = Contact([0.44, 0.0, 0.3, 0, 0, 0], [-3.0, 0, 0, 0, 0, 0])
    pairs = opposed_pairs([a, far, near], REACH_M)
    assert [(i, j) for i, j, _, _ in pairs] == [(0, 1), (0, 2)]
    assert [g for _, _, g, _ in pairs] == pytest.approx([0.04, 0.01])
    seen, rows = corridors([a, far, near], REACH_M)
    assert all(np.all(c.wrench == 0) for c in seen) and len(rows) == 2
    assert opposed_pairs([a, near], REACH_M, max_gap_m=0.0099) == []
    assert len(opposed_pairs([a, near], REACH_M, max_gap_m=0.0101)) == 1


def test_the_loop_with_a_shape_corrects_after_the_second_wall_with_a_corridor(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """In the loop with a held object's shape, the first correction (one wall) sees the
    wall's force and no corridor; the second (both walls) sees neither wall's wrench and one
    corridor guard row; without a shape (Table 1's presets) no corridor is made."""
    seen = spy_on_correct(monkeypatch)
    cartridge = shape_of([("box", [0.03, 0.1, 0.04], [0.0, -0.1, 0.0], [0, 0, 0, 1])], [0, 0, 0, 1])
    result = run_correction_loop(
        X_TAUGHT,
        auto_params(cartridge.size_m),
        ScriptedFollower([FRONT, REAR]),
        shape=cartridge,
        max_attempts=4,
    )
    assert result.reached
    (first, g1), (second, g2) = seen[0], seen[-1]
    np.testing.assert_array_equal(first[0].force, FRONT.force)
    assert not np.any(g1[:, 0] == GUARD_CORRIDOR)
    assert all(np.all(c.wrench == 0) for c in second)
    assert np.sum(g2[:, 0] == GUARD_CORRIDOR) == 1
    seen.clear()
    run_correction_loop(
        X_TAUGHT, auto_params(cartridge.size_m), ScriptedFollower([FRONT, REAR]), max_attempts=4
    )
    assert not any(np.any(g[:, 0] == GUARD_CORRIDOR) for _, g in seen if len(g))


def test_a_paired_newest_contact_has_no_rotation_to_explore() -> None:
    """The re-plan explores the newest contact's rotation only when the cost sees its turn:
    not when it is in an opposed pair (as for a dropped turn), and always without a shape."""
    from touchpath.method.loop import LoopState
    from touchpath.method.replan import _latest_paired

    cartridge = shape_of([("box", [0.03, 0.1, 0.04], [0.0, -0.1, 0.0], [0, 0, 0, 1])], [0, 0, 0, 1])
    params = auto_params(cartridge.size_m)
    st = LoopState.start(X_TAUGHT)
    st.contacts = [FRONT]
    assert not _latest_paired(st, cartridge, params)
    st.contacts = [FRONT, REAR]
    assert _latest_paired(st, cartridge, params)
    assert not _latest_paired(st, None, params)
