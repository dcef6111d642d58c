"""NumPy DH kinematics and damped-least-squares IK of the paper's arm (Table A1)."""

from __future__ import annotations

import numpy as np
import pytest

from touchpath.method.dh_ik import PAPER_ARM_DH, DHArm, PathIK
from touchpath.method.errors import IKError


def _well_conditioned(arm: DHArm, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-2.5, 2.5, (4 * n, 6))
    sv = np.linalg.svd(arm.jacobian(arm.frames(q)), compute_uv=False).min(axis=1)
    return q[sv > 0.05][:n]


def _dh_chain(q: np.ndarray) -> np.ndarray:
    """Flange frame by multiplying Rot_z Trans_z Trans_x Rot_x link by link."""

    def rot_z(t: float) -> np.ndarray:
        c, s = np.cos(t), np.sin(t)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    def rot_x(t: float) -> np.ndarray:
        c, s = np.cos(t), np.sin(t)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])

    def trans(x: float, z: float) -> np.ndarray:
        T = np.eye(4)
        T[0, 3], T[2, 3] = x, z
        return T

    T = np.eye(4)
    for (off, d, a, alpha), qi in zip(PAPER_ARM_DH, q, strict=True):
        T = T @ rot_z(qi + off) @ trans(0, d) @ trans(a, 0) @ rot_x(alpha)
    return T


def test_table_a1_is_the_paper_arm_and_fk_follows_the_dh_convention() -> None:
    """PAPER_ARM_DH holds Table A1, and FK equals the link-by-link product
    Rot_z(theta) Trans_z(d) Trans_x(a) Rot_x(alpha)."""
    assert PAPER_ARM_DH.shape == (6, 4)
    np.testing.assert_allclose(PAPER_ARM_DH[:, 1], [0.106, 0.140, 0.135, 0.428, 0.111, 0.076])
    np.testing.assert_allclose(PAPER_ARM_DH[:, 2], [0, 0.428, 0, 0, 0, 0])
    np.testing.assert_allclose(PAPER_ARM_DH[:, 0], np.pi / 2 * np.array([-1, 1, 1, 0, 0, 1]))
    np.testing.assert_allclose(PAPER_ARM_DH[:, 3], np.pi * np.array([0.5, 1, 0.5, 0.5, -0.5, 0]))
    arm = DHArm()
    for q in np.random.default_rng(1).uniform(-3, 3, (5, 6)):
        np.testing.assert_allclose(arm.frames(q[None])[0, -1], _dh_chain(q), atol=1e-12)


def test_ik_reaches_random_reachable_poses() -> None:
    """Poses made by FK of random joints are reached from a start 0.3 rad off, to 1e-6."""
    arm = DHArm(reference_quat_xyzw=(0.0, 1.0, 0.0, 0.0))
    q = _well_conditioned(arm, 40, seed=7)
    poses = arm.fk(q)
    q0 = q + np.random.default_rng(8).normal(0, 0.3, q.shape)
    res = arm.solve(poses, q0)
    assert res.ok.all()
    back = arm.frames(res.q)[:, -1]
    want = arm.frames(q)[:, -1]
    np.testing.assert_allclose(back, want, atol=1e-5)


def test_ik_reports_unreachable_poses() -> None:
    """A pose 3 m from the base is reported unreachable, never answered wrongly."""
    arm = DHArm()
    pose = np.array([3.0, 0.0, 0.5, 0.0, 0.0, 0.0])
    res = arm.solve(pose[None], np.zeros(6))
    assert not res.ok[0] and res.pos_err[0] > 1.0
    with pytest.raises(IKError, match="did not reach"):
        arm.solve_pose(pose, np.zeros(6))


def test_path_ik_follows_a_path_with_warm_starts() -> None:
    """Along a smooth path each pose is reached and consecutive joints stay close; the
    callable for the baseline raises IKError once the path leaves the workspace."""
    arm = DHArm()
    q_a = np.array([0.3, 0.4, 0.5, 0.2, 0.6, 0.1])
    q_b = q_a + 0.4
    path = arm.fk(np.linspace(q_a, q_b, 30))
    res = arm.solve_path(path, q_a)
    assert res.ok.all()
    assert np.abs(np.diff(res.q, axis=0)).max() < 0.1
    ik = PathIK(arm, q_a)
    np.testing.assert_allclose(arm.fk(ik(path)), path, atol=1e-5)
    far = path[:3].copy()
    far[:, 0] += 3.0
    with pytest.raises(IKError):
        ik(far)
