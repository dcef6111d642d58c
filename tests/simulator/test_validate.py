"""The MuJoCo executor's dry run (MujocoExecutor.check, touchpath.simulator.validate): the verdict
execute would give, the failing sample and its pose, and no motion."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from touchpath.method.spline import sample_for_execution
from touchpath.protocol.messages import CheckReply, Trajectory
from touchpath.scenes.task import TaskSpec, load_task
from touchpath.simulator.mujoco_executor import MujocoExecutor

Array = NDArray[np.float64]
SCENE = "part_extraction"
STEP_M = 0.005  # RemoteFollower's default sample step
IK_KINDS = ("singularity", "ik", "joint_limit")


@pytest.fixture(scope="module")
def task() -> TaskSpec:
    return load_task(SCENE)


@pytest.fixture
def executor() -> MujocoExecutor:
    return MujocoExecutor(SCENE)


def _trajectory(task: TaskSpec, poses: Array, times: Array, X: Array) -> Trajectory:
    """A Trajectory as touchpath.planner.remote.RemoteFollower.build_trajectory makes it."""
    return Trajectory(
        sender="planner",
        seq=1,
        trajectory_id="run-a001",
        run_id="run",
        attempt=1,
        reference_quat_xyzw=list(task.reference_quat_xyzw),
        poses=np.asarray(poses).tolist(),
        times=np.asarray(times).tolist(),
        control_points=np.asarray(X, dtype=float).tolist(),
        max_tcp_speed_m_s=task.tcp_speed_m_s * 1.05,
        contact_force_threshold_n=task.contact_force_threshold_n,
    )


def _sampled(task: TaskSpec, X: Array) -> tuple[Trajectory, Array, Array]:
    """The trajectory through control points X at the task's speed, with its samples."""
    poses, times = sample_for_execution(np.asarray(X, dtype=float), STEP_M, task.tcp_speed_m_s)
    return _trajectory(task, poses, times, X), poses, times


def _taught(task: TaskSpec) -> Array:
    return np.asarray(task.control_points, dtype=float)


def _arm(ex: MujocoExecutor) -> tuple[Array, float, dict[str, Any]]:
    """What would show that the arm moved: joint positions, simulation time, the state."""
    state = ex.state().model_dump(exclude={"msg_id", "stamp_ns"})
    return ex.sim.data.qpos.copy(), float(ex.sim.time), state


def _assert_unmoved(ex: MujocoExecutor, before: tuple[Array, float, dict[str, Any]]) -> None:
    q, t, state = _arm(ex)
    np.testing.assert_array_equal(q, before[0])
    assert t == before[1]
    assert state == before[2]


def _failed(reply: CheckReply) -> tuple[int, str]:
    assert not reply.ok and reply.sample_index is not None and reply.reason_kind is not None
    return reply.sample_index, reply.reason_kind


def test_taught_path_checks_ok_with_a_positive_margin_per_sample(
    executor: MujocoExecutor, task: TaskSpec
) -> None:
    """The taught part-extraction path passes the dry run: one Jacobian margin per sample,
    all > 0 (no sample at a singularity), and no failing sample named."""
    traj, poses, _ = _sampled(task, _taught(task))
    reply = executor.check(traj)
    assert reply.ok, reply.reason
    assert reply.trajectory_id == traj.trajectory_id
    assert reply.sample_index is None and reply.reason_kind is None and reply.pose is None
    assert len(reply.margins) == len(poses)
    assert min(reply.margins) > 0.0


def test_path_leaving_the_workspace_fails_at_its_first_sample_outside(
    executor: MujocoExecutor, task: TaskSpec
) -> None:
    """A via point pushed below the floor: "workspace" at the first sample below z_min or
    beyond the reach sphere, with that sample's pose."""
    X = _taught(task)
    X[1, 2] = -0.1
    traj, poses, _ = _sampled(task, X)
    ws = executor.workspace
    outside = (np.linalg.norm(poses[:, :3] - np.asarray(ws.center), axis=1) > ws.radius_m) | (
        poses[:, 2] < ws.z_min_m
    )
    first = int(np.argmax(outside))
    assert outside.any() and 0 < first < len(poses) - 1 and not outside[0]
    reply = executor.check(traj)
    assert _failed(reply) == (first, "workspace")
    assert reply.pose == traj.poses[first]
    assert "outside workspace" in reply.reason


def test_path_beyond_the_reach_sphere_fails_as_workspace(
    executor: MujocoExecutor, task: TaskSpec
) -> None:
    """A via point 1.2 m out: "workspace" at the first sample farther than the reach."""
    X = _taught(task)
    X[1, :3] = [1.2, 0.0, 0.3]
    traj, poses, _ = _sampled(task, X)
    dist = np.linalg.norm(poses[:, :3] - np.asarray(executor.workspace.center), axis=1)
    first = int(np.argmax(dist > executor.workspace.radius_m))
    assert first > 0
    reply = executor.check(traj)
    assert _failed(reply) == (first, "workspace")
    assert reply.pose == traj.poses[first]


def test_too_fast_path_fails_as_speed(executor: MujocoExecutor, task: TaskSpec) -> None:
    """The taught path timed ten times too fast (2 m/s against the 0.21 m/s allowed) fails
    "speed" at a sample of the path."""
    _, poses, times = _sampled(task, _taught(task))
    traj = _trajectory(task, poses, times / 10.0, _taught(task))
    reply = executor.check(traj)
    k, kind = _failed(reply)
    assert kind == "speed" and 0 <= k < len(poses) - 1
    assert reply.pose == traj.poses[k]
    assert "over speed" in reply.reason


def test_too_fast_path_fails_at_its_first_segment_over_the_limit(
    executor: MujocoExecutor, task: TaskSpec
) -> None:
    """A path at the task speed that speeds up ever more from its middle on fails "speed"
    at the first sample of the first segment over the limit."""
    _, poses, times = _sampled(task, _taught(task))
    dt = np.diff(times)
    m = len(dt) // 2
    factor = np.ones_like(dt)
    factor[m:] = 5.0 + 0.5 * np.arange(len(dt) - m)  # 1 m/s and faster from segment m
    traj = _trajectory(task, poses, np.r_[0.0, np.cumsum(dt / factor)], _taught(task))
    assert _failed(executor.check(traj)) == (m, "speed")


def _strongly_turned(task: TaskSpec, rotvec: list[float]) -> tuple[Trajectory, Array, Array]:
    X = _taught(task)
    X[1, 3:] = rotvec
    return _sampled(task, X)


@pytest.mark.parametrize(
    "rotvec", [[0.0, 1.5, 0.0], [1.5, 1.5, 0.0], [0.0, 2.5, 0.0], [3.0, 0.0, 0.0]]
)
def test_path_through_an_unreachable_orientation_fails_where_the_arm_cannot_follow(
    executor: MujocoExecutor, task: TaskSpec, rotvec: list[float]
) -> None:
    """A via point turned strongly drives the wrist through a singularity or out of reach:
    the check fails with "singularity", "ik" or "joint_limit" at a sample inside the path,
    where the failure starts: the samples before it pass, and the path one sample past it
    fails at the same sample with the same kind."""
    traj, poses, times = _strongly_turned(task, rotvec)
    reply = executor.check(traj)
    k, kind = _failed(reply)
    assert kind in IK_KINDS
    assert 0 < k < len(poses) - 1
    assert reply.pose == traj.poses[k]
    X = np.asarray(traj.control_points)
    before = executor.check(_trajectory(task, poses[:k], times[:k], X))
    assert before.ok, before.reason
    past = executor.check(_trajectory(task, poses[: k + 2], times[: k + 2], X))
    assert _failed(past) == (k, kind)


def test_a_wrist_turn_started_mid_path_fails_after_the_poses_start_changing(
    executor: MujocoExecutor, task: TaskSpec
) -> None:
    """The taught samples, turned about y by 0.03 rad per sample from sample m on: the check
    fails ("singularity", "ik" or "joint_limit") after m, where the samples before pass;
    starting the turn 20 samples later moves the failure with it (the same turn angle,
    within 0.15 rad)."""
    traj0, poses, times = _sampled(task, _taught(task))
    turn_at_failure = []
    for m in (20, 40):
        turned = poses.copy()
        turned[m:, 4] += 0.03 * np.arange(len(poses) - m)
        traj = _trajectory(task, turned, times, _taught(task))
        k, kind = _failed(executor.check(traj))
        assert kind in IK_KINDS and m < k < len(poses) - 1
        assert executor.check(_trajectory(task, turned[:k], times[:k], _taught(task))).ok
        turn_at_failure.append(0.03 * (k - m))
    assert abs(turn_at_failure[1] - turn_at_failure[0]) < 0.15
    assert executor.check(traj0).ok  # unturned, the same samples pass


def _refused_trajectories(task: TaskSpec) -> dict[str, Trajectory]:
    X = _taught(task)
    X[1, 2] = -0.1
    _, poses, times = _sampled(task, _taught(task))
    return {
        "workspace": _sampled(task, X)[0],
        "speed": _trajectory(task, poses, times / 10.0, _taught(task)),
        "singularity": _strongly_turned(task, [0.0, 2.5, 0.0])[0],
        # a 3 rad turn drives a full-turn joint into its +-pi stop along the path
        "joint_limit": _strongly_turned(task, [3.0, 0.0, 0.0])[0],
    }


def test_check_never_moves_the_arm(executor: MujocoExecutor, task: TaskSpec) -> None:
    """Checking accepted and refused paths leaves the joints, the simulation time and the
    executor state exactly as they were, also after an attempt left the arm elsewhere."""
    before = _arm(executor)
    executor.check(_sampled(task, _taught(task))[0])
    for traj in _refused_trajectories(task).values():
        executor.check(traj)
    _assert_unmoved(executor, before)
    res = executor.execute(_sampled(task, _taught(task))[0], lambda: False)
    assert res.outcome == "contact"
    after_attempt = _arm(executor)
    executor.check(_sampled(task, _taught(task))[0])
    executor.check(_refused_trajectories(task)["singularity"])
    _assert_unmoved(executor, after_attempt)


@pytest.mark.parametrize("kind", ["workspace", "speed", "singularity", "joint_limit"])
def test_execute_rejects_a_refused_trajectory_with_the_checks_reason(
    executor: MujocoExecutor, task: TaskSpec, kind: str
) -> None:
    """The trajectory the dry run refuses is rejected by execute, without motion, with
    the check's reason word for word."""
    traj = _refused_trajectories(task)[kind]
    reply = executor.check(traj)
    assert _failed(reply)[1] == kind
    before = _arm(executor)
    res = executor.execute(traj, lambda: False)
    assert res.outcome == "rejected"
    assert res.reason == reply.reason
    assert res.distance_m == 0.0 and res.homing == "none"
    _assert_unmoved(executor, before)


def test_check_agrees_with_execute_on_perturbed_taught_paths(
    executor: MujocoExecutor, task: TaskSpec
) -> None:
    """On five random perturbations of the taught via point (position and orientation),
    the dry run accepts exactly those execute accepts, and a refusal's reason is the
    rejection's; the sample includes both verdicts."""
    rng = np.random.default_rng(1)
    verdicts = []
    for _ in range(5):
        X = _taught(task)
        X[1, :3] += rng.normal(0.0, 0.05, 3)
        X[1, 3:] += rng.normal(0.0, 2.0, 3)
        traj = _sampled(task, X)[0]
        reply = executor.check(traj)
        res = executor.execute(traj, lambda: False)
        assert reply.ok == (res.outcome != "rejected"), (reply.reason, res.reason)
        if not reply.ok:
            assert res.reason == reply.reason
        verdicts.append(reply.ok)
    assert any(verdicts) and not all(verdicts)


@pytest.mark.parametrize("no_jump", [False, True])
@pytest.mark.parametrize("first", [False, True])
@pytest.mark.parametrize("norm", [2.0 * np.pi + 0.01, 1e20, 1e200])
def test_an_absurd_rotation_vector_is_rejected_by_check_and_execute_without_motion(
    task: TaskSpec, norm: float, first: bool, no_jump: bool
) -> None:
    """A finite rotation vector past 2 pi (to 1e200 rad), at the first or a middle sample,
    with or without no_jump, is `invalid` at its sample, in the dry run and in execute alike,
    and the arm does not move (it gave an executor error, or a jump's reason)."""
    executor = MujocoExecutor(SCENE, no_jump=no_jump)
    X = _taught(task)
    traj, poses, _times = _sampled(task, X)
    k = 0 if first else len(poses) // 2
    bad = poses.copy()
    bad[k, 3:] = norm * np.array([0.6, 0.8, 0.0])
    traj = traj.model_copy(update={"poses": bad.tolist()})
    reply = executor.check(traj)
    assert not reply.ok and reply.reason_kind == "invalid" and reply.sample_index == k, reply
    q0 = executor.sim.joints().copy()
    result = executor.execute(traj, lambda: False)
    assert result.outcome == "rejected" and "over 2 pi" in result.reason, result
    np.testing.assert_array_equal(executor.sim.joints(), q0)
