"""The simulator's second arm (`touchpath sim --arm ur5e`): Universal Robots' published UR5e
DH parameters in MuJoCo, its own limits, DH and workspace in ExecutorInfo, and a start
configuration found by the simulator (task files carry the paper arm's IK seeds)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from touchpath.bridge.executor_client import ExecutorClient
from touchpath.protocol.session import make_config, open_session
from touchpath.scenes.task import list_scenes
from touchpath.simulator.arm import ARMS, PAPER_ARM, UR5E_ARM, dh_fk
from touchpath.simulator.ik import IKSolver
from touchpath.simulator.model import build_model
from touchpath.simulator.mujoco_executor import MujocoExecutor
from touchpath.simulator.pose import absolute_rotations, quat_xyzw_to_matrix, rotation_error
from touchpath.simulator.scene_dynamics import spline_poses
from touchpath.simulator.server import ARM_NAMES


def test_the_ur5e_table_is_the_published_one_and_the_model_follows_it() -> None:
    """d1..d6, a2, a3 and alpha as Universal Robots publish them; the MuJoCo model's TCP
    equals the DH product at random joints over the +-2 pi range."""
    dh = np.array([list(r) for r in UR5E_ARM.dh])
    np.testing.assert_allclose(dh[:, 1], [0.1625, 0, 0, 0.1333, 0.0997, 0.0996])
    np.testing.assert_allclose(dh[:, 2], [0, -0.425, -0.3922, 0, 0, 0])
    np.testing.assert_allclose(dh[:, 3], np.array([1, 0, 0, 1, -1, 0]) * np.pi / 2)
    np.testing.assert_allclose(dh[:, 0], 0.0)
    np.testing.assert_allclose(UR5E_ARM.joint_limits, [[-2 * np.pi, 2 * np.pi]] * 6)
    arm = build_model(None, arm=UR5E_ARM)
    np.testing.assert_allclose(arm.model.jnt_range[:6], UR5E_ARM.joint_limits)
    ik = IKSolver(arm)
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = rng.uniform(-2 * np.pi, 2 * np.pi, 6)
        p, R = ik.fk(q)
        T = dh_fk(q, UR5E_ARM.dh)
        np.testing.assert_allclose(p, T[:3, 3], atol=1e-9)
        np.testing.assert_allclose(R, T[:3, :3], atol=1e-9)
    assert set(ARM_NAMES) == set(ARMS) and ARMS["paper"] is PAPER_ARM


def test_executor_info_describes_the_arm_it_simulates() -> None:
    """Robot name, DH rows, joint limits and the workspace sphere are the arm's own."""
    for arm in (PAPER_ARM, UR5E_ARM):
        info = MujocoExecutor(None, arm=arm.name).info()
        assert info.robot == arm.robot and info.dof == 6
        np.testing.assert_allclose(info.dh, [list(r) for r in arm.dh])
        np.testing.assert_allclose(info.joint_limits, arm.joint_limits)
        assert info.workspace is not None
        assert tuple(info.workspace.center) == arm.shoulder
        assert info.workspace.radius_m == arm.reach_m
    assert MujocoExecutor(None, arm="ur5e").info().workspace.radius_m == 0.85  # type: ignore[union-attr]


@pytest.mark.parametrize("scene", list_scenes())
def test_the_ur5e_starts_at_the_task_start_without_the_paper_arms_seed(scene: str) -> None:
    """The simulator finds a UR5e configuration at the task's start pose (the file's
    ik_seed_joints_rad are the paper arm's), with joints in [-pi, pi], from which the taught
    path solves on one branch."""
    ex = MujocoExecutor(scene, arm="ur5e")
    task = ex.task
    assert task is not None
    R_ref = quat_xyzw_to_matrix(np.asarray(task.reference_quat_xyzw))
    start = np.asarray(task.control_points[0], dtype=float)
    p, R = ex.ik.fk(ex.home_q)
    np.testing.assert_allclose(p, start[:3], atol=1e-5)
    assert np.linalg.norm(rotation_error(absolute_rotations(start[3:], R_ref)[0], R)) < 1e-4
    assert np.all(np.abs(ex.home_q) <= np.pi + 1e-9)
    path = spline_poses(task.control_points, 60)
    along = ex.ik.solve_path(path[:, :3], absolute_rotations(path[:, 3:], R_ref), ex.home_q)
    assert along.ok, along.reason


@pytest.mark.integration
def test_touchpath_sim_arm_ur5e_serves_the_ur5e(port: int) -> None:
    """`touchpath sim --arm ur5e` publishes the UR5e in its info; an unknown arm is refused
    with exit code 2 before anything goes on the bus."""
    bad = subprocess.run(
        [sys.executable, "-m", "touchpath.cli", "sim", "--arm", "ur10", "--port", str(port)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert bad.returncode == 2 and "ur5e" in bad.stderr, bad.stderr
    cmd = [sys.executable, "-m", "touchpath.cli", "sim", "--arm", "ur5e", "--scene", "bin_rim"]
    proc = subprocess.Popen(
        [*cmd, "--cell", "arms", "--port", str(port)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        with (
            open_session(make_config(port=port)) as session,
            ExecutorClient(session, "arms", heartbeat=False) as client,
        ):
            assert client.wait_executor(60.0)
            info = client.info()
    finally:
        proc.terminate()
        proc.communicate(timeout=20)
    assert info.robot == "universal-robots-ur5e" and info.scene == "bin_rim"
    assert info.dh[1][2] == -0.425 and info.joint_limits[0] == [-2 * np.pi, 2 * np.pi]
