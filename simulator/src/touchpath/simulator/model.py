"""Compose the MuJoCo model of one task: the arm, the scene's obstacles and the held object.

``build_model(task, seed)`` reads ``scenes/src/touchpath/scenes/<name>/scene.xml`` (obstacles only;
its world frame is the robot base frame), adds the arm of :mod:`touchpath.simulator.arm` at the
origin, puts the task's held-object geoms on the body ``held_object`` (TCP frame), applies the
scene's seeded perturbation and returns the compiled model with the indices the simulator needs.

``build_model(None)`` is the arm over a floor, for tests; ``obstacles=`` and ``held_geoms=``
add primitives programmatically in either case.

The scene engineer's hooks live in ``touchpath.simulator.scene_dynamics``; when that module defines
``perturb_spec(spec, task, rng)`` it is called on the uncompiled spec, and when it defines
``make_dynamics(model, data, task)`` the object it returns is stepped by the executor (see
:class:`DynamicsHook`).
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple, Protocol

import mujoco
import numpy as np

from touchpath.simulator.arm import DOF, JOINT_NAMES, PAPER_ARM, ArmSpec, add_arm

__all__ = [
    "HELD_FRICTION",
    "HELD_SOLREF",
    "TIMESTEP_S",
    "ArmModel",
    "DynamicsHook",
    "ModelError",
    "Primitive",
    "build_model",
]

TIMESTEP_S = 0.001  # 1 kHz control and torque sampling (paper 5.1)
# Contact of the held object with anything: MuJoCo's direct soft-contact form
# (-stiffness s^-2, -damping s^-1, per unit of constraint-space mass). The default
# (time constant 0.02 s, critical damping) has a damping of ~105 s^-1, so a 0.2 m/s
# impact gives ~100 N on the first tick; 20 s^-1 gives ~20 N, closer to the paper's contact
# forces, and 1e4 s^-2 keeps the object from sinking in (about 1 mm under 50 N). Held geoms get
# priority 1, so these parameters win over whatever the scene's geoms say, friction included.
HELD_SOLREF = (-1.0e4, -20.0)
# Sliding, torsional, rolling friction of the held object's contacts (a plastic or metal part on
# painted steel). With friction the force at an impact tilts from the surface normal (the arm's
# Cartesian inertia couples the axes and friction holds the tangential part): about 14 deg at
# 0.2 m/s head-on into a wall, 0 deg without friction.
HELD_FRICTION = (0.5, 0.005, 0.0001)


class ModelError(ValueError):
    """A model that cannot be built: missing scene file, bad geom description."""


class Primitive(NamedTuple):
    """A geom for tests or the held object: ``type`` one of box/sphere/capsule/cylinder.

    ``size`` as MuJoCo uses it (box half-sizes, m); ``pos`` (3,) m and ``quat_xyzw`` (4,) in
    the parent frame (world for obstacles, TCP for held geoms).
    """

    type: str
    size: Sequence[float]
    pos: Sequence[float] = (0.0, 0.0, 0.0)
    quat_xyzw: Sequence[float] = (0.0, 0.0, 0.0, 1.0)
    name: str | None = None
    rgba: Sequence[float] = (0.8, 0.5, 0.2, 1.0)
    condim: int = 3
    """MuJoCo contact dimensionality: 1 frictionless, 3 with sliding friction."""


class DynamicsHook(Protocol):
    """What the executor calls on a scene's dynamics object every tick (duck-typed); the cart's
    :class:`touchpath.simulator.scene_dynamics.SceneDynamics` is one."""

    def step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Advance the scene's own state (e.g. move a cart) before ``mj_step``."""


_GEOM_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
}


@dataclass
class ArmModel:
    """A compiled model and the indices the simulator reads.

    ``qpos_adr`` / ``dof_adr`` (6,) index the arm's joints in ``qpos`` / ``qvel``;
    ``held_geoms`` are the geom ids of the held object (the only arm geoms that collide);
    ``robot`` is the arm that was built (its DH table, limits, ready pose and workspace).
    """

    model: mujoco.MjModel
    tcp_site: int
    held_body: int
    held_geoms: frozenset[int]
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    task: Any = None
    seed: int = 0
    dynamics: Any = None
    info: dict[str, Any] = field(default_factory=dict)
    robot: ArmSpec = PAPER_ARM

    def make_data(self) -> mujoco.MjData:
        """A fresh MjData for this model."""
        return mujoco.MjData(self.model)


def _add_primitive(body: mujoco.MjsBody, prim: Any, collide: bool, massless: bool) -> None:
    kind = str(prim.type)
    if kind not in _GEOM_TYPES:
        raise ModelError(f"geom type {kind!r} unknown; valid: {', '.join(_GEOM_TYPES)}")
    geom = body.add_geom()
    name = getattr(prim, "name", None)
    if name:
        geom.name = name
    geom.type = _GEOM_TYPES[kind]
    size = np.zeros(3)
    size[: len(prim.size)] = prim.size
    geom.size = size
    geom.pos = np.asarray(prim.pos, dtype=float)
    x, y, z, w = (float(v) for v in prim.quat_xyzw)
    geom.quat = np.array([w, x, y, z])  # MuJoCo order stays inside simulator/
    geom.rgba = np.asarray(getattr(prim, "rgba", (0.8, 0.5, 0.2, 1.0)), dtype=float)
    geom.condim = int(getattr(prim, "condim", 3))
    if not collide:
        geom.contype = 0
        geom.conaffinity = 0
    if massless:
        geom.density = 0.0  # the paper's object has zero mass
        geom.priority = 1
        geom.solref = np.array(HELD_SOLREF)
        mu = getattr(prim, "friction", None)
        sliding = HELD_FRICTION[0] if mu is None else float(mu)
        geom.friction = np.array([sliding, *HELD_FRICTION[1:]])


def _base_spec() -> mujoco.MjSpec:
    spec = mujoco.MjSpec()
    spec.modelname = "touchpath_arm"
    floor = spec.worldbody.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = np.array([2.0, 2.0, 0.05])
    floor.rgba = np.array([0.55, 0.6, 0.65, 1.0])
    light = spec.worldbody.add_light()
    light.pos = np.array([0.0, 0.0, 3.0])
    light.dir = np.array([0.0, 0.0, -1.0])
    return spec


def _scene_hooks() -> Any:
    try:
        return importlib.import_module("touchpath.simulator.scene_dynamics")
    except ModuleNotFoundError as exc:
        if exc.name == "touchpath.simulator.scene_dynamics":
            return None
        raise


def _set_options(spec: mujoco.MjSpec) -> None:
    spec.option.timestep = TIMESTEP_S
    # Velocity-implicit integration keeps the stiff PD servo stable at 1 ms.
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # Dense constraint Jacobian: small models, and the sensing reads contact rows of it.
    spec.option.jacobian = mujoco.mjtJacobian.mjJAC_DENSE


def build_model(
    task: Any = None,
    seed: int = 0,
    *,
    obstacles: Sequence[Any] = (),
    held_geoms: Sequence[Any] | None = None,
    arm: ArmSpec = PAPER_ARM,
) -> ArmModel:
    """Build the model of ``task`` (a ``touchpath.scenes.task.TaskSpec``, or None for arm + floor).

    ``seed`` drives the scene's perturbation (same seed, same obstacle placement).
    ``obstacles`` are extra world geoms (:class:`Primitive`, world frame) and ``held_geoms``
    replaces the task's held object (TCP frame); both exist for tests and tools. ``arm``
    is the robot (:data:`touchpath.simulator.arm.ARMS`; the paper's by default).
    """
    rng = np.random.default_rng(seed)
    if task is None:
        spec = _base_spec()
    else:
        path = task.scene_xml_path()
        if not path.is_file():
            raise ModelError(f"scene file {path} does not exist")
        spec = mujoco.MjSpec.from_file(str(path))
    _set_options(spec)
    held = add_arm(spec, arm)
    geoms = held_geoms if held_geoms is not None else (task.held_object if task else ())
    for prim in geoms:
        _add_primitive(held, prim, collide=True, massless=True)
    for prim in obstacles:
        _add_primitive(spec.worldbody, prim, collide=True, massless=False)

    hooks = _scene_hooks() if task is not None else None
    if hooks is not None and hasattr(hooks, "perturb_spec"):
        hooks.perturb_spec(spec, task, rng)

    try:
        model = spec.compile()
    except ValueError as exc:
        raise ModelError(f"model does not compile: {exc}") from exc

    tcp = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tcp")
    held_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "held_object")
    joint_ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in JOINT_NAMES]
    held_geom_ids = frozenset(int(g) for g in np.flatnonzero(model.geom_bodyid == held_id))
    built = ArmModel(
        model=model,
        tcp_site=tcp,
        held_body=held_id,
        held_geoms=held_geom_ids,
        qpos_adr=model.jnt_qposadr[joint_ids].copy(),
        dof_adr=model.jnt_dofadr[joint_ids].copy(),
        task=task,
        seed=seed,
        robot=arm,
    )
    assert built.qpos_adr.shape == (DOF,)
    if hooks is not None and hasattr(hooks, "make_dynamics"):
        built.dynamics = hooks.make_dynamics(model, task, np.random.default_rng([seed, 1]))
    return built
