"""The held object's step schedule (touchpath.method.auto_params.step_scale, docs/method.md
section 12): short first corrections, doubled each time the cell pushes back the same way."""

from __future__ import annotations

import numpy as np
import pytest

from touchpath.method.auto_params import (
    FIRST_STEP_FRACTION,
    auto_params,
    step_scale,
)
from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.errors import PlannerError
from touchpath.planner.job import contact_params, held_size_m
from touchpath.scenes.task import load_task

PUSH_BACK = [-10.0, 0.0, 0.0]  # the cell pushes the object back along -x
PUSH_UP = [0.0, 0.0, 10.0]


def _contact(force: list[float], x: float = 0.3) -> Contact:
    return Contact([x, 0, 0, 0, 0, 0], [*force, 0, 0, 0])


def test_the_first_step_is_a_quarter_and_each_repeat_doubles_it_up_to_the_full_width() -> None:
    """No contact or one: a quarter; each contact whose force repeats its predecessor's
    direction doubles the fraction; it never exceeds 1."""
    assert step_scale([]) == FIRST_STEP_FRACTION == 0.25
    assert step_scale([_contact(PUSH_BACK)]) == 0.25
    assert step_scale([_contact(PUSH_BACK)] * 2) == 0.5
    assert step_scale([_contact(PUSH_BACK)] * 3) == 1.0
    assert step_scale([_contact(PUSH_BACK)] * 8) == 1.0


def test_a_contact_pushing_another_way_does_not_lengthen_the_step() -> None:
    """Forces within about 37 degrees count as a repeat, forces further apart as a new
    obstacle; a moment-only contact is never a repeat and breaks the sequence; repeats anywhere
    in the history count."""
    tilted = [-10.0 * np.cos(0.7), 10.0 * np.sin(0.7), 0.0]  # 40 degrees off PUSH_BACK
    near = [-10.0 * np.cos(0.5), 10.0 * np.sin(0.5), 0.0]  # 29 degrees off: a repeat
    assert step_scale([_contact(PUSH_BACK), _contact(near)]) == 0.5
    assert step_scale([_contact(PUSH_BACK), _contact(tilted)]) == 0.25
    assert step_scale([_contact(PUSH_BACK), _contact(PUSH_UP)]) == 0.25
    moment_only = Contact([0.3, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 1.0])
    assert step_scale([moment_only, moment_only]) == 0.25
    assert step_scale([_contact(PUSH_BACK), moment_only, _contact(PUSH_BACK)]) == 0.25
    history = [_contact(PUSH_BACK), _contact(PUSH_BACK), _contact(PUSH_UP)]
    assert step_scale(history) == 0.5


def test_the_scale_shortens_the_widths_and_keeps_their_clips() -> None:
    """auto_params(L, scale=s) takes s times the diameter's length in every width, the lower
    clips still hold, the lever threshold keeps the object's own size, and a scale outside
    (0, 1] is refused."""
    full, half = auto_params(0.1), auto_params(0.1, scale=0.5)  # D = 0.2 m, then 0.1 m
    assert (full.sigma_p, full.gamma_p, full.b_p, full.d_r) == pytest.approx((0.07, 0.1, 0.08, 0.2))
    assert (half.sigma_p, half.gamma_p, half.b_p, half.d_r) == pytest.approx(
        (0.035, 0.05, 0.04, 0.1)
    )
    assert half.beta_p == half.gamma_p
    assert auto_params(0.02, scale=0.25).sigma_p == 0.03  # the lower clip
    assert half.min_lever_m == full.min_lever_m == pytest.approx(0.025)
    for bad in (0.0, -0.5, 1.5, float("nan")):
        with pytest.raises(PlannerError, match="scale"):
            auto_params(0.4, scale=bad)


def test_a_short_step_moves_the_path_along_the_force_less_far_than_the_full_one() -> None:
    """One contact pushing up at the middle of a straight path: each correction lifts the
    middle control point along the force (the path neither sinks nor slides sideways), and
    the quarter step lifts it less than half as far as the full one."""
    X = np.array([[0, 0, 0, 0, 0, 0], [0.3, 0, 0, 0, 0, 0], [0.6, 0, 0, 0, 0, 0]], dtype=float)
    up = Contact([0.3, 0, 0, 0, 0, 0], [*PUSH_UP, 0, 0, 0])
    lift = {}
    for scale in (0.25, 1.0):
        moved = correct(X, X, [up], auto_params(0.2, scale=scale)).X[1, :3] - X[1, :3]
        assert abs(moved[0]) < 0.01 and abs(moved[1]) < 0.01
        lift[scale] = moved[2]
    assert 0.02 < lift[0.25] < 0.5 * lift[1.0]


def test_an_overridden_width_keeps_its_value_while_the_others_follow_the_schedule() -> None:
    """A task's override of sigma_p holds at the short first step; gamma_p and d_r shrink."""
    task = load_task("part_extraction").model_copy(
        update={"params": "auto", "param_overrides": {"sigma_p": 0.12}}
    )
    derive = contact_params(task)
    assert derive is not None
    short, full = derive([_contact(PUSH_BACK)]), derive([_contact(PUSH_BACK)] * 3)
    assert short.sigma_p == full.sigma_p == 0.12
    assert short.d_r < full.d_r and short.gamma_p <= full.gamma_p


def test_an_auto_task_with_a_held_object_follows_the_step_schedule() -> None:
    """A job's auto task with a held object derives each correction's parameters from its
    size and the contact history's step_scale."""
    task = load_task("part_extraction").model_copy(update={"params": "auto"})
    derive = contact_params(task)
    assert derive is not None
    L = held_size_m(task)
    assert derive([_contact(PUSH_BACK)]) == auto_params(L, scale=0.25)
    assert derive([_contact(PUSH_BACK)] * 2) == auto_params(L, scale=0.5)
    assert derive([_contact(PUSH_BACK)] * 3) == auto_params(L)
