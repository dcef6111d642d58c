"""Tests of the scenes through the simulator's MujocoExecutor: the arm following the taught
path meets an obstacle, the hand-made clearing path reaches the goal without contact."""

import uuid

import numpy as np
import pytest

from protocol.messages import Trajectory
from scenes.task import list_scenes, load_task
from simulator.executor import MujocoExecutor
from simulator.scene_dynamics import spline_poses

STEP_M, STEP_RAD = 0.004, 0.02  # sample spacing
TURN_RAD_S = 0.5  # time given to pure rotations


def _trajectory(task, cps) -> Trajectory:
    fine = spline_poses(cps, 4000)
    dp = np.linalg.norm(np.diff(fine[:, :3], axis=0), axis=1)
    dr = np.linalg.norm(np.diff(fine[:, 3:], axis=0), axis=1)
    times = np.concatenate([[0.0], np.cumsum(np.maximum(dp / task.tcp_speed_m_s, dr / TURN_RAD_S))])
    effort = np.concatenate([[0.0], np.cumsum(np.maximum(dp / STEP_M, dr / STEP_RAD))])
    pick = np.unique(np.searchsorted(effort, np.arange(0.0, effort[-1], 1.0)))
    pick = np.append(pick[pick < len(fine) - 1], len(fine) - 1)
    return Trajectory(
        sender="tests.scenes",
        trajectory_id=uuid.uuid4().hex,
        run_id=uuid.uuid4().hex,
        attempt=1,
        reference_quat_xyzw=task.reference_quat_xyzw,
        poses=fine[pick].tolist(),
        times=times[pick].tolist(),
        control_points=cps,
        max_tcp_speed_m_s=1.05 * task.tcp_speed_m_s,
        contact_force_threshold_n=task.contact_force_threshold_n,
    )


@pytest.mark.parametrize("name", list_scenes())
def test_executor_meets_contact_on_taught_path_and_reaches_on_clearing_path(name):
    """MujocoExecutor: taught path -> contact (force over threshold); clearing path -> reached."""
    task = load_task(name)
    ex = MujocoExecutor(name, seed=1, noise_sigma=0.0)
    taught = ex.execute(_trajectory(task, task.control_points), lambda: False)
    assert taught.outcome == "contact", taught.reason
    assert np.linalg.norm(taught.contact.wrench[:3]) > task.contact_force_threshold_n
    clear = ex.execute(_trajectory(task, task.clearing_control_points), lambda: False)
    assert clear.outcome == "reached", clear.reason
    assert clear.distance_m > 0.9 * task.paper.initial_length_m
