"""Tests of touchpath.simulator.follow: resampling, speed checks, slowdown and per-tick
references."""

import numpy as np

from touchpath.simulator.arm import JOINT_VEL_LIMITS
from touchpath.simulator.follow import (
    JointPlan,
    check_joint_speed,
    check_tcp_speed,
    resample,
    slow_for_joint_limits,
    tick_references,
)


def _plan(t, q) -> JointPlan:
    t = np.asarray(t, float)
    return JointPlan(t, np.asarray(q, float), np.zeros((len(t), 6)), t.copy())


def test_resample_keeps_both_ends_and_interpolates_linearly():
    """Resampled poses start and end at the path's ends and interpolate in between."""
    poses = np.array([[0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0.5]], float)
    t, out = resample(poses, np.array([0.0, 0.105]), 0.02)
    assert t[0] == 0.0 and t[-1] == 0.105
    np.testing.assert_allclose(out[-1], poses[-1])
    np.testing.assert_allclose(out[:, 0], t / 0.105)


def test_tcp_speed_check_catches_linear_and_angular_excess():
    """A segment over the linear limit or the rotation-rate limit gives an over-speed reason."""
    poses = np.zeros((3, 6))
    poses[1, 0], poses[2, 0] = 0.1, 0.2
    times = np.array([0.0, 0.5, 1.0])  # 0.2 m/s
    assert check_tcp_speed(poses, times, 0.25, 1.0) == ""
    assert "TCP speed" in check_tcp_speed(poses, times, 0.1, 1.0)
    poses[2, 5] = 1.0  # 1 rad in 0.5 s
    assert "rotation rate" in check_tcp_speed(poses, times, 0.25, 1.0)


def test_slowdown_brings_joint_speeds_under_the_limit():
    """A segment asking twice a joint's limit is stretched; the path itself is unchanged."""
    q = np.zeros((5, 6))
    q[:, 3] = np.cumsum([0.0, 0.01, 2 * np.pi * 0.01, 0.01, 0.01])  # segment 1: 2 pi rad/s
    plan = _plan(np.arange(5) * 0.01, q)
    assert "over speed" in check_joint_speed(plan)
    slowed, why = slow_for_joint_limits(plan, window=0)
    assert why == ""
    assert check_joint_speed(slowed) == ""
    np.testing.assert_array_equal(slowed.q, plan.q)
    np.testing.assert_array_equal(slowed.t_path, plan.t_path)
    assert slowed.t[-1] > plan.t[-1]


def test_slowdown_refuses_a_near_singular_pass():
    """A joint needing more than max_slowdown times its limit is refused with a reason."""
    q = np.zeros((3, 6))
    q[2, 0] = 1.0  # 1 rad in 10 ms: 100 rad/s
    _, why = slow_for_joint_limits(_plan([0.0, 0.01, 0.02], q))
    assert why.startswith("over speed") and "joint 1" in why


def test_tick_references_follow_the_plan_and_end_at_rest():
    """Per-tick references interpolate the plan, end on its last node, with zero velocity."""
    q = np.zeros((3, 6))
    q[:, 0] = [0.0, 0.1, 0.3]
    t, q_ref, qd_ref = tick_references(_plan([0.0, 0.1, 0.2], q), 0.001)
    assert len(t) == 200 and t[-1] == 0.2
    np.testing.assert_allclose(q_ref[-1], q[-1])
    np.testing.assert_allclose(q_ref[49, 0], 0.05)
    np.testing.assert_allclose(qd_ref[10, 0], 1.0)
    np.testing.assert_allclose(qd_ref[150, 0], 2.0)
    assert not qd_ref[-1].any()
    assert np.all(np.abs(qd_ref) <= 2.0 + 1e-12) and JOINT_VEL_LIMITS[0] > 2.0
