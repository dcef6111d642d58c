"""What a scene does between trials and during one: seeded obstacle jitter and the moving cart.

Hooks for ``touchpath.simulator.model.build_model`` and the executor (all frames: ``base`` = MuJoCo
world, z up; metres, seconds):

* ``perturb_spec(spec, task, rng)``: on the uncompiled ``MjSpec`` (scene + arm), before
  ``spec.compile()``; offsets each body named in ``task.perturbation.bodies`` by
  ``N(0, sigma_m)`` per listed axis, drawn from ``rng`` (build_model passes
  ``np.random.default_rng(seed)``). No-op when the task has no perturbation.
* ``apply_perturbation(spec_or_model, task, seed)``: the same draw from ``default_rng(seed)``,
  on a spec (before compile) or on a compiled ``MjModel`` (``body_pos``, which for a mocap body
  is where ``mj_resetData`` puts it: reset existing MjData afterwards). Same seed -> same
  placement. Returns the offsets.
* ``make_dynamics(model, task, rng=None) -> SceneDynamics | None``: after compiling; None when
  the task has no ``dynamics``. The executor then calls ``dyn.step(model, data)`` once per
  physics tick, before ``mj_step``, and ``dyn.reset(model, data)`` whenever it resets the scene
  (after ``mj_resetData``), so each attempt meets the cart parked again.

The cart is a mocap body: it moves kinematically, and contact does not push it. It is
triggered once the distance from the held object (geoms of body ``held_object``, or the site
``tcp``) to any of its geoms falls below ``trigger_distance_m``, then travels
``displacement_m`` at ``speed_m_s`` and stays. Motion is a function of ``data.time`` since the
trigger, so the same path gives the same cart motion whatever the tick rate.

``kinematic_sweep(task, poses, ...)`` moves the held object alone (on a free body, no arm)
along sampled poses with ``mj_forward`` and reports object-obstacle contacts per sample,
driving the cart from the path's timing: the quick collision check scenes and tests use.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import mujoco
import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from touchpath.scenes.task import TaskSpec

__all__ = [
    "SceneDynamics",
    "SweepResult",
    "apply_perturbation",
    "build_sweep_model",
    "kinematic_sweep",
    "make_dynamics",
    "perturb_spec",
    "perturbation_offsets",
    "spline_poses",
]

HELD_BODY = "held_object"  # body name touchpath.simulator.arm gives the TCP-frame object body
TCP_SITE = "tcp"


def perturbation_offsets(task: TaskSpec, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Position offsets (3,) m, base frame, per perturbed body name; {} without perturbation.

    Bodies are drawn in the order listed in the task file, x, y, z each, so a given seed gives
    the same offsets whatever the consumer.
    """
    pert = task.perturbation
    if pert is None:
        return {}
    mask = np.array([axis in pert.axes for axis in "xyz"], dtype=float)
    return {name: rng.normal(0.0, pert.sigma_m, size=3) * mask for name in pert.bodies}


def perturb_spec(spec: mujoco.MjSpec, task: TaskSpec, rng: np.random.Generator) -> None:
    """Offset the task's perturbed bodies in an uncompiled ``spec`` (see module docstring)."""
    for name, offset in perturbation_offsets(task, rng).items():
        body = spec.body(name)
        if body is None:
            raise ValueError(f"perturbation: scene has no body {name!r} (task {task.name})")
        body.pos = np.asarray(body.pos, dtype=float) + offset


def apply_perturbation(spec_or_model: Any, task: TaskSpec, seed: int) -> dict[str, np.ndarray]:
    """Jitter obstacle bodies with ``default_rng(seed)``; returns the offsets applied (m)."""
    rng = np.random.default_rng(seed)
    if isinstance(spec_or_model, mujoco.MjSpec):
        offsets = perturbation_offsets(task, np.random.default_rng(seed))
        perturb_spec(spec_or_model, task, rng)
        return offsets
    model = spec_or_model
    offsets = perturbation_offsets(task, rng)
    for name, offset in offsets.items():
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if bid < 0:
            raise ValueError(f"perturbation: model has no body {name!r} (task {task.name})")
        model.body_pos[bid] += offset
    return offsets


def _geoms_of(model: mujoco.MjModel, body_id: int) -> np.ndarray:
    return np.flatnonzero(model.geom_bodyid == body_id)


def _point_geom_distance(
    model: mujoco.MjModel, data: mujoco.MjData, g: int, p: np.ndarray
) -> float:
    """Distance (m) from point ``p`` to geom ``g``: exact for boxes, bounding sphere otherwise."""
    local = data.geom_xmat[g].reshape(3, 3).T @ (p - data.geom_xpos[g])
    if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
        outside = np.maximum(np.abs(local) - model.geom_size[g], 0.0)
        return float(np.linalg.norm(outside))
    return max(float(np.linalg.norm(local)) - float(model.geom_rbound[g]), 0.0)


class SceneDynamics:
    """The triggered cart of a task's ``dynamics`` spec (see the module docstring).

    ``object_geoms`` defaults to the geoms of body ``held_object``; the TCP is site ``tcp``.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        task: TaskSpec,
        data: mujoco.MjData | None = None,
        *,
        object_geoms: Any = None,
    ) -> None:
        spec = task.dynamics
        if spec is None:
            raise ValueError(f"task {task.name} has no dynamics")
        self.spec = spec
        self.model = model
        self.body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, spec.body)
        if self.body < 0:
            raise ValueError(f"dynamics: model has no body {spec.body!r} (task {task.name})")
        self.mocap = int(model.body_mocapid[self.body])
        if self.mocap < 0:
            raise ValueError(f"dynamics: body {spec.body!r} must be a mocap body")
        self.cart_geoms = _geoms_of(model, self.body)
        if object_geoms is None:
            held = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, HELD_BODY)
            object_geoms = _geoms_of(model, held) if held >= 0 else []
        self.object_geoms = np.asarray(list(object_geoms), dtype=int)
        self.tcp = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, TCP_SITE)
        # Parked position: the (possibly perturbed) rest position in the compiled model.
        self.parked = model.body_pos[self.body].copy()  # (3,) m
        disp = np.asarray(spec.displacement_m, dtype=float)
        self.travel = float(np.linalg.norm(disp))  # m
        self.direction = disp / self.travel if self.travel > 0 else np.zeros(3)
        self.trigger_time: float | None = None
        if data is not None:
            self.reset(data)

    @property
    def triggered(self) -> bool:
        """True once the cart has started to move in this attempt."""
        return self.trigger_time is not None

    def reset(self, model_or_data: Any, data: mujoco.MjData | None = None) -> None:
        """Park the cart and re-arm the trigger (call after ``mj_resetData``).

        Takes ``(model, data)`` or ``(data)``.
        """
        target = model_or_data if data is None else data
        self.trigger_time = None
        target.mocap_pos[self.mocap] = self.parked

    def distance(self, model: mujoco.MjModel, data: mujoco.MjData) -> float:
        """Current trigger distance (m), from geom poses of the last forward pass."""
        cap = 2.0 * self.spec.trigger_distance_m
        best = cap
        if self.spec.trigger_from == "tcp" and self.tcp >= 0:
            p = data.site_xpos[self.tcp]
            for g in self.cart_geoms:
                best = min(best, _point_geom_distance(model, data, int(g), p))
            return best
        for a in self.object_geoms:
            for b in self.cart_geoms:
                best = min(best, mujoco.mj_geomDistance(model, data, int(a), int(b), cap, None))
        return best

    def step(self, model_or_data: Any, data: mujoco.MjData | None = None) -> None:
        """Advance the cart to ``data.time``; call once per tick before ``mj_step``.

        Takes ``(model, data)``, or ``(data)`` alone with the model given at construction.
        """
        if data is None:
            model, data = self.model, model_or_data
        else:
            model = model_or_data
        if self.trigger_time is None:
            if self.distance(model, data) >= self.spec.trigger_distance_m:
                return
            self.trigger_time = float(data.time)
        moved = min(self.travel, self.spec.speed_m_s * (float(data.time) - self.trigger_time))
        data.mocap_pos[self.mocap] = self.parked + moved * self.direction


def make_dynamics(
    model: mujoco.MjModel, task: TaskSpec, rng: np.random.Generator | None = None
) -> SceneDynamics | None:
    """The task's dynamics object, or None when the scene is static. ``rng`` is unused: the
    cart is deterministic; the argument keeps build_model's call uniform."""
    del rng
    return SceneDynamics(model, task) if task.dynamics is not None else None


def spline_poses(control_points: Any, n: int) -> np.ndarray:
    """``n`` poses (n, 6) at uniform u of the cubic spline through ``control_points`` (N, 6).

    Uniform knots ``u_i = i/(N-1)``, not-a-knot ends: the path model of paper 4.1 as the
    planner builds it (N = 2 gives the segment, N = 3 the parabola).
    """
    pts = np.asarray(control_points, dtype=float)
    spline = CubicSpline(np.linspace(0.0, 1.0, len(pts)), pts, axis=0)
    return np.asarray(spline(np.linspace(0.0, 1.0, n)))


class SweepResult(NamedTuple):
    """Per-sample object-obstacle contact counts (M,), and the first contact sample or -1."""

    contacts: np.ndarray
    first_contact: int
    max_penetration_m: float


def build_sweep_model(task: TaskSpec, seed: int | None = 0) -> tuple[mujoco.MjModel, int]:
    """Scene + the held object on a free body named ``held_object`` (no arm).

    Returns (model, qpos address of the free joint). ``seed=None`` leaves the scene unperturbed.
    """
    spec = mujoco.MjSpec.from_file(str(task.scene_xml_path()))
    body = spec.worldbody.add_body(name=HELD_BODY)
    body.add_freejoint()
    for prim in task.held_object:
        geom = body.add_geom()
        geom.type = getattr(mujoco.mjtGeom, f"mjGEOM_{prim.type.upper()}")
        size = np.zeros(3)
        size[: len(prim.size)] = prim.size
        geom.size = size
        geom.pos = np.asarray(prim.pos, dtype=float)
        x, y, z, w = prim.quat_xyzw
        geom.quat = np.array([w, x, y, z])
        geom.rgba = np.asarray(prim.rgba, dtype=float)
    if seed is not None:
        perturb_spec(spec, task, np.random.default_rng(seed))
    model = spec.compile()
    joint = model.body_jntadr[model.nbody - 1]
    return model, int(model.jnt_qposadr[joint])


def kinematic_sweep(
    task: TaskSpec,
    poses: np.ndarray,
    *,
    seed: int | None = 0,
    speed_m_s: float | None = None,
) -> SweepResult:
    """Move the held object through ``poses`` (M, 6) (task convention) and count contacts.

    Sample k is reached at the time its path length (position, m) takes at ``speed_m_s``
    (default: the task's TCP speed); the cart, if any, moves by that clock. Only contacts
    between the held object and the scene count.
    """
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    model, adr = build_sweep_model(task, seed)
    data = mujoco.MjData(model)
    held = model.nbody - 1
    obj = _geoms_of(model, held)
    dyn = SceneDynamics(model, task, data, object_geoms=obj) if task.dynamics else None
    speed = speed_m_s or task.tcp_speed_m_s
    steps = np.linalg.norm(np.diff(poses[:, :3], axis=0), axis=1)
    times = np.concatenate([[0.0], np.cumsum(steps)]) / speed  # (M,) s
    R_ref = Rotation.from_quat(task.reference_quat_xyzw)
    quats = (Rotation.from_rotvec(poses[:, 3:]) * R_ref).as_quat()  # (M, 4) xyzw
    counts = np.zeros(len(poses), dtype=int)
    deepest = 0.0
    obj_set = set(obj.tolist())
    for k, (pose, q) in enumerate(zip(poses, quats, strict=True)):
        data.time = times[k]
        data.qpos[adr : adr + 3] = pose[:3]
        data.qpos[adr + 3 : adr + 7] = [q[3], q[0], q[1], q[2]]
        mujoco.mj_forward(model, data)
        if dyn is not None:
            dyn.step(model, data)
            mujoco.mj_forward(model, data)
        for i in range(data.ncon):
            c = data.contact[i]
            if (c.geom1 in obj_set) != (c.geom2 in obj_set) and c.dist < 0:
                counts[k] += 1
                deepest = max(deepest, -float(c.dist))
    hits = np.flatnonzero(counts)
    return SweepResult(counts, int(hits[0]) if len(hits) else -1, deepest)
