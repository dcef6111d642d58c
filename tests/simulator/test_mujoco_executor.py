"""Tests of touchpath.simulator.mujoco_executor: pre-motion checks, contact, homing, reach,
commands."""

import time

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from touchpath.protocol.messages import Command, Trajectory
from touchpath.simulator.arm import dh_fk
from touchpath.simulator.model import Primitive
from touchpath.simulator.mujoco_executor import HOME_Q, MujocoExecutor

# R_ref = the home orientation (TCP pointing down), so rotation vectors are zero along paths.
R_HOME = dh_fk(HOME_Q)[:3, :3]
Q_REF = Rotation.from_matrix(R_HOME).as_quat().tolist()
P_HOME = dh_fk(HOME_Q)[:3, 3]
OBJECT = Primitive("box", (0.02, 0.02, 0.05), (0.0, 0.0, 0.05))
# A wall whose face (normal -y) is at y = 0.07 m, 5 cm from the held object (half-width 2 cm).
WALL = Primitive("box", (0.1, 0.3, 0.2), (0.5, 0.37, 0.2))


def _line(start, end, speed=0.2, n=51, max_speed=0.5, **fields) -> Trajectory:
    start, end = np.asarray(start, float), np.asarray(end, float)
    length = np.linalg.norm(end[:3] - start[:3])
    poses = start + np.linspace(0.0, 1.0, n)[:, None] * (end - start)
    kw = {
        "trajectory_id": "t1",
        "run_id": "r1",
        "attempt": 1,
        "reference_quat_xyzw": Q_REF,
        "poses": poses,
        "times": np.linspace(0.0, max(length, 1e-3) / speed, n),
        "control_points": poses[[0, -1]],
        "max_tcp_speed_m_s": max_speed,
        "contact_force_threshold_n": 2.0,
    }
    kw.update(fields)
    return Trajectory(**kw)


def _pose(p) -> list[float]:
    return [*p, 0.0, 0.0, 0.0]


@pytest.fixture
def executor() -> MujocoExecutor:
    return MujocoExecutor(held_geoms=[OBJECT], obstacles=[WALL])


def _never() -> bool:
    return False


def _assert_rejected_without_motion(ex: MujocoExecutor, traj: Trajectory, word: str) -> None:
    before = ex.sim.data.qpos.copy()
    t_before = ex.sim.time
    res = ex.execute(traj, _never)
    assert res.outcome == "rejected"
    assert word in res.reason
    assert res.distance_m == 0.0 and res.homing == "none"
    np.testing.assert_array_equal(ex.sim.data.qpos, before)
    assert ex.sim.time == t_before


def test_nan_trajectory_is_rejected_without_motion(executor):
    """A trajectory carrying NaN (bypassing decode validation) is rejected; nothing moves."""
    good = _line(_pose(P_HOME), _pose(P_HOME - np.array([0, 0.1, 0])))
    poses = [list(p) for p in good.poses]
    poses[3][1] = float("nan")
    bad = Trajectory.model_construct(**{**dict(good), "poses": poses})
    _assert_rejected_without_motion(executor, bad, "non-finite")


def test_out_of_workspace_trajectory_is_rejected_without_motion(executor):
    """A path leaving the reach sphere is rejected as outside the workspace; nothing moves."""
    traj = _line(_pose(P_HOME), _pose([1.2, 0.0, 0.3]), max_speed=1.0)
    _assert_rejected_without_motion(executor, traj, "outside workspace")


def test_unreachable_trajectory_is_rejected_without_motion(executor):
    """A path through the base axis (no IK solution pointing down) is rejected; no motion."""
    traj = _line(_pose(P_HOME), _pose([0.0, 0.0, 0.3]))
    _assert_rejected_without_motion(executor, traj, "unreachable")


def test_over_speed_trajectory_is_rejected_without_motion(executor):
    """A path timed faster than its speed limit is rejected as over speed; nothing moves."""
    traj = _line(_pose(P_HOME), _pose(P_HOME - np.array([0, 0.2, 0])), speed=0.8, max_speed=0.5)
    _assert_rejected_without_motion(executor, traj, "over speed")


def test_path_into_obstacle_reports_contact_and_returns_to_start(executor):
    """A path into a wall stops with a wrench out of the wall; the arm is back at the start."""
    traj = _line(_pose(P_HOME), _pose(P_HOME + np.array([0, 0.3, 0])))
    res = executor.execute(traj, _never)
    assert res.outcome == "contact" and res.homing == "reset"
    c = res.contact
    f = np.asarray(c.wrench[:3])
    assert np.linalg.norm(f) > 2.0
    # The wall's face normal is -y: the force on the object points out of the wall.
    assert -f[1] / np.linalg.norm(f) > 0.9
    # The object meets the face after 0.05 m of travel.
    assert c.pose[1] == pytest.approx(P_HOME[1] + 0.05, abs=0.005)
    assert 0.0 < c.progress < 0.2 and c.time_s > 0.0
    # Pose, joints and wrench are of the same instant: FK of the joints gives the pose.
    np.testing.assert_allclose(dh_fk(np.asarray(c.joint_positions))[:3, 3], c.pose[:3], atol=1e-9)
    assert res.distance_m == pytest.approx(0.05, abs=0.005)
    np.testing.assert_allclose(executor.sim.joints(), executor.start_q, atol=1e-12)
    np.testing.assert_allclose(res.final_joint_positions, executor.start_q, atol=1e-12)
    assert executor.state().mode == "idle"


def test_contact_with_retrace_homing_returns_along_the_path():
    """With homing='retrace' the arm drives back along the executed path to the start."""
    ex = MujocoExecutor(held_geoms=[OBJECT], obstacles=[WALL], homing="retrace")
    res = ex.execute(_line(_pose(P_HOME), _pose(P_HOME + np.array([0, 0.3, 0]))), _never)
    assert res.outcome == "contact" and res.homing == "retrace"
    np.testing.assert_allclose(ex.sim.joints(), ex.start_q, atol=2e-3)


def test_free_path_is_reached(executor):
    """A path away from the wall reaches its end; the TCP is at the goal."""
    goal = P_HOME + np.array([0.0, -0.25, 0.1])
    res = executor.execute(_line(_pose(P_HOME), _pose(goal)), _never)
    assert res.outcome == "reached" and res.homing == "none"
    pos, _ = executor.sim.tcp()
    np.testing.assert_allclose(pos, goal, atol=2e-3)
    assert res.distance_m == pytest.approx(np.linalg.norm([0.25, 0.1]), rel=0.02)


def test_should_stop_halts_motion_as_fault(executor):
    """should_stop() turning True mid-path halts within a tick: fault, homing none, stopped."""
    calls = {"n": 0}

    def stop_after_100() -> bool:
        calls["n"] += 1
        return calls["n"] > 100

    traj = _line(_pose(P_HOME), _pose(P_HOME - np.array([0, 0.3, 0])))
    res = executor.execute(traj, stop_after_100)
    assert res.outcome == "fault" and res.homing == "none" and res.reason
    assert executor.state().mode == "stopped"
    assert res.distance_m < 0.03
    executor.home()
    assert executor.state().mode == "idle"


def test_info_describes_the_arm(executor):
    """info() gives the robot, 6 DOF, limits, the DH table and the sim features."""
    info = executor.info()
    assert info.dof == 6 and len(info.joint_limits) == 6 and len(info.dh) == 6
    assert {"reset_scene", "noise"} <= set(info.features)
    assert info.max_tcp_speed_m_s > 0


def test_reset_scene_command_sets_seed_and_noise(executor):
    """reset_scene with seed and noise is accepted and applied; an unknown scene is refused."""
    reply = executor.configure(Command(action="reset_scene", seed=4, noise_sigma=0.3))
    assert reply.ok and executor.seed == 4 and executor.sim.sensor.noise_sigma == 0.3
    bad = executor.configure(Command(action="reset_scene", scene="no_such_scene"))
    assert not bad.ok and "no_such_scene" in bad.reason


def test_realtime_pacing_follows_the_wall_clock():
    """With realtime=True a 0.3 s path takes at least 0.3 s of wall time."""
    ex = MujocoExecutor(held_geoms=[OBJECT], realtime=True)
    traj = _line(_pose(P_HOME), _pose(P_HOME - np.array([0, 0.06, 0])))
    t0 = time.perf_counter()
    res = ex.execute(traj, _never)
    assert res.outcome == "reached"
    assert time.perf_counter() - t0 >= 0.29


@pytest.mark.parametrize(("shift_m", "turn_rad"), [(0.05, 0.0), (0.0, 0.05)])
def test_no_jump_rejects_a_first_pose_away_from_the_tcp(shift_m, turn_rad):
    """With no_jump a path starting 5 cm or 0.05 rad from the TCP is rejected 'invalid' by
    check and execute without motion; started at the TCP it runs; by default the simulation
    starts at the first pose instead (and reaches the goal)."""
    start = [*(P_HOME + np.array([0.0, shift_m, 0.0])), 0.0, 0.0, turn_rad]
    goal = [*(P_HOME + np.array([0.0, -0.1, 0.05])), 0.0, 0.0, turn_rad]
    strict = MujocoExecutor(held_geoms=[OBJECT], no_jump=True)
    away = _line(start, goal)
    reply = strict.check(away)
    assert not reply.ok and reply.reason_kind == "invalid" and reply.sample_index == 0, reply
    _assert_rejected_without_motion(strict, away, "away from the TCP")
    here = _line(_pose(P_HOME), _pose(P_HOME + np.array([0.0, -0.1, 0.05])), trajectory_id="t2")
    assert strict.execute(here, _never).outcome == "reached"
    loose = MujocoExecutor(held_geoms=[OBJECT])
    assert loose.execute(away, _never).outcome == "reached"
