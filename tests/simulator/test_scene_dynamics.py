"""Tests of touchpath.simulator.scene_dynamics: seeded obstacle jitter and the triggered cart."""

import mujoco
import numpy as np
import pytest

from touchpath.scenes.task import load_task
from touchpath.simulator.model import build_model
from touchpath.simulator.scene_dynamics import (
    SceneDynamics,
    apply_perturbation,
    build_sweep_model,
    make_dynamics,
    perturbation_offsets,
)


def _body_pos(model: mujoco.MjModel, name: str) -> np.ndarray:
    return model.body_pos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)].copy()


@pytest.mark.parametrize(
    ("name", "body"),
    [
        ("part_extraction", "cabinet"),
        ("yarn_cone_removal", "creel"),
        ("part_box_unloading", "cart"),
    ],
)
def test_seed_perturbs_obstacle_placement(name, body):
    """Same seed -> same obstacle position; different seeds -> different; jitter is small."""
    task = load_task(name)
    nominal = _body_pos(build_sweep_model(task, seed=None)[0], body)
    at = {s: _body_pos(build_model(task, s).model, body) for s in (0, 0, 1, 2)}
    assert np.array_equal(_body_pos(build_model(task, 0).model, body), at[0])
    assert not np.allclose(at[0], at[1]) and not np.allclose(at[1], at[2])
    sigma = task.perturbation.sigma_m
    for pos in at.values():
        assert np.all(np.abs(pos - nominal) < 6 * sigma)


def test_apply_perturbation_matches_build_model():
    """apply_perturbation on an unperturbed model gives build_model's placement for that seed."""
    task = load_task("part_extraction")
    model, _ = build_sweep_model(task, seed=None)
    nominal = _body_pos(model, "cabinet")
    offsets = apply_perturbation(model, task, 7)
    assert np.allclose(_body_pos(model, "cabinet"), nominal + offsets["cabinet"])
    assert np.allclose(
        _body_pos(model, "cabinet"), _body_pos(build_model(task, 7).model, "cabinet")
    )
    spec = mujoco.MjSpec.from_file(str(task.scene_xml_path()))
    apply_perturbation(spec, task, 7)
    assert np.allclose(_body_pos(spec.compile(), "cabinet"), nominal + offsets["cabinet"])


def test_perturbation_respects_its_axes():
    """The cart is jittered on the floor only (axes xy): z offsets are zero."""
    task = load_task("part_box_unloading")
    for seed in range(5):
        off = perturbation_offsets(task, np.random.default_rng(seed))["cart"]
        assert off[2] == 0.0 and np.any(off[:2] != 0.0)


def _cart_setup():
    task = load_task("part_box_unloading")
    model, adr = build_sweep_model(task, seed=None)
    data = mujoco.MjData(model)
    obj = np.flatnonzero(model.geom_bodyid == model.nbody - 1)
    dyn = SceneDynamics(model, task, data, object_geoms=obj)
    return task, model, data, adr, dyn


def _place(model, data, adr, pos):
    data.qpos[adr : adr + 3] = pos
    data.qpos[adr + 3 : adr + 7] = [0.0, 1.0, 0.0, 0.0]  # R_ref = Rx(pi), as the task's
    mujoco.mj_forward(model, data)


def test_cart_stays_parked_while_the_object_is_far():
    """At the taught start pose the cart does not move, however long the sim runs."""
    task, model, data, adr, dyn = _cart_setup()
    parked = dyn.parked.copy()
    _place(model, data, adr, task.control_points[0][:3])
    for t in np.arange(0.0, 3.0, 0.1):
        data.time = t
        dyn.step(model, data)
    assert not dyn.triggered
    assert np.allclose(data.mocap_pos[dyn.mocap], parked)


def test_cart_moves_when_approached_then_stops_and_resets():
    """Within the trigger distance the cart travels its displacement at its speed and stays;
    reset parks it and re-arms the trigger."""
    task, model, data, adr, dyn = _cart_setup()
    spec = task.dynamics
    parked = dyn.parked.copy()
    _place(model, data, adr, [0.60, -0.30, 0.60])  # over the lane, near the parked cart
    assert dyn.distance(model, data) < spec.trigger_distance_m
    data.time = 1.0
    dyn.step(model, data)
    assert dyn.triggered
    data.time = 1.25
    dyn.step(data)  # the single-argument form the executor may use
    moved = data.mocap_pos[dyn.mocap] - parked
    disp = np.array(spec.displacement_m)
    assert np.allclose(moved, 0.25 * spec.speed_m_s * disp / np.linalg.norm(disp))
    data.time = 10.0
    dyn.step(model, data)
    assert np.allclose(data.mocap_pos[dyn.mocap], parked + spec.displacement_m)
    dyn.reset(model, data)
    assert not dyn.triggered and np.allclose(data.mocap_pos[dyn.mocap], parked)


def test_make_dynamics_only_for_the_cart_scene():
    """build_model attaches a SceneDynamics to the cart scene and nothing to static scenes."""
    assert build_model(load_task("part_extraction"), 0).dynamics is None
    arm = build_model(load_task("part_box_unloading"), 3)
    assert isinstance(arm.dynamics, SceneDynamics)
    assert len(arm.dynamics.object_geoms) == len(arm.held_geoms)
    assert make_dynamics(arm.model, load_task("yarn_cone_removal")) is None


def test_unknown_body_names_fail_clearly():
    """A perturbation or dynamics naming a body the scene lacks raises ValueError with the name."""
    task = load_task("part_extraction")
    bad = task.model_copy(
        update={"perturbation": task.perturbation.model_copy(update={"bodies": ["nope"]})}
    )
    with pytest.raises(ValueError, match="nope"):
        apply_perturbation(build_sweep_model(task, seed=None)[0], bad, 0)


def test_the_moving_cart_is_what_blocks_the_taught_box_path():
    """With the cart held parked the taught box path is free; with the cart moving it is not."""
    from touchpath.simulator.scene_dynamics import kinematic_sweep, spline_poses

    task = load_task("part_box_unloading")
    poses = spline_poses(task.control_points, 1500)
    assert kinematic_sweep(task, poses, seed=0).first_contact > 0
    parked = task.model_copy(update={"dynamics": None})
    parked._task_dir = task.task_dir
    assert kinematic_sweep(parked, poses, seed=0).first_contact == -1


def test_the_cart_is_in_the_lane_before_the_box_crosses_it_on_either_path():
    """On the taught and the (higher) clearing path alike the box triggers the cart, and the cart
    has stopped in the lane before the box crosses the lane's centre line: the clearing path is
    free because it passes above the cart, not because the cart never came."""
    from touchpath.simulator.scene_dynamics import spline_poses

    task = load_task("part_box_unloading")
    for cps in (task.control_points, task.clearing_control_points):
        poses = spline_poses(cps, 600)
        model, adr = build_sweep_model(task, seed=0)
        data = mujoco.MjData(model)
        obj = np.flatnonzero(model.geom_bodyid == model.nbody - 1)
        dyn = SceneDynamics(model, task, data, object_geoms=obj)
        steps = np.linalg.norm(np.diff(poses[:, :3], axis=0), axis=1)
        times = np.concatenate([[0.0], np.cumsum(steps)]) / task.tcp_speed_m_s
        for pose, t in zip(poses, times, strict=True):
            _place(model, data, adr, pose[:3])
            data.time = t
            dyn.step(model, data)
        lane_y = dyn.parked[1]
        crossing = times[np.flatnonzero(poses[:, 1] >= lane_y)[0]]
        assert dyn.triggered
        assert dyn.trigger_time + dyn.travel / task.dynamics.speed_m_s < crossing


def test_tcp_trigger_measures_from_the_tcp_site():
    """With trigger_from = "tcp" the distance is from the arm's TCP site to the cart's geoms."""
    task = load_task("part_box_unloading")
    tcp_task = task.model_copy(
        update={"dynamics": task.dynamics.model_copy(update={"trigger_from": "tcp"})}
    )
    tcp_task._task_dir = task.task_dir
    arm = build_model(tcp_task, 0)
    data = mujoco.MjData(arm.model)
    dyn = SceneDynamics(arm.model, tcp_task, data)
    mujoco.mj_forward(arm.model, data)
    far = dyn.distance(arm.model, data)
    # Put the cart so the TCP is level with its deck's centre, 0.1 m beside its side face (deck
    # pose and half-width read from the model): the deck is then the nearest cart geom.
    deck = mujoco.mj_name2id(arm.model, mujoco.mjtObj.mjOBJ_GEOM, "cart_deck")
    deck_z, half_y = arm.model.geom_pos[deck][2], arm.model.geom_size[deck][1]
    tcp = data.site_xpos[arm.tcp_site].copy()
    data.mocap_pos[dyn.mocap] = tcp - np.array([0.0, half_y + 0.1, deck_z])
    mujoco.mj_forward(arm.model, data)
    assert far > tcp_task.dynamics.trigger_distance_m
    assert dyn.distance(arm.model, data) == pytest.approx(0.1, abs=1e-6)
