"""A second optimiser start turned about the newest contact's moment (docs/method.md section
18): the start itself, that the lower minimum is kept, and that a bar touched next to its
fixed start is turned about the contact's moment instead of being rolled and pitched."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tests.support.cubby import PARAMS, POST, X_TAUGHT
from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.cost import h_psi
from touchpath.method.errors import PlannerError
from touchpath.method.moment_start import moment_start, start_turn_rad
from touchpath.method.turn_step import turn_limit_rad

# Part extraction's first contact (tests/support/cubby.py): its moment mostly about -z, the
# turn that lets the bar out between the posts.
AXIS = POST.moment / np.linalg.norm(POST.moment)


def _via_turn(X: np.ndarray) -> np.ndarray:
    """The via point's turn from the taught path (which has none), base frame, rad."""
    return Rotation.from_rotvec(X[1, 3:]).as_rotvec()


def test_the_start_turn_is_twice_b_psi() -> None:
    """The second start turns by 2 b_psi (0.2 rad for Table 1), where h^psi (17) has fallen
    to 0.12, short of the turn limit."""
    turn = start_turn_rad(PARAMS)
    assert turn == pytest.approx(0.2)
    assert float(h_psi(turn, PARAMS.a_psi, PARAMS.b_psi)) == pytest.approx(
        1.0 / (1.0 + np.exp(PARAMS.a_psi * PARAMS.b_psi))
    )
    assert turn < turn_limit_rad(PARAMS)


def test_the_start_turns_only_the_interior_points_about_the_moment() -> None:
    """Each interior control point is turned by the angle about the moment's unit axis
    (applied in the base frame); positions, start and goal are untouched."""
    X = X_TAUGHT.copy()
    X[1, 3:] = [0.1, -0.2, 0.05]
    out = moment_start(X, [POST], 0.2)
    assert out is not None
    np.testing.assert_array_equal(out[[0, -1]], X[[0, -1]])
    np.testing.assert_array_equal(out[:, :3], X[:, :3])
    rel = Rotation.from_rotvec(out[1, 3:]) * Rotation.from_rotvec(X[1, 3:]).inv()
    np.testing.assert_allclose(rel.as_rotvec(), 0.2 * AXIS, atol=1e-12)


def test_no_second_start_without_a_moment_interior_points_or_turn() -> None:
    """A contact without a moment, a path of start and goal only, no contacts, or a zero
    turn give no second start; a bad path or a turn that is not finite is an error."""
    push = Contact([0.565, 0.111, 0.136, 0, 0, 0], [20.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert moment_start(X_TAUGHT, [push], 0.2) is None
    assert moment_start(X_TAUGHT[[0, -1]], [POST], 0.2) is None
    assert moment_start(X_TAUGHT, [], 0.2) is None
    assert moment_start(X_TAUGHT, [POST], 0.0) is None
    with pytest.raises(PlannerError, match="must be"):
        moment_start(X_TAUGHT[:, :3], [POST], 0.2)
    with pytest.raises(PlannerError, match="finite"):
        moment_start(X_TAUGHT, [POST], float("nan"))


def test_the_second_start_finds_the_turn_that_frees_the_bar() -> None:
    """With the paper's full step, the single start's optimum rolls and pitches the via point:
    most of its turn is about other axes than the moment's. The second start's optimum turns
    it about the moment (the yaw out between the posts) at about half the cost, and is kept."""
    full = PARAMS.replace(limit_turn_step=False)
    single = correct(X_TAUGHT, X_TAUGHT, [POST], full.replace(moment_start=False))
    both = correct(X_TAUGHT, X_TAUGHT, [POST], full)
    t1, t2 = _via_turn(single.X_opt), _via_turn(both.X_opt)
    assert not single.turned_start and both.turned_start
    assert abs(float(t1 @ AXIS)) < 0.5 * float(np.linalg.norm(t1))
    assert float(t2 @ AXIS) > 0.9 * float(np.linalg.norm(t2)) > 0.5
    assert both.cost_after < 0.6 * single.cost_after


def test_with_the_turn_limit_the_step_turns_about_the_moment() -> None:
    """Under section 17's limit the kept step is the turn limit's share of the second start's
    optimum: the via point turns by the limit, nearly all of it about the moment's axis."""
    rep = correct(X_TAUGHT, X_TAUGHT, [POST], PARAMS)
    turn = _via_turn(rep.X_opt)
    assert rep.turned_start and rep.turn_share < 1.0
    assert float(turn @ AXIS) > 0.95 * turn_limit_rad(PARAMS)


@pytest.mark.parametrize(
    "wrench",
    [
        [18.95, 0.012, -3.778, -0.145, -0.123, -0.74],
        [10.3, -0.4, 0.0, 0.015, 0.4, -0.8],
        [-5.1, 0.0, 4.6, 0.0, -0.73, 0.0],
        [0.0, 12.0, 0.0, 0.9, 0.0, 0.3],
        [0.0, -8.0, 3.0, 0.1, 0.0, 0.0],
    ],
)
def test_the_lower_of_the_two_optima_is_kept(wrench: list[float]) -> None:
    """Whatever the contact, the correction's optimum is never above the single start's, and
    when the second start does not win the path is exactly the single start's. The starts
    are judged by their optima, so this is checked with the full step (section 17's cut comes
    after the choice)."""
    c = Contact([0.55, 0.08, 0.13, 0, 0, 0], wrench)
    full = PARAMS.replace(limit_turn_step=False)
    single = correct(X_TAUGHT, X_TAUGHT, [c], full.replace(moment_start=False))
    both = correct(X_TAUGHT, X_TAUGHT, [c], full)
    assert both.cost_after <= single.cost_after
    if not both.turned_start:
        np.testing.assert_array_equal(both.X, single.X)


def test_where_the_papers_start_wins_its_correction_is_kept_exactly() -> None:
    """A push down and back with a small moment about x: the turned start finds no lower
    minimum, and the correction is the paper's one-start correction to the bit."""
    c = Contact([0.55, 0.08, 0.13, 0, 0, 0], [0.0, -8.0, 3.0, 0.1, 0.0, 0.0])
    single = correct(X_TAUGHT, X_TAUGHT, [c], PARAMS.replace(moment_start=False))
    both = correct(X_TAUGHT, X_TAUGHT, [c], PARAMS)
    assert not both.turned_start
    np.testing.assert_array_equal(both.X, single.X)
    assert both.cost_after == single.cost_after
    assert both.nfev > single.nfev  # the second start ran, and lost


def test_the_loop_records_which_start_won() -> None:
    """Each attempt's record says whether its correction came from the turned start, and the
    flag survives the loop state's JSON round trip (a resumed run reports alike)."""
    from touchpath.bench.kinematic_scenes import slot_scene
    from touchpath.method.loop import LoopState, run_correction_loop

    X0, executor = slot_scene()
    res = run_correction_loop(X0, PARAMS, executor, max_attempts=4)
    flags = [r.turned_start for r in res.state.history if r.nfev is not None]
    assert len(flags) == res.corrections and any(flags)
    back = LoopState.from_json(res.state.to_json())
    assert [r.turned_start for r in back.history] == [r.turned_start for r in res.state.history]


def test_the_baseline_and_the_auto_preset_keep_one_start() -> None:
    """The joint-space baseline is the paper's (one start) whatever the flag says, and the
    auto preset switches the second start off (section 18: it lost runs there)."""
    from touchpath.method.auto_params import auto_params

    def ik(poses: np.ndarray) -> np.ndarray:
        return np.array(poses, dtype=float)  # joints = pose coordinates: a smooth stand-in

    a = correct(X_TAUGHT, X_TAUGHT, [POST], PARAMS, method="baseline", ik=ik)
    b = correct(
        X_TAUGHT, X_TAUGHT, [POST], PARAMS.replace(moment_start=False), method="baseline", ik=ik
    )
    assert not a.turned_start
    np.testing.assert_array_equal(a.X, b.X)
    assert a.nfev == b.nfev
    assert not auto_params(0.2).moment_start
