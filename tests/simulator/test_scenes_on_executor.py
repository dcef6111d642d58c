"""The shipped scenes on the MuJoCo executor: taught path collides, clearing path is free."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from touchpath.protocol.messages import Trajectory
from touchpath.scenes.task import TaskSpec, list_scenes, load_task
from touchpath.simulator.mujoco_executor import MujocoExecutor
from touchpath.simulator.scene_dynamics import spline_poses


def _trajectory(task: TaskSpec, control_points) -> Trajectory:
    """The spline through ``control_points`` timed at the task speed and 0.5 rad/s."""
    poses = spline_poses(control_points, 201)  # (201, 6)
    seg = np.linalg.norm(np.diff(poses[:, :3], axis=0), axis=1)
    rots = Rotation.from_rotvec(poses[:, 3:])
    turn = (rots[1:] * rots[:-1].inv()).magnitude()
    dt = np.maximum(np.maximum(seg / task.tcp_speed_m_s, turn / 0.5), 1e-6)
    return Trajectory(
        trajectory_id="s",
        run_id="s",
        attempt=1,
        reference_quat_xyzw=task.reference_quat_xyzw,
        poses=poses,
        times=np.concatenate([[0.0], np.cumsum(dt)]),
        control_points=control_points,
        max_tcp_speed_m_s=task.tcp_speed_m_s * 1.05,
        contact_force_threshold_n=task.contact_force_threshold_n,
    )


@pytest.mark.parametrize("name", list_scenes())
def test_taught_path_contacts_and_clearing_path_reaches(name):
    """On each scene the taught path ends in contact; the hand-made clearing path reaches."""
    task = load_task(name)
    ex = MujocoExecutor(name, seed=1)
    res = ex.execute(_trajectory(task, task.control_points), lambda: False)
    assert res.outcome == "contact", res.reason
    assert np.linalg.norm(res.contact.wrench[:3]) > task.contact_force_threshold_n
    if task.clearing_control_points is not None:
        res = ex.execute(_trajectory(task, task.clearing_control_points), lambda: False)
        assert res.outcome == "reached", res.reason or res.contact


def test_cart_moves_during_an_attempt_and_is_parked_after():
    """part_box_unloading: the cart is stepped each tick, triggers, and is parked on reset."""
    if "part_box_unloading" not in list_scenes():
        pytest.skip("scene not shipped")
    task = load_task("part_box_unloading")
    ex = MujocoExecutor("part_box_unloading", seed=1)
    dyn = ex.sim.dynamics
    seen = {"steps": 0, "triggered": False}
    real_step = dyn.step

    def spy(model, data):
        real_step(model, data)
        seen["steps"] += 1
        seen["triggered"] |= dyn.triggered

    dyn.step = spy
    res = ex.execute(_trajectory(task, task.control_points), lambda: False)
    assert seen["steps"] > 100 and seen["triggered"]
    assert res.outcome == "contact"
    # Homing reset the scene: the cart is parked and re-armed for the next attempt.
    assert not dyn.triggered
    np.testing.assert_allclose(ex.sim.data.mocap_pos[dyn.mocap], dyn.parked)
