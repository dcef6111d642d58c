"""Tests of the scenes' geometry: taught lengths, collisions of the taught and clearing paths,
reach, and collision flags, checked by a kinematic sweep of the held object.

Every check runs over every shipped scene (the paper's three and the generalization scenes),
except the comparison with the paper's figures, which only its tasks have."""

import mujoco
import numpy as np
import pytest

from touchpath.geometry.path import polyline_length
from touchpath.scenes.catalog import PAPER_SCENES
from touchpath.scenes.task import list_scenes, load_task
from touchpath.simulator.arm import PAPER_DH, dh_fk
from touchpath.simulator.ik import IKSolver
from touchpath.simulator.model import build_model
from touchpath.simulator.pose import absolute_rotations, quat_xyzw_to_matrix
from touchpath.simulator.scene_dynamics import (
    build_sweep_model,
    kinematic_sweep,
    spline_poses,
)

SCENES = list_scenes()
SEEDS = range(5)  # perturbation seeds every scene must be valid for (the benchmarks' trials)
DENSE = 1500  # samples per path: < 1 mm apart on the longest path


@pytest.mark.parametrize("name", PAPER_SCENES)
def test_taught_length_is_within_20_percent_of_the_paper(name):
    """The taught spline's position length is within 20 % of Table 2's initial length."""
    task = load_task(name)
    assert task.paper is not None
    length = polyline_length(spline_poses(task.control_points, DENSE))
    assert abs(length - task.paper.initial_length_m) <= 0.2 * task.paper.initial_length_m


@pytest.mark.parametrize("name", SCENES)
@pytest.mark.parametrize("seed", SEEDS)
def test_taught_path_collides_and_clearing_path_is_free(name, seed):
    """Sweeping the held object: the taught path touches an obstacle, the clearing one never."""
    task = load_task(name)
    taught = kinematic_sweep(task, spline_poses(task.control_points, DENSE), seed=seed)
    assert taught.first_contact > 0  # not at the start pose: the start itself is free
    clear = kinematic_sweep(task, spline_poses(task.clearing_control_points, DENSE), seed=seed)
    assert clear.first_contact == -1


@pytest.mark.parametrize("name", SCENES)
def test_start_and_goal_poses_are_collision_free(name):
    """The object is free at the taught start and goal poses (and near them) for many seeds."""
    task = load_task(name)
    ends = np.array([task.control_points[0], task.control_points[-1]])
    for seed in range(20):
        assert kinematic_sweep(task, ends, seed=seed).first_contact == -1


@pytest.mark.parametrize("name", SCENES)
def test_taught_and_clearing_paths_are_reachable(name):
    """The simulator's IK follows both paths from the task's seed joints without a branch flip,
    keeping the wrist away from its singularity (|q5| > 0.25 rad) and the elbow up."""
    task = load_task(name)
    solver = IKSolver(build_model(task, 0))
    R_ref = quat_xyzw_to_matrix(np.asarray(task.reference_quat_xyzw))
    for cps in (task.control_points, task.clearing_control_points):
        poses = spline_poses(cps, 120)
        res = solver.solve_path(
            poses[:, :3], absolute_rotations(poses[:, 3:], R_ref), np.array(task.ik_seed_joints_rad)
        )
        assert res.ok, res.reason
        assert np.min(np.abs(res.q[:, 4])) > 0.25
        # Elbow up: the elbow (DH frame 2) lies above the shoulder-wrist line (frames 1, 4).
        for q in res.q[::10]:
            shoulder, elbow, wrist = (dh_fk(q[:k], PAPER_DH[:k])[:3, 3] for k in (1, 2, 4))
            axis = (wrist - shoulder) / np.linalg.norm(wrist - shoulder)
            e = elbow - shoulder
            assert (e - (e @ axis) * axis)[2] > 0.05


@pytest.mark.parametrize("name", SCENES)
def test_obstacles_collide_with_the_held_object(name):
    """Every scene geom that is not marked visual can collide with a default held-object geom."""
    task = load_task(name)
    model, _ = build_sweep_model(task, seed=None)
    held = model.nbody - 1
    obj = np.flatnonzero(model.geom_bodyid == held)
    scene = np.flatnonzero(model.geom_bodyid != held)
    colliding = [
        g
        for g in scene
        if (model.geom_contype[g] & model.geom_conaffinity[obj[0]])
        or (model.geom_conaffinity[g] & model.geom_contype[obj[0]])
    ]
    # Only declared visual geoms (contype = conaffinity = 0) are exempt.
    visual = [g for g in scene if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0]
    assert len(colliding) + len(visual) == len(scene)
    assert len(colliding) >= 3
    names = {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, int(g)) for g in visual}
    assert names <= {"rail"}
