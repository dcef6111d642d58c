"""The planner's own dry run from the executor's DH table (touchpath.method.kinematic_check): silent
where the arm has room, a refusal naming the first sample where it has none."""

from __future__ import annotations

import numpy as np
import pytest

from touchpath.bench.kinematic_scenes import wall_scene
from touchpath.method.dh_ik import PAPER_ARM_DH, DHArm
from touchpath.method.kinematic_check import MIN_SIGMA, KinematicCheck
from touchpath.method.loop import run_correction_loop
from touchpath.method.params import preset
from touchpath.scenes.task import load_task

LIMITS = np.array([[-np.pi, np.pi]] * 6)


@pytest.fixture(scope="module")
def task_check() -> tuple[KinematicCheck, np.ndarray]:
    """The paper arm's check on part_extraction's taught path, branch from the task's seed."""
    task = load_task("part_extraction")
    check = KinematicCheck(PAPER_ARM_DH, LIMITS, task.reference_quat_xyzw)
    X = np.asarray(task.control_points, dtype=float)
    assert check.set_branch(X[0], [np.asarray(task.ik_seed_joints_rad)])
    return check, X


def test_the_taught_path_has_room_and_passes(task_check) -> None:
    """The taught path is reachable with margins: no refusal, every sample solved, smallest
    singular value above MIN_SIGMA and joints clear of the limits."""
    check, X = task_check
    assert check(X, 1) is None
    _, ok, sigma, room = check.margins(X)
    assert ok.all() and sigma.min() > MIN_SIGMA and room.min() > 0.05


def test_a_path_through_an_unreachable_pose_is_refused_at_it(task_check) -> None:
    """A via 1.5 m away is out of reach: the refusal names a sample after the start, where
    the path has left the reachable space, with kind 'ik' or 'singularity' and its pose."""
    check, X = task_check
    far = X.copy()
    far[1, :3] += [1.0, 1.0, 0.5]
    bad = check(far, 2)
    assert bad is not None and bad.kind in ("ik", "singularity")
    assert 0 < bad.sample < 100
    poses, ok, _, _ = check.margins(far)
    assert ok[: bad.sample].all() and not ok[bad.sample]
    np.testing.assert_array_equal(bad.pose, poses[bad.sample])


def test_a_joint_near_its_limit_is_refused_as_joint_limit(task_check) -> None:
    """With limits drawn 0.02 rad around the taught path's joints the first sample is already
    within the 0.05 rad margin: refused, kind joint_limit, sample 0."""
    check, X = task_check
    q0 = check.q_start
    assert q0 is not None
    limits = np.column_stack([q0 - 0.02, q0 + 3.0])
    tight = KinematicCheck(PAPER_ARM_DH, limits, [-0.5, 0.5, -0.5, 0.5])
    tight.q_start = q0
    bad = tight(X, 2)
    assert bad is not None and bad.kind == "joint_limit" and bad.sample == 0


def test_no_branch_no_check() -> None:
    """Before the executor reported joints at the start there is no branch: nothing is refused."""
    check = KinematicCheck(PAPER_ARM_DH, LIMITS, [0, 0, 0, 1])
    assert not check.set_branch(np.zeros(6), [np.zeros(3)])  # wrong length: not this arm
    assert check(np.zeros((3, 6)), 1) is None


def test_a_check_that_passes_leaves_the_loop_unchanged() -> None:
    """The loop with a dry run that accepts every path ends with exactly the control points
    of the loop without one."""
    X0, ex = wall_scene()
    plain = run_correction_loop(X0, preset("part_extraction"), ex)
    _, ex2 = wall_scene()
    checked = run_correction_loop(
        X0, preset("part_extraction"), ex2, checker=lambda X, attempt: None
    )
    np.testing.assert_array_equal(plain.state.X, checked.state.X)
    strip = [dict(r.to_dict(), seconds=None) for r in plain.state.history]
    assert strip == [dict(r.to_dict(), seconds=None) for r in checked.state.history]


def test_the_check_uses_the_arm_it_is_given() -> None:
    """A check built from the paper arm's DH solves the paper arm's own forward kinematics."""
    arm = DHArm(PAPER_ARM_DH)
    q = np.array([0.3, 0.6, -1.2, 0.2, -0.9, 0.1])
    pose = arm.fk(q[None, :])[0]
    check = KinematicCheck(PAPER_ARM_DH, LIMITS, [0, 0, 0, 1])
    assert check.set_branch(pose, [q + 0.05])
    np.testing.assert_allclose(check.q_start, q, atol=1e-5)
