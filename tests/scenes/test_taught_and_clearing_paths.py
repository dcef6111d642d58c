"""Tests of the scenes through the simulator's MujocoExecutor: the arm following the taught
path meets an obstacle, the hand-made clearing path reaches the goal without contact, for
every shipped scene and every perturbation seed the benchmarks use. Both trajectories being
accepted (no rejection) is the proof that the arm's IK follows them within its workspace,
joint limits and speeds, away from singularities."""

import uuid

import numpy as np
import pytest

from touchpath.geometry.path import polyline_length
from touchpath.protocol.messages import Trajectory
from touchpath.scenes.task import list_scenes, load_task
from touchpath.simulator.mujoco_executor import MujocoExecutor
from touchpath.simulator.scene_dynamics import spline_poses

STEP_M, STEP_RAD = 0.004, 0.02  # sample spacing
TURN_RAD_S = 0.5  # time given to pure rotations
SEEDS = range(5)  # perturbation seeds every scene must be valid for (the benchmarks' trials)
WRONG_WAY = {  # scene: the rotation axis (base frame) that frees the object, see scenes/README
    "slot_nose_up": (1.0, 0.0, 0.0),  # levelling the nose-up plate
    "bar_between_posts": (0.0, 0.0, 1.0),  # turning the bar on, towards the travel direction
}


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
@pytest.mark.parametrize("seed", SEEDS)
def test_executor_meets_contact_on_taught_path_and_reaches_on_clearing_path(name, seed):
    """MujocoExecutor: taught path -> contact (force over threshold); clearing path -> reached,
    the whole of it."""
    task = load_task(name)
    ex = MujocoExecutor(name, seed=seed, noise_sigma=0.0)
    taught = ex.execute(_trajectory(task, task.control_points), lambda: False)
    assert taught.outcome == "contact", taught.reason
    assert np.linalg.norm(taught.contact.wrench[:3]) > task.contact_force_threshold_n
    assert taught.distance_m > 0.005  # the start itself is free
    clear = ex.execute(_trajectory(task, task.clearing_control_points), lambda: False)
    assert clear.outcome == "reached", clear.reason
    length = polyline_length(spline_poses(task.clearing_control_points, 4000))
    assert clear.distance_m > 0.9 * length


@pytest.mark.parametrize("name", sorted(WRONG_WAY))
@pytest.mark.parametrize("seed", SEEDS)
def test_the_first_contact_moment_turns_the_wrong_way(name, seed):
    """In the two wrong-way scenes the taught path's first contact moment points against the
    rotation that frees the object: turning with the contact makes it worse."""
    task = load_task(name)
    ex = MujocoExecutor(name, seed=seed, noise_sigma=0.0)
    taught = ex.execute(_trajectory(task, task.control_points), lambda: False)
    assert taught.outcome == "contact", taught.reason
    moment = np.asarray(taught.contact.wrench[3:])
    freeing = np.asarray(WRONG_WAY[name])
    assert moment @ freeing < -0.5 * np.linalg.norm(moment)
