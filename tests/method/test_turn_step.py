"""Turn steps no larger than a contact asks for (docs/method.md section 17): the limit's
value, the shortened step, and that a bar touched next to its fixed start is no longer rolled
and pitched far past the limit in one correction."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.support.cubby import PARAMS, POST, X_TAUGHT
from touchpath.bench.kinematic_scenes import slot_scene
from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.cost import h_psi
from touchpath.method.errors import PlannerError
from touchpath.method.explore import rotation_change
from touchpath.method.loop import run_correction_loop
from touchpath.method.turn_step import H_PSI_SATISFIED, limit_turn, turn_limit_rad


def test_the_limit_is_the_turn_at_which_h_psi_asks_for_nothing_more() -> None:
    """turn_limit_rad is where h^psi (17) has fallen to H_PSI_SATISFIED: 0.33 rad for Table
    1's a_psi = 20 and b_psi = 0.1, and it follows those two parameters."""
    lim = turn_limit_rad(PARAMS)
    assert lim == pytest.approx(0.1 + math.log(99.0) / 20.0)
    assert float(h_psi(lim, PARAMS.a_psi, PARAMS.b_psi)) == pytest.approx(H_PSI_SATISFIED)
    wider = PARAMS.replace(b_psi=0.2, a_psi=10.0)
    assert float(h_psi(turn_limit_rad(wider), 10.0, 0.2)) == pytest.approx(H_PSI_SATISFIED)


def test_a_step_within_the_limit_is_kept_whole() -> None:
    """A step whose control points turn by less than the limit comes back unchanged, share 1."""
    X_to = X_TAUGHT.copy()
    X_to[1] += [0.05, -0.02, 0.01, 0.0, 0.0, -0.2]
    X, share = limit_turn(X_TAUGHT, X_to, 0.33)
    assert share == 1.0
    np.testing.assert_array_equal(X, X_to)


def test_a_longer_turn_is_cut_to_the_limit_with_positions_on_the_same_line() -> None:
    """A step turning the via point 1 rad is shortened so that it turns by the limit, and its
    position moves by the same share of its step (the path stays on the optimiser's line)."""
    X_to = X_TAUGHT.copy()
    X_to[1] += [-0.1, -0.1, -0.1, 0.2, 0.0, -0.98]
    X, share = limit_turn(X_TAUGHT, X_to, 0.33)
    assert 0.2 < share < 0.5
    assert rotation_change(X_TAUGHT, X) == pytest.approx(0.33, abs=1e-6)
    np.testing.assert_allclose(X, X_TAUGHT + share * (X_to - X_TAUGHT), atol=1e-12)


def test_bad_paths_and_limits_are_refused() -> None:
    """Paths of different shapes and a limit that is not a positive number are errors."""
    with pytest.raises(PlannerError, match="both be"):
        limit_turn(X_TAUGHT, X_TAUGHT[:2], 0.3)
    for bad in (0.0, -0.1, float("nan")):
        with pytest.raises(PlannerError, match="turn limit"):
            limit_turn(X_TAUGHT, X_TAUGHT, bad)


def test_a_contact_next_to_the_fixed_start_no_longer_swings_the_bar_across() -> None:
    """For poses 6 cm from the fixed start to turn, the paper's full step rolls and pitches
    the only via point by more than twice the limit (the moment is mostly about -z); with
    the limit no control point turns further than it, and the cost reported is the
    shortened step's."""
    one = PARAMS.replace(moment_start=False)  # the paper's one start (section 18 apart)
    full = correct(X_TAUGHT, X_TAUGHT, [POST], one.replace(limit_turn_step=False))
    limited = correct(X_TAUGHT, X_TAUGHT, [POST], one)
    lim = turn_limit_rad(PARAMS)
    assert full.turn_share == 1.0
    assert rotation_change(X_TAUGHT, full.X_opt) > 2.0 * lim
    assert limited.turn_share < 0.5
    assert rotation_change(X_TAUGHT, limited.X_opt) <= lim + 1e-9
    assert limited.cost_before > limited.cost_after > full.cost_after


def test_a_correction_that_turns_little_is_the_papers() -> None:
    """A contact without a moment (a push straight back) asks for no turn: the correction
    with the limit is exactly the one without it."""
    push = Contact([0.563, 0.111, 0.138, 0, 0, 0], [20.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    with_limit = correct(X_TAUGHT, X_TAUGHT, [push], PARAMS)
    without = correct(X_TAUGHT, X_TAUGHT, [push], PARAMS.replace(limit_turn_step=False))
    assert rotation_change(X_TAUGHT, without.X_opt) <= turn_limit_rad(PARAMS)
    assert with_limit.turn_share == 1.0
    np.testing.assert_array_equal(with_limit.X, without.X)
    assert with_limit.cost_after == without.cost_after


def test_no_correction_in_the_loop_turns_a_control_point_past_the_limit() -> None:
    """In the loop on the kinematic slot (the first contact a 100 N head-on push with an 18
    N m moment), every corrected path turns each control point of the path before it by at
    most the limit, and the attempt records say how much of each step was kept."""
    X0, executor = slot_scene()
    paths: list[np.ndarray] = []
    res = run_correction_loop(
        X0,
        PARAMS,
        executor,
        max_attempts=4,
        on_event=lambda e: paths.append(e.state.X.copy()) if e.kind == "corrected" else None,
    )
    before = [X0, *paths[:-1]]
    lim = turn_limit_rad(PARAMS)
    for old, new in zip(before, paths, strict=True):
        if old.shape == new.shape:
            assert rotation_change(old, new) <= lim + 1e-9
    shares = [r.turn_share for r in res.state.history if r.turn_share is not None]
    assert len(shares) == res.corrections and min(shares) < 1.0
