"""Tests of touchpath.simulator.ik: damped-least-squares IK on the tcp site."""

import numpy as np
import pytest

from touchpath.simulator.arm import JOINT_LIMITS, dh_fk
from touchpath.simulator.ik import IKSolver
from touchpath.simulator.model import build_model


@pytest.fixture(scope="module")
def solver() -> IKSolver:
    return IKSolver(build_model())


def test_ik_reaches_random_reachable_poses(solver):
    """IK reaches 100 FK-generated poses within 1e-4 m and 1e-3 rad, inside joint limits."""
    rng = np.random.default_rng(11)
    for _ in range(100):
        q = rng.uniform(JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1])
        T = dh_fk(q)
        res = solver.solve(T[:3, 3], T[:3, :3], np.zeros(6), restarts=10, rng=rng)
        assert res.ok
        T_got = dh_fk(res.q)
        assert np.linalg.norm(T_got[:3, 3] - T[:3, 3]) < 1e-4
        cos = (np.trace(T_got[:3, :3] @ T[:3, :3].T) - 1) / 2
        assert np.arccos(np.clip(cos, -1, 1)) < 1e-3
        assert np.all(res.q >= JOINT_LIMITS[:, 0]) and np.all(res.q <= JOINT_LIMITS[:, 1])


def test_ik_reports_failure_for_unreachable_poses(solver):
    """A target beyond the arm's reach gives ok=False with a large residual, not a wrong q."""
    for target in ([2.0, 0.0, 0.5], [0.0, -1.5, 1.2], [0.0, 0.0, 3.0]):
        res = solver.solve(np.array(target), np.eye(3), np.zeros(6), restarts=3)
        assert not res.ok
        assert res.pos_err > 0.1


def test_path_ik_warm_starts_along_a_line(solver):
    """Path IK follows a 0.3 m line continuously, without joint jumps."""
    q0 = np.array([-1.805, 0.201, -1.727, 0.0, 1.214, -1.805])  # TCP near (0.5, 0, 0.3)
    T0 = dh_fk(q0)
    M = 61
    positions = T0[:3, 3] + np.linspace(0.0, 1.0, M)[:, None] * np.array([0.0, 0.3, 0.1])
    rotations = np.repeat(T0[None, :3, :3], M, axis=0)
    res = solver.solve_path(positions, rotations, q0)
    assert res.ok, res.reason
    assert np.max(np.abs(np.diff(res.q, axis=0))) < 0.1
    for k in (0, M // 2, M - 1):
        np.testing.assert_allclose(dh_fk(res.q[k])[:3, 3], positions[k], atol=1e-5)


def test_path_ik_names_a_full_turn_joint_stopped_at_its_limit(solver):
    """Along a path IK does not wrap a full-turn joint (a wrap is a jump), so a turn about the
    flange's z that drives q6 past +pi fails at the limit, and the reason says so: the
    executor's check then reports kind joint_limit, not a bare ik failure. The other sense
    turns q6 away from the limit and passes."""
    from scipy.spatial.transform import Rotation

    from touchpath.simulator.validate import _ik_kind

    q0 = np.array([-1.805, 0.201, -1.727, 0.0, 1.214, 2.9])
    T0 = dh_fk(q0)
    M = 61
    positions = np.repeat(T0[None, :3, 3], M, axis=0)
    for sense, ok in ((1.0, False), (-1.0, True)):
        turn = [
            Rotation.from_rotvec([0.0, 0.0, sense * 0.6 * t]).as_matrix()
            for t in np.linspace(0, 1, M)
        ]
        rotations = np.array([T0[:3, :3] @ R for R in turn])
        res = solver.solve_path(positions, rotations, q0)
        assert res.ok is ok, res.reason
        if not ok:
            assert "joint 6 at its limit" in res.reason
            assert _ik_kind(res.reason) == "joint_limit"
