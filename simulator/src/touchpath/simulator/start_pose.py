"""Where the MuJoCo executor's arm starts: a task's start configuration, the joints path IK
starts from, and the return to the start after a contact.

Split from :mod:`touchpath.simulator.mujoco_executor` (whose :class:`MujocoExecutor` calls these).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from touchpath.protocol.messages import Trajectory
from touchpath.simulator.arm import PAPER_ARM, ArmSpec
from touchpath.simulator.follow import retrace
from touchpath.simulator.ik import IKSolver
from touchpath.simulator.pose import absolute_rotations, quat_xyzw_to_matrix, rotation_error
from touchpath.simulator.sim import ArmSim

if TYPE_CHECKING:
    from touchpath.scenes.task import TaskSpec

START_CANDIDATES = 40
"""Random IK restarts tried for a task's start pose on an arm its file has no seed for."""


def reset_to(sim: ArmSim, q: np.ndarray) -> None:
    """Reset the scene (the cart parked again) and place the arm at joints ``q``."""
    sim.reset_scene_state()
    sim.set_joints(q)


def task_start_q(task: TaskSpec | None, robot: ArmSpec, ik: IKSolver) -> np.ndarray:
    """The arm's start configuration for ``task``: the IK solution of its first control point
    (seeded from the task's joints on the paper's arm, searched on any other), or the robot's
    ready pose without a task."""
    home = robot.home_q
    if task is None:
        return home.copy()
    R_ref = quat_xyzw_to_matrix(np.asarray(task.reference_quat_xyzw))
    start = np.asarray(task.control_points[0], dtype=float)
    R = absolute_rotations(start[3:], R_ref)[0]
    if robot is PAPER_ARM:
        seed_q = np.asarray(task.ik_seed_joints_rad or home, dtype=float)
        res = ik.solve(start[:3], R, seed_q, restarts=20)
        return res.q if res.ok else seed_q
    # The task's ik_seed_joints_rad are the paper arm's joints: search this arm's own.
    return search_start_q(task, robot, ik, start, R)


def search_start_q(
    task: Any, robot: ArmSpec, ik: IKSolver, start: np.ndarray, R: np.ndarray
) -> np.ndarray:
    """A start configuration for an arm the task file has no seed for: of the IK solutions
    of the start pose from the ready pose and from random restarts, those from which the
    whole taught path solves on one branch, the one farthest from a singularity along it
    (the smallest Jacobian singular value largest); else the one that gets furthest."""
    from touchpath.simulator.scene_dynamics import spline_poses

    R_ref = quat_xyzw_to_matrix(np.asarray(task.reference_quat_xyzw))
    path = spline_poses(task.control_points, 60)  # (60, 6)
    rotations = absolute_rotations(path[:, 3:], R_ref)
    rng = np.random.default_rng(0)
    lo, hi = robot.joint_limits[:, 0], robot.joint_limits[:, 1]
    best, best_score = robot.home_q.copy(), (-1, 0.0)
    solved = 0
    for k in range(START_CANDIDATES + 1):
        seed_q = robot.home_q if k == 0 else rng.uniform(lo, hi)
        res = ik.solve(start[:3], R, seed_q)
        if not res.ok:
            continue
        # The same pose with every joint in [-pi, pi] (when the limits allow it): the
        # most room to the limits of a +-2 pi arm for the corrections to come.
        wrapped = (res.q + np.pi) % (2 * np.pi) - np.pi
        q0 = np.where((wrapped >= lo) & (wrapped <= hi), wrapped, res.q)
        along = ik.solve_path(path[:, :3], rotations, q0, first_restarts=0)
        margin = 0.0
        if along.ok:
            solved += 1
            margin = min(
                float(np.linalg.svd(ik.jacobian(q), compute_uv=False)[-1]) for q in along.q
            )
        score = (len(path) if along.ok else along.failed_index, margin)
        if score > best_score:
            best, best_score = q0, score
        if solved >= 8:
            break
    return best


def ik_start(traj: Trajectory, sim: ArmSim, home_q: np.ndarray) -> np.ndarray:
    """Where path IK starts: the current joints when the path starts where the TCP is (no
    jump); otherwise the task's home configuration, not wherever the last attempt left the
    arm, so the same path takes the same branch every time."""
    poses = np.asarray(traj.poses, dtype=float)
    quat = np.asarray(traj.reference_quat_xyzw, dtype=float)
    if not (np.isfinite(poses[0]).all() and np.isfinite(quat).all()):
        return home_q
    p_now, R_now = sim.tcp()
    R_start = absolute_rotations(poses[0, 3:], quat_xyzw_to_matrix(quat))[0]
    here = (
        np.linalg.norm(poses[0, :3] - p_now) < 1e-3
        and np.linalg.norm(rotation_error(R_start, R_now)) < 1e-3
    )
    return sim.joints() if here else home_q


def return_to_start(
    sim: ArmSim,
    homing: Literal["reset", "retrace"],
    start_q: np.ndarray,
    q_ref: np.ndarray,
    qd_ref: np.ndarray,
    tick: int,
    stop_now: Callable[[], bool],
    realtime: bool,
) -> Literal["reset", "retrace"]:
    """Bring the arm back to ``start_q`` after a contact at ``tick``: retrace the path when
    ``homing`` asks for it, else (or when a stop interrupts the retrace) reset; returns how."""
    if homing == "retrace":
        done = retrace(sim, q_ref, qd_ref, tick, start_q, stop_now, realtime=realtime)
        if done:
            return "retrace"
    # Reset (chosen, or a retrace interrupted by stop: the simulation can always reset).
    reset_to(sim, start_q)
    return "reset"
