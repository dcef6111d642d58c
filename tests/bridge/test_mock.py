"""KinematicMockExecutor without a bus: motion, contact wrench signs, rejection, stop."""

from __future__ import annotations

import threading

import numpy as np

from touchpath.bridge.mock import Box, KinematicMockExecutor, wrench_from_boxes
from touchpath.protocol.examples import straight_trajectory

WALL = Box(lower=(0.45, -0.5, 0.0), upper=(0.6, 0.5, 1.0))  # a wall across +x at x = 0.45


def test_free_path_is_reached_with_its_length() -> None:
    """Without obstacles the goal is reached and distance_m is the path length."""
    mock = KinematicMockExecutor()
    result = mock.execute(straight_trajectory(), lambda: False)
    assert result.outcome == "reached"
    assert result.reason == "" and result.contact is None
    assert abs(result.distance_m - 0.1) < 1e-9
    assert mock.state().mode == "idle"
    assert np.allclose(mock.state().tcp_pose[:3], [0.5, 0.0, 0.3])


def test_contact_force_points_out_of_the_obstacle() -> None:
    """Hitting a wall in +x gives a force along -x (on the object, out of the wall)."""
    mock = KinematicMockExecutor(boxes=[WALL])
    result = mock.execute(straight_trajectory(), lambda: False)
    assert result.outcome == "contact" and result.contact is not None
    f = np.asarray(result.contact.wrench[:3])
    assert f[0] < -2.0 and abs(f[1]) < 1e-9 and abs(f[2]) < 1e-9
    # Contact is found within one substep (1 mm) of the surface.
    assert 0.45 <= result.contact.pose[0] <= 0.452
    assert result.homing == "retrace"
    assert np.allclose(result.final_joint_positions[:3], [0.4, 0.0, 0.3])
    assert 0.0 <= result.contact.progress <= 1.0


def test_moment_is_lever_arm_cross_force() -> None:
    """A point 0.1 m above the TCP pushed in -x gives a moment (0.1 z) x f about the TCP."""
    tcp = np.array([0.0, 0.0, 0.0])
    box = Box(lower=(-1.0, -1.0, 0.05), upper=(0.01, 1.0, 1.0))
    wrench = wrench_from_boxes(tcp, np.array([[0.0, 0.0, 0.1]]), [box], 1000.0)
    f, n = wrench[:3], wrench[3:]
    assert f[0] > 0  # nearest face is +x (0.01 m away): pushed out along +x
    assert np.allclose(n, np.cross([0.0, 0.0, 0.1], f))


def test_held_points_follow_the_absolute_orientation() -> None:
    """An object point at +x in the TCP frame, rotated 90 deg about z, lands at +y."""
    mock = KinematicMockExecutor(
        boxes=[Box(lower=(0.35, 0.05, 0.0), upper=(0.45, 0.2, 1.0))],
        points_tcp=[(0.1, 0.0, 0.0)],
    )
    traj = straight_trajectory(start=(0.4, -0.1, 0.3), goal=(0.4, 0.1, 0.3))
    rotated = [[*p[:3], 0.0, 0.0, np.pi / 2] for p in traj.poses]
    traj = traj.model_copy(update={"poses": rotated})
    result = mock.execute(traj, lambda: False)
    assert result.outcome == "contact" and result.contact is not None
    assert result.contact.wrench[1] < 0  # pushed back out of the box's -y face


def test_too_fast_path_is_rejected_without_motion() -> None:
    """A path over the speed limit is rejected with a reason and nothing moves."""
    mock = KinematicMockExecutor()
    traj = straight_trajectory(speed_m_s=0.1)
    fast = traj.model_copy(update={"times": [t / 100 for t in traj.times]})
    result = mock.execute(fast, lambda: False)
    assert result.outcome == "rejected" and "speed" in result.reason
    assert mock.executions == 0


def test_path_outside_workspace_is_rejected() -> None:
    """A pose outside the workspace box is rejected naming the pose."""
    mock = KinematicMockExecutor()
    traj = straight_trajectory(start=(0.4, 0.0, 0.3), goal=(5.0, 0.0, 0.3), speed_m_s=0.1)
    traj = traj.model_copy(update={"max_tcp_speed_m_s": 100.0})
    result = mock.execute(traj, lambda: False)
    assert result.outcome == "rejected" and "workspace" in result.reason


def test_stop_halts_a_paced_execution() -> None:
    """stop() from another thread ends execute with outcome fault and mode stopped."""
    mock = KinematicMockExecutor(time_scale=1.0)
    threading.Timer(0.2, mock.stop).start()
    result = mock.execute(straight_trajectory(), lambda: False)
    assert result.outcome == "fault"
    assert result.distance_m < 0.05
    assert mock.state().mode == "stopped"
    mock.home()
    assert mock.state().mode == "idle"
    assert np.allclose(mock.state().tcp_pose[:3], [0.4, 0.0, 0.3])


def test_the_rotation_check_takes_a_half_turn_and_refuses_beyond_it() -> None:
    """A rotation vector of length pi (+ a rounding ulp: a tool down from an identity R_ref)
    passes the kit's check_rotation; pi + 1e-6 is refused 'invalid' at its pose."""
    from touchpath.bridge.checks import check_rotation

    def turned(angle: float):  # type: ignore[no-untyped-def]
        traj = straight_trajectory()
        poses = [[*p[:3], angle, 0.0, 0.0] for p in traj.poses]
        return traj.model_copy(update={"poses": poses})

    assert check_rotation(turned(np.pi + 4e-16)) is None
    refused = check_rotation(turned(np.pi + 1e-6))
    assert refused is not None and refused.kind == "invalid" and refused.sample == 0
