"""Wrench noise is a function of the trial seed and the attempt, not of process history."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from touchpath.method.spline import sample_for_execution
from touchpath.protocol.messages import Trajectory
from touchpath.scenes.task import load_task
from touchpath.simulator.mujoco_executor import MujocoExecutor

WALL = Path(__file__).resolve().parents[1] / "integration" / "data" / "wall" / "task.json"


def _traj(attempt: int) -> Trajectory:
    task = load_task(WALL)
    X = np.asarray(task.control_points)
    poses, times = sample_for_execution(X, 0.005, task.tcp_speed_m_s)
    return Trajectory(
        trajectory_id=f"t{attempt}",
        run_id="r",
        attempt=attempt,
        reference_quat_xyzw=task.reference_quat_xyzw,
        poses=poses.tolist(),
        times=times.tolist(),
        control_points=X.tolist(),
        max_tcp_speed_m_s=1.0,
        contact_force_threshold_n=task.contact_force_threshold_n,
    )


def test_same_attempt_gives_the_same_noisy_contact_after_other_work() -> None:
    """Attempt 2 measures the same noisy wrench on a fresh simulator and after attempt 1 ran."""
    fresh = MujocoExecutor(str(WALL), seed=7, noise_sigma=0.5)
    used = MujocoExecutor(str(WALL), seed=7, noise_sigma=0.5)
    used.execute(_traj(1), lambda: False)
    a = fresh.execute(_traj(2), lambda: False)
    b = used.execute(_traj(2), lambda: False)
    assert a.contact is not None and b.contact is not None
    np.testing.assert_array_equal(a.contact.wrench, b.contact.wrench)
    c = MujocoExecutor(str(WALL), seed=8, noise_sigma=0.5).execute(_traj(2), lambda: False)
    assert c.contact is not None
    assert not np.allclose(c.contact.wrench, a.contact.wrench)  # another seed, other noise
