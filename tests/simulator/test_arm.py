"""Tests of touchpath.simulator.arm: the MuJoCo arm against the DH table of the paper (Table A1)."""

import mujoco
import numpy as np

from touchpath.simulator.arm import JOINT_LIMITS, PAPER_DH, dh_fk
from touchpath.simulator.model import build_model


def test_mujoco_fk_equals_dh_product_at_random_configurations():
    """The tcp site pose of the compiled model equals the Table A1 DH product to 1e-9."""
    arm = build_model()
    data = mujoco.MjData(arm.model)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.uniform(JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1])
        data.qpos[arm.qpos_adr] = q
        mujoco.mj_kinematics(arm.model, data)
        T = dh_fk(q)
        np.testing.assert_allclose(data.site_xpos[arm.tcp_site], T[:3, 3], atol=1e-9)
        np.testing.assert_allclose(data.site_xmat[arm.tcp_site].reshape(3, 3), T[:3, :3], atol=1e-9)


def test_dh_table_is_table_a1():
    """PAPER_DH holds the offsets, d, a and alpha of Table A1."""
    d = [row.d for row in PAPER_DH]
    a = [row.a for row in PAPER_DH]
    assert d == [0.106, 0.140, 0.135, 0.428, 0.111, 0.076]
    assert a == [0.0, 0.428, 0.0, 0.0, 0.0, 0.0]
    offsets = np.array([row.offset for row in PAPER_DH]) / (np.pi / 2)
    np.testing.assert_allclose(offsets, [-1, 1, 1, 0, 0, 1])


def test_only_held_object_geoms_collide():
    """Arm link geoms are visual-only; the held object's geoms collide."""
    from touchpath.simulator.model import Primitive

    arm = build_model(held_geoms=[Primitive("box", (0.02, 0.02, 0.02))])
    m = arm.model
    arm_bodies = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"link{i}") for i in range(1, 7)}
    for g in range(m.ngeom):
        if m.geom_bodyid[g] in arm_bodies:
            assert m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0
    (held,) = arm.held_geoms
    assert m.geom_contype[held] != 0
    assert m.body_mass[arm.held_body] == 0.0


def test_compiled_joint_limits_are_in_radians():
    """The compiled joint ranges equal JOINT_LIMITS in rad, whatever the spec's angle unit."""
    arm = build_model()
    np.testing.assert_allclose(arm.model.jnt_range[:6], JOINT_LIMITS)
