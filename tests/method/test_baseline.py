"""The baseline of 5.2: a joint-space Gaussian instead of the force-aware cost."""

from __future__ import annotations

import numpy as np
import pytest

from touchpath.bench.kinematic_scenes import TOOL_DOWN_XYZW, slot_scene, slot_scene_for_arm
from touchpath.method.baseline import JointSpaceG1, g1_hat
from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.dh_ik import DHArm, PathIK
from touchpath.method.errors import PlannerError
from touchpath.method.loop import run_correction_loop
from touchpath.method.params import preset


def cartesian_ik(poses: np.ndarray) -> np.ndarray:
    """IK of an ideal Cartesian arm whose six joints are the pose's six coordinates."""
    return np.array(poses, dtype=float)


def test_g1_hat_is_the_gaussian_of_29() -> None:
    """g1_hat = exp(-|dtheta|^2 / sigma_hat^2): 1 at the contact, exp(-1) one sigma away."""
    th = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, -0.2]])
    np.testing.assert_allclose(g1_hat(th, [0.0, 0.0], 0.1), [1.0, np.exp(-1), np.exp(-4)])


def test_joint_space_g1_takes_the_max_over_contacts_and_sums_over_poses() -> None:
    """G1 of the baseline is sum_k max_i g1_hat(theta_k, theta_i)."""
    contacts = [Contact([0] * 6, [1] * 6, [0.0] * 6), Contact([0] * 6, [1] * 6, [0.1] + [0.0] * 5)]
    g = JointSpaceG1(contacts, 0.1, cartesian_ik)
    poses = np.zeros((2, 6))
    poses[1, 0] = 0.1
    assert g(poses) == pytest.approx(2.0)


def test_baseline_needs_an_ik() -> None:
    """Asking for the baseline without an IK callable is an error naming what is missing."""
    X = np.zeros((3, 6))
    X[:, 0] = [0, 0.3, 0.6]
    with pytest.raises(PlannerError, match="ik"):
        correct(
            X,
            X,
            [Contact([0.3, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0])],
            preset("part_extraction"),
            "baseline",
        )


def test_baseline_fails_the_slot_within_10_attempts_where_the_proposed_method_passes() -> None:
    """On the slot that needs a turn, the baseline has not reached the goal after 10
    attempts, while the proposed method (the paper's: full steps from one start; with
    section 17's turn limit this slot is not passed) reaches it within 20."""
    params = preset("part_extraction", limit_turn_step=False, moment_start=False)
    X0, executor = slot_scene(ik=cartesian_ik)
    base = run_correction_loop(
        X0, params, executor, method="baseline", ik=cartesian_ik, max_attempts=10
    )
    assert not base.reached and base.attempts == 10
    X0, executor = slot_scene(ik=cartesian_ik)
    proposed = run_correction_loop(X0, params, executor, max_attempts=20)
    assert proposed.reached


@pytest.mark.slow
def test_baseline_with_the_paper_arms_ik_fails_the_slot_where_the_proposed_method_passes() -> None:
    """With joint angles from damped-least-squares IK of the Table A1 arm, the baseline
    still has not passed the slot after 10 attempts; the proposed method (the paper's, full
    steps) passes it."""
    X0, _ = slot_scene_for_arm()
    arm = DHArm(reference_quat_xyzw=TOOL_DOWN_XYZW)
    rng = np.random.default_rng(0)
    seed = next(
        r.q[0]
        for r in (arm.solve(X0[:1], rng.uniform(-2.5, 2.5, 6)) for _ in range(500))
        if r.ok[0]
    )
    ik = PathIK(arm, seed)
    params = preset("part_extraction", limit_turn_step=False, moment_start=False)
    X0, executor = slot_scene_for_arm(ik=ik)
    base = run_correction_loop(X0, params, executor, method="baseline", ik=ik, max_attempts=10)
    assert not base.reached and base.corrections == 10
    X0, executor = slot_scene_for_arm(ik=ik)
    assert run_correction_loop(X0, params, executor, max_attempts=20).reached
