"""The ``auto`` preset (touchpath.method.auto_params) and how a job picks it
(touchpath.planner.job): widths
from the held object's size, or from the contacts' lever arms when the task gives none."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from touchpath.method.auto_params import (
    DEFAULT_SIZE_M,
    auto_params,
    geom_extent_m,
    size_from_contacts,
)
from touchpath.method.contact import Contact
from touchpath.method.params import PRESETS, MethodParams, preset, preset_names
from touchpath.planner.job import contact_params, held_size_m, task_params
from touchpath.scenes.task import HeldGeom, TaskSpec, load_task


def _rule(L: float) -> dict[str, float]:
    """The widths the module docstring gives for a held object of bounding radius L (m):
    from its diameter D = 2 L."""
    D = 2 * L
    clear = min(max(0.5 * D, 0.05), 0.10)
    return {
        "sigma_p": min(max(0.35 * D, 0.03), 0.15),
        "gamma_p": clear,
        "beta_p": clear,
        "b_p": min(max(0.4 * D, 0.04), 0.10),
        "d_r": min(max(D, 0.05), 0.30),
    }


def _widths(p: MethodParams) -> dict[str, float]:
    return {k: getattr(p, k) for k in ("sigma_p", "gamma_p", "beta_p", "b_p", "d_r")}


@pytest.mark.parametrize(
    ("size_m", "expected"),
    [
        # small: every width at its lower clip
        (0.02, {"sigma_p": 0.03, "gamma_p": 0.05, "beta_p": 0.05, "b_p": 0.04, "d_r": 0.05}),
        # medium: sigma_p and d_r proportional to D = 2 L, the others at their upper clip
        (0.15, {"sigma_p": 0.105, "gamma_p": 0.10, "beta_p": 0.10, "b_p": 0.10, "d_r": 0.30}),
        # large: every width at its upper clip
        (1.0, {"sigma_p": 0.15, "gamma_p": 0.10, "beta_p": 0.10, "b_p": 0.10, "d_r": 0.30}),
    ],
    ids=["small", "medium", "large"],
)
def test_auto_widths_follow_the_documented_rule(size_m: float, expected: dict[str, float]) -> None:
    """sigma_p = clip(0.35 D, 0.03, 0.15), gamma_p = beta_p = clip(0.5 D, 0.05, 0.10),
    b_p = clip(0.4 D, 0.04, 0.10), d_r = clip(D, 0.05, 0.30) with D = 2 L for a small, a medium
    and a large held object."""
    got = _widths(auto_params(size_m))
    assert got == pytest.approx(expected, rel=1e-12)
    assert got == pytest.approx(_rule(size_m), rel=1e-12)


def test_auto_widths_grow_with_the_object_between_the_clips() -> None:
    """Over sizes from 1 cm to 2 m every width follows the rule and never shrinks as the
    object grows."""
    sizes = np.geomspace(0.01, 2.0, 60)
    rows = [_widths(auto_params(float(L))) for L in sizes]
    for L, got in zip(sizes, rows, strict=True):
        assert got == pytest.approx(_rule(float(L)), rel=1e-12)
    for a, b in itertools.pairwise(rows):
        assert all(b[k] >= a[k] for k in a)


def test_auto_weights_are_part_extractions_with_w_o_from_yarn_cone_removal() -> None:
    """The weights are Table 1(c)'s (part extraction) with the orientation weight of W at
    Table 1(b)'s 0.5, whatever the size."""
    pe, ycr = PRESETS["part_extraction"], PRESETS["yarn_cone_removal"]
    for L in (0.02, 0.15, 1.0):
        p = auto_params(L)
        assert p.alpha == pe.alpha
        assert (p.w1_p, p.w1_o, p.w_p) == (pe.w1_p, pe.w1_o, pe.w_p)
        assert p.w_o == ycr.w_o == 0.5
        assert (p.a_v, p.b_v, p.a_psi, p.b_psi, p.a_p) == (
            pe.a_v,
            pe.b_v,
            pe.a_psi,
            pe.b_psi,
            pe.a_p,
        )


@pytest.mark.parametrize("size", [None, 0.0, -0.3, math.nan, math.inf])
def test_auto_without_a_usable_size_uses_the_default_size(size: float | None) -> None:
    """No size, a non-positive one or a non-finite one gives the parameters of the default
    0.10 m object, every moment kept (an unknown size sets no lever threshold)."""
    assert auto_params(size) == auto_params(DEFAULT_SIZE_M, measured=False)
    assert auto_params(size).min_lever_m == 0.0
    assert DEFAULT_SIZE_M == 0.10


def test_auto_overrides_apply_and_are_validated() -> None:
    """Field overrides replace the derived values; unknown names are an error."""
    p = auto_params(0.15, sigma_p=0.2, insertion=False)
    assert (p.sigma_p, p.insertion, p.d_r) == (0.2, False, 0.30)
    with pytest.raises(ValueError):
        auto_params(0.15, no_such_field=1.0)


def test_the_auto_preset_is_the_default_size_auto_params() -> None:
    """preset("auto") equals auto_params(None) (also with overrides) and is listed."""
    assert preset("auto") == auto_params(None)
    assert preset("auto", d_g=0.02) == auto_params(None, d_g=0.02)
    assert "auto" in preset_names()


def _surface_points(geom_type: str, size: list[float], n: int = 40) -> np.ndarray:
    """Points (P, 3) on the boundary of a MuJoCo primitive at the origin (axis z)."""
    if geom_type == "box":
        g = np.stack(np.meshgrid(*[[-1.0, 1.0]] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
        return g * np.asarray(size)
    if geom_type == "sphere":
        d = np.random.default_rng(0).normal(size=(500, 3))
        return size[0] * d / np.linalg.norm(d, axis=1, keepdims=True)
    r, h = size
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    rim = np.column_stack([r * np.cos(t), r * np.sin(t), np.zeros(n)])
    up = np.array([0.0, 0.0, h])
    if geom_type == "cylinder":
        return np.vstack([rim + up, rim - up])
    caps = np.array([[0.0, 0.0, h + r], [0.0, 0.0, -h - r]])  # capsule tips
    return np.vstack([rim + up, rim - up, caps])


@pytest.mark.parametrize(
    ("geom_type", "size", "radius"),
    [
        ("box", [0.2, 0.04, 0.02], math.sqrt(0.2**2 + 0.04**2 + 0.02**2)),
        ("cylinder", [0.03, 0.1], math.hypot(0.03, 0.1)),
        ("sphere", [0.05], 0.05),
    ],
)
def test_extent_of_a_centred_primitive_is_its_bounding_radius(
    geom_type: str, size: list[float], radius: float
) -> None:
    """At the TCP, a box's extent is the norm of its half-sizes, a cylinder's the distance
    to its rim, a sphere's its radius: the farthest boundary point."""
    assert geom_extent_m(geom_type, size, [0.0, 0.0, 0.0]) == pytest.approx(radius, rel=1e-12)
    far = np.linalg.norm(_surface_points(geom_type, size), axis=1).max()
    assert far == pytest.approx(radius, rel=1e-9)


def test_extent_of_a_centred_capsule_is_its_tip_distance() -> None:
    """A capsule of radius r and half-length h at the TCP reaches h + r, its cap's tip."""
    assert geom_extent_m("capsule", [0.03, 0.1], [0.0, 0.0, 0.0]) == pytest.approx(0.13)


@pytest.mark.parametrize(
    ("geom_type", "size"),
    [("box", [0.2, 0.04, 0.02]), ("cylinder", [0.03, 0.1]), ("capsule", [0.03, 0.1]),
     ("sphere", [0.05])],
)  # fmt: skip
def test_extent_of_an_offset_primitive_bounds_every_point_of_it(
    geom_type: str, size: list[float]
) -> None:
    """Offset from the TCP by pos (any direction, any orientation of the primitive), every
    boundary point lies within the extent, which is |pos| plus the centred extent."""
    rng = np.random.default_rng(1)
    centred = geom_extent_m(geom_type, size, [0.0, 0.0, 0.0])
    pts = _surface_points(geom_type, size)
    for _ in range(10):
        pos = rng.normal(0.0, 0.1, 3).tolist()
        extent = geom_extent_m(geom_type, size, pos)
        assert extent == pytest.approx(np.linalg.norm(pos) + centred, rel=1e-12)
        placed = Rotation.random(random_state=rng).apply(pts) + pos
        assert np.linalg.norm(placed, axis=1).max() <= extent + 1e-12


def _contact(force: list[float], moment: list[float]) -> Contact:
    return Contact(np.zeros(6), np.r_[force, moment])


def test_size_from_contacts_is_the_median_lever_arm() -> None:
    """|n| / |f| per contact with a force (the distance from the TCP to the force's line),
    median over them; contacts without a force are left out."""
    cs = [
        _contact([10.0, 0, 0], [0, 0, 1.0]),  # 0.1 m
        _contact([0, 4.0, 0], [0, 0, 1.2]),  # 0.3 m
        _contact([0, 0, 2.0], [0.1, 0, 0]),  # 0.05 m
        _contact([0, 0, 0], [0, 5.0, 0]),  # no force: no lever arm
    ]
    assert size_from_contacts(cs) == pytest.approx(0.1, rel=1e-12)
    assert size_from_contacts(cs[:2]) == pytest.approx(0.2, rel=1e-12)
    # the arm of a force r x f at r = 0.25 m perpendicular to it is 0.25 m
    r, f = np.array([0.0, 0.25, 0.0]), np.array([3.0, 0.0, 0.0])
    assert size_from_contacts([_contact(list(f), list(np.cross(r, f)))]) == pytest.approx(0.25)


def test_size_from_contacts_is_none_without_forces() -> None:
    """No contacts, or only moment-only contacts, give no size."""
    assert size_from_contacts([]) is None
    assert size_from_contacts([_contact([0, 0, 0], [0, 0, 1.0])]) is None


def _auto_task(**update: object) -> TaskSpec:
    """part_extraction with the auto preset (and further fields changed)."""
    return load_task("part_extraction").model_copy(update={"params": "auto", **update})


def test_auto_task_with_a_held_object_is_sized_by_it() -> None:
    """An auto task's parameters come from its held object's bounding radius (part
    extraction's bar: 0.025 m offset + its half-diagonal), its overrides applied; each
    correction's widths follow the step schedule (tests/method/test_step_scale.py), the full
    ones once the step has grown."""
    task = _auto_task(param_overrides={"d_g": 0.02})
    L = 0.025 + math.sqrt(0.2**2 + 0.04**2 + 0.02**2)
    assert held_size_m(task) == pytest.approx(L, rel=1e-12)
    assert task_params(task) == auto_params(L, d_g=0.02)
    derive = contact_params(task)
    assert derive is not None
    push = _contact([-10.0, 0, 0], [0, 0, 0])
    assert derive([push] * 3) == auto_params(L, d_g=0.02)


def test_held_size_is_the_largest_extent_over_the_held_geoms() -> None:
    """With several held primitives the size is the largest one's extent."""
    geoms = [
        HeldGeom(type="sphere", size=[0.05], pos=[0.0, 0.0, 0.3]),
        HeldGeom(type="box", size=[0.1, 0.1, 0.1], pos=[0.0, 0.0, 0.0]),
    ]
    task = _auto_task(held_object=geoms)
    assert held_size_m(task) == pytest.approx(0.35, rel=1e-12)


def test_auto_task_without_a_held_object_derives_its_parameters_from_the_contacts() -> None:
    """An auto task that gives no held object (a hardware cell) gets parameters re-derived
    from the contacts' median lever arm (with the task's overrides), the default size
    before any contact, and task_params at the default size."""
    task = _auto_task(held_object=[], param_overrides={"d_g": 0.02})
    assert held_size_m(task) is None
    assert task_params(task) == auto_params(None, d_g=0.02)
    derive = contact_params(task)
    assert derive is not None
    assert derive([]) == auto_params(DEFAULT_SIZE_M, measured=False, d_g=0.02)
    cs = [_contact([10.0, 0, 0], [0, 0, 3.0]), _contact([0, 2.0, 0], [0.4, 0, 0])]  # 0.3, 0.2
    assert derive(cs) == auto_params(0.25, measured=False, d_g=0.02)
    assert derive(cs).d_r == pytest.approx(0.25)


def test_a_named_preset_task_gets_neither_auto_nor_contact_parameters() -> None:
    """A task naming a Table 1 preset gets that preset with its overrides, and no
    contact-derived parameters, with or without a held object."""
    task = load_task("part_extraction")
    assert task_params(task) == preset("part_extraction")
    assert contact_params(task) is None
    assert contact_params(task.model_copy(update={"held_object": []})) is None


def test_bad_auto_overrides_are_a_value_error_for_the_job() -> None:
    """A job whose auto task overrides an unknown parameter is refused with ValueError."""
    with pytest.raises(ValueError, match="bad parameters"):
        task_params(_auto_task(param_overrides={"no_such_field": 1.0}))
