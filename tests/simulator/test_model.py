"""Tests of touchpath.simulator.model: composing the arm with the scenes and their perturbation."""

import mujoco
import numpy as np
import pytest

from touchpath.scenes.task import list_scenes, load_task
from touchpath.simulator.model import ModelError, Primitive, build_model


def test_bare_model_has_arm_floor_and_1khz_step():
    """build_model(None) is the arm over a floor, 1 ms step, 12 servo actuators."""
    arm = build_model()
    m = arm.model
    assert m.opt.timestep == pytest.approx(0.001)
    assert m.nu == 12 and len(arm.qpos_adr) == 6
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor") >= 0
    assert arm.held_geoms == frozenset()


@pytest.mark.parametrize("name", list_scenes())
def test_scene_model_holds_the_task_object(name):
    """Each shipped scene builds with the task's held-object geoms on body held_object."""
    task = load_task(name)
    arm = build_model(task, seed=0)
    assert len(arm.held_geoms) == len(task.held_object)
    assert all(arm.model.geom_contype[g] for g in arm.held_geoms)


@pytest.mark.parametrize(
    "name", [n for n in list_scenes() if load_task(n).perturbation is not None]
)
def test_seed_perturbs_obstacles_reproducibly(name):
    """The same seed gives the same obstacle placement, another seed a different one."""
    task = load_task(name)
    body = task.perturbation.bodies[0]

    def pos(seed: int) -> np.ndarray:
        m = build_model(task, seed=seed).model
        return m.body_pos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body)].copy()

    np.testing.assert_array_equal(pos(3), pos(3))
    assert not np.allclose(pos(3), pos(4))


def test_unknown_geom_type_is_a_model_error():
    """A held geom of an unknown type raises ModelError naming the valid types."""
    with pytest.raises(ModelError, match="box"):
        build_model(held_geoms=[Primitive("torus", (0.1,))])
