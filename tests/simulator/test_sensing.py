"""Tests of touchpath.simulator.sensing: the TCP wrench estimated from contact joint torques."""

import mujoco
import numpy as np

from touchpath.simulator.ik import IKSolver
from touchpath.simulator.model import Primitive, build_model
from touchpath.simulator.sensing import WrenchSensor
from touchpath.simulator.sim import ArmSim

# Joints with the TCP near (0.5, 0, 0.3) m pointing down (TCP z = -base z).
Q_DOWN = np.array([-1.805, 0.201, -1.727, 0.0, 1.214, -1.805])


def _press(held: Primitive, obstacle: Primitive, depth: float = 0.01) -> np.ndarray:
    """Drive the TCP ``depth`` m down into ``obstacle`` and return the settled true wrench."""
    arm = build_model(held_geoms=[held], obstacles=[obstacle])
    sim, ik = ArmSim(arm), IKSolver(arm)
    p, R = ik.fk(Q_DOWN)
    sim.set_joints(Q_DOWN)
    target = ik.solve(p - np.array([0.0, 0.0, depth]), R, Q_DOWN)
    assert target.ok
    for k in range(400):
        a = min(1.0, k / 200)
        sim.step(Q_DOWN + a * (target.q - Q_DOWN), np.zeros(6))
    return sim.sensor.true_wrench(sim.data)


def test_press_on_plane_gives_force_along_plane_normal():
    """Pressing the object down on a (frictionless) table gives f within 5 deg of +z."""
    # Frictionless, so the arm's anisotropic Cartesian stiffness cannot load the contact
    # sideways; the direction then tests the Jacobian mapping alone.
    held = Primitive("box", (0.02, 0.02, 0.05), (0.0, 0.0, 0.05), condim=1)
    table = Primitive("box", (0.1, 0.1, 0.05), (0.5, 0.0, 0.145), condim=1)
    w = _press(held, table)
    f = w[:3]
    assert np.linalg.norm(f) > 5.0
    angle = np.degrees(np.arccos(f[2] / np.linalg.norm(f)))
    assert angle < 5.0


def test_off_centre_press_gives_moment_about_expected_axis():
    """A bar pressed on a block under one end gives n = r x f about +x (lever along +y)."""
    bar = Primitive("box", (0.02, 0.2, 0.02), (0.0, 0.0, 0.02), condim=1)
    block = Primitive("box", (0.05, 0.03, 0.05), (0.5, 0.15, 0.2), condim=1)
    w = _press(bar, block)
    f, n = w[:3], w[3:]
    assert f[2] > 1.0
    # Contact near y = +0.12..0.18 m from the TCP, force +z: n = r x f points along +x.
    assert n[0] > 0 and np.degrees(np.arccos(n[0] / np.linalg.norm(n))) < 10.0
    lever = n[0] / f[2]
    assert 0.1 < lever < 0.2


def test_noise_std_matches_sigma():
    """With noise on, 1,000 samples of each wrench component have std within 10 % of sigma."""
    sigma = 0.5
    sensor = WrenchSensor(build_model(), noise_sigma=sigma, seed=3)
    samples = np.array([sensor.noise() for _ in range(1000)])  # (1000, 6)
    std = samples.std(axis=0)
    assert np.all(np.abs(std - sigma) < 0.1 * sigma)
    assert np.all(np.abs(samples.mean(axis=0)) < 4 * sigma / np.sqrt(1000))


def test_noise_is_reproducible_from_seed():
    """The same seed gives the same noise sequence; no noise gives exact zeros."""
    arm = build_model()
    a, b = WrenchSensor(arm, 0.1, seed=5), WrenchSensor(arm, 0.1, seed=5)
    np.testing.assert_array_equal([a.noise() for _ in range(10)], [b.noise() for _ in range(10)])
    assert not WrenchSensor(arm).noise().any()


def test_no_contact_gives_zero_wrench():
    """Free motion, joint limits included, gives no external torque and a zero wrench."""
    arm = build_model()
    sim = ArmSim(arm)
    q = Q_DOWN.copy()
    q[0] = np.pi  # at the limit: the limit force must not count as contact
    sim.set_joints(q)
    for _ in range(50):
        sim.step(q + np.array([0.1, 0, 0, 0, 0, 0]), np.zeros(6))
    assert sim.data.nefc > 0
    assert not sim.sensor.external_torques(sim.data).any()
    assert not sim.sensor.true_wrench(sim.data).any()


def test_joint_torque_wrench_equals_summed_contact_forces():
    """pinv(J^T) J_c^T f_c equals the contact forces on the object summed about the TCP."""
    held = Primitive("box", (0.02, 0.2, 0.02), (0.0, 0.0, 0.02))
    block = Primitive("box", (0.05, 0.03, 0.05), (0.5, 0.15, 0.2))
    arm = build_model(held_geoms=[held], obstacles=[block])
    sim, ik = ArmSim(arm), IKSolver(arm)
    p, R = ik.fk(Q_DOWN)
    sim.set_joints(Q_DOWN)
    target = ik.solve(p - np.array([0.0, 0.0, 0.01]), R, Q_DOWN)
    for k in range(300):
        sim.step(Q_DOWN + min(1.0, k / 200) * (target.q - Q_DOWN), np.zeros(6))
    m, d = arm.model, sim.data
    assert d.ncon > 0
    tcp = d.site_xpos[arm.tcp_site]
    expected = np.zeros(6)
    local = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        mujoco.mj_contactForce(m, d, i, local)
        force = c.frame.reshape(3, 3).T @ local[:3]  # world frame, acting on geom2
        sign = 1.0 if c.geom2 in arm.held_geoms else -1.0
        expected[:3] += sign * force
        expected[3:] += np.cross(c.pos - tcp, sign * force)
    tol = 1e-6 * np.abs(expected).max()
    np.testing.assert_allclose(sim.sensor.true_wrench(d), expected, atol=tol)
