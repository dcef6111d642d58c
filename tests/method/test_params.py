"""Parameter presets and validation."""

from __future__ import annotations

import math

import pytest

from touchpath.method.errors import PlannerError
from touchpath.method.params import MethodParams, preset, preset_names


def test_presets_hold_table_1() -> None:
    """The three presets carry Table 1's values (spot checks of what differs per task)."""
    names = ["auto", "part_box_unloading", "part_extraction", "yarn_cone_removal"]
    assert preset_names() == names
    a, b, c = (preset(n) for n in ("part_box_unloading", "yarn_cone_removal", "part_extraction"))
    assert a.alpha == (1, 1, 2, 2) and b.alpha == (1, 30, 30, 10) and c.alpha == (1, 10, 10, 5)
    assert (a.sigma_p, b.sigma_p, c.sigma_p) == (0.5, 0.05, 0.05)
    assert (a.w1_o, b.w1_o, c.w1_o) == (0.0, 1.0, 1.0)
    assert (a.d_r, b.d_r, c.d_r) == (0.3, 0.05, 0.1)
    assert (b.w_p, b.w_o, c.w_p, c.w_o) == (30.0, 0.5, 20.0, 0.1)
    assert all(p.b_v == math.pi / 12 and p.n_q == 101 and p.e_th == 0.5 for p in (a, b, c))
    assert c.sigma_hat == 0.1 and c.step_position_m == 0.05 and c.step_orientation_rad == 0.3


def test_invalid_values_and_names_are_rejected_with_the_valid_ones_listed() -> None:
    """Bad values, unknown fields and unknown presets raise PlannerError naming the choices."""
    with pytest.raises(PlannerError, match="gamma_p"):
        preset("part_extraction", gamma_p=0.0)
    with pytest.raises(PlannerError, match="valid"):
        preset("part_extraction", nonsense=1)
    with pytest.raises(PlannerError, match="part_extraction"):
        preset("no_such_task")
    with pytest.raises(PlannerError, match="simplex"):
        preset("part_extraction", simplex="random")


def test_params_round_trip_through_dict() -> None:
    """to_dict/from_dict restore an equal parameter set."""
    p = preset("yarn_cone_removal", step_orientation_rad=0.2)
    assert MethodParams.from_dict(p.to_dict()) == p
