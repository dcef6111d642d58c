"""The simulator's 6-DOF arms built with MuJoCo's MjSpec, and their DH kinematics.

Two arms, chosen with ``touchpath sim --arm NAME`` (:data:`ARMS`): ``paper``, the paper's arm
(Appendix A, Table A1; the default), and ``ur5e``, Universal Robots' UR5e from its published
standard DH parameters (d1 = 0.1625, a2 = -0.425, a3 = -0.3922, d4 = 0.1333, d5 = 0.0997,
d6 = 0.0996 m, alpha = [pi/2, 0, 0, pi/2, -pi/2, 0], no joint offsets), joint limits +-2 pi,
180 deg/s per joint, reach 0.85 m. Each :class:`ArmSpec` carries its DH table, limits, a ready
pose and its workspace; the rest of this module describes both.

Kinematics: standard Denavit-Hartenberg, ``T_i = Rot_z(theta_i + offset_i) Trans_z(d_i)
Trans_x(a_i) Rot_x(alpha_i)``, base frame = DH frame 0 = MuJoCo world frame (z up). The TCP
(site ``tcp``) is the origin of DH frame 6, at the flange; the body ``held_object`` is welded
there with the identity transform, so the task's object geoms are given in the TCP frame.

MuJoCo layout: body ``link{i}`` sits at DH frame ``i-1`` and carries hinge ``joint{i}`` about
its local z. Its child is placed by the constant part of the DH transform,
``Rot_z(offset_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)``, so the joint's rotation
``Rot_z(theta_i)`` comes first, exactly as in the DH product. ``flange`` (after ``link6``) is
DH frame 6.

Decisions, and why:

* Link geoms are visual only (``contype = conaffinity = 0``). The paper detects contact of the
  held object alone, and the wrench estimate ``pinv(J^T) tau`` is only meaningful for forces
  that act on the end-effector; a link touching an obstacle would give a wrench at the TCP
  that describes nothing physical. Only the held object's geoms collide.
* Joint limits: +-pi on every joint (the links do not collide with each other, so no folding
  limit is needed for the simulation); velocity limit pi rad/s per joint, a typical figure for
  arms of this size. Both are in :data:`JOINT_LIMITS` and :data:`JOINT_VEL_LIMITS`.
* Control: a PD servo per joint made of a ``position`` actuator (kp) and a ``velocity``
  actuator (kv) whose control is the reference joint velocity, so the servo tracks
  ``tau = kp (q_ref - q) + kv (qd_ref - qd)`` without the lag a damping-only kv gives. Both
  actuator kinds are velocity-implicit under the ``implicitfast`` integrator, so the high gains
  are stable at the 1 ms step. A modest armature (reflected rotor inertia) keeps the
  joint-space inertia well conditioned without making the arm heavy: the inertia the held
  object brings into a collision sets the impact force at the first contact tick, and a heavy
  arm (armature 2 kg m^2 was tried) gives hundreds of N where the paper's measured contact
  forces were of the order of 1-10 N (Table 3 sets sigma = 0.1 N at 1-25 % of them).
* Gravity stays on for the scene, but every arm body has ``gravcomp = 1`` (compensated, as a
  real controller does), and the held object has zero mass (paper, Appendix A).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from touchpath.geometry.dh import PAPER_DH, DHRow

__all__ = [
    "ARMATURE",
    "ARMS",
    "DOF",
    "JOINT_LIMITS",
    "JOINT_NAMES",
    "JOINT_VEL_LIMITS",
    "KP",
    "KV",
    "MAX_REACH_M",
    "PAPER_ARM",
    "PAPER_DH",
    "ROBOT_NAME",
    "UR5E_ARM",
    "ArmSpec",
    "DHRow",
    "add_arm",
    "dh_fk",
    "dh_transform",
    "get_arm",
]

ROBOT_NAME = "touchpath-paper-6dof"
DOF = 6


JOINT_NAMES: tuple[str, ...] = tuple(f"joint{i + 1}" for i in range(DOF))
JOINT_LIMITS = np.array([[-np.pi, np.pi]] * DOF)  # (6, 2) rad, [lower, upper]
JOINT_VEL_LIMITS = np.full(DOF, np.pi)  # (6,) rad/s
# Upper bound on the TCP's distance from the shoulder (joint 2 axis point, on the base z axis
# at d1): the sum of all link lengths after it. Used for the workspace check.
MAX_REACH_M = float(sum(abs(r.d) + abs(r.a) for r in PAPER_DH[1:]))


@dataclass(frozen=True, eq=False)
class ArmSpec:
    """One simulated arm: what the MuJoCo model, the IK and ``ExecutorInfo`` need of it.

    ``dh`` standard DH rows; ``joint_limits`` (6, 2) rad; ``joint_vel_limits`` (6,) rad/s;
    ``home_q`` (6,) rad a ready pose (TCP pointing down in front of the base), the IK seed
    for a task's start pose; ``shoulder`` (3,) m and ``reach_m`` the workspace sphere
    (``ExecutorInfo.workspace``).
    """

    name: str
    robot: str
    dh: tuple[DHRow, ...]
    joint_limits: np.ndarray
    joint_vel_limits: np.ndarray
    home_q: np.ndarray
    shoulder: tuple[float, float, float]
    reach_m: float


UR5E_DH: tuple[DHRow, ...] = (
    DHRow(0.0, 0.1625, 0.0, np.pi / 2),
    DHRow(0.0, 0.0, -0.425, 0.0),
    DHRow(0.0, 0.0, -0.3922, 0.0),
    DHRow(0.0, 0.1333, 0.0, np.pi / 2),
    DHRow(0.0, 0.0997, 0.0, -np.pi / 2),
    DHRow(0.0, 0.0996, 0.0, 0.0),
)
"""Universal Robots' published UR5e DH parameters (standard DH), theta_i = q_i."""

PAPER_ARM = ArmSpec(
    name="paper",
    robot=ROBOT_NAME,
    dh=PAPER_DH,
    joint_limits=JOINT_LIMITS,
    joint_vel_limits=JOINT_VEL_LIMITS,
    # TCP near (0.5, 0, 0.3) m, pointing down.
    home_q=np.array([-1.805, 0.201, -1.727, 0.0, 1.214, -1.805]),
    shoulder=(0.0, 0.0, 0.106),
    reach_m=0.95,
)
UR5E_ARM = ArmSpec(
    name="ur5e",
    robot="universal-robots-ur5e",
    dh=UR5E_DH,
    joint_limits=np.array([[-2 * np.pi, 2 * np.pi]] * DOF),
    joint_vel_limits=np.full(DOF, np.pi),  # 180 deg/s, UR5e datasheet
    # TCP near (0.45, 0.13, 0.3) m pointing down, elbow up, clear of the wrist singularity.
    home_q=np.array([np.pi, -1.559, 2.058, -2.070, -np.pi / 2, 0.0]),
    shoulder=(0.0, 0.0, 0.1625),
    reach_m=0.85,
)
ARMS: dict[str, ArmSpec] = {arm.name: arm for arm in (PAPER_ARM, UR5E_ARM)}
"""The arms ``touchpath sim --arm`` offers, by name; ``paper`` is the default."""


def get_arm(name: str) -> ArmSpec:
    """The arm called ``name``; ValueError listing the valid names otherwise."""
    try:
        return ARMS[name]
    except KeyError:
        raise ValueError(f"unknown arm {name!r}; valid: {', '.join(ARMS)}") from None


# Servo and inertia figures (see the module docstring). Units: N m/rad, N m s/rad, kg m^2.
KP = np.array([8000.0, 8000.0, 6000.0, 3000.0, 3000.0, 2000.0])
KV = np.array([400.0, 400.0, 300.0, 120.0, 120.0, 80.0])
ARMATURE = np.array([0.1, 0.1, 0.075, 0.025, 0.025, 0.015])
# Link masses (kg) and a diagonal inertia (kg m^2) for each moving body: plausible figures, the
# servo makes the result insensitive to them.
_LINK_MASS = (4.0, 6.0, 3.0, 2.0, 1.0, 0.5)
_LINK_INERTIA = (0.02, 0.08, 0.03, 0.01, 0.005, 0.002)
_LINK_RADIUS = (0.06, 0.055, 0.05, 0.045, 0.04, 0.035)
_LINK_RGBA = (0.75, 0.77, 0.80, 1.0)


def dh_transform(theta: float, row: DHRow) -> np.ndarray:
    """Homogeneous transform (4, 4) of one DH row at joint angle ``theta`` (rad, w/o offset)."""
    t = theta + row.offset
    ct, st = np.cos(t), np.sin(t)
    ca, sa = np.cos(row.alpha), np.sin(row.alpha)
    return np.array(
        [
            [ct, -st * ca, st * sa, row.a * ct],
            [st, ct * ca, -ct * sa, row.a * st],
            [0.0, sa, ca, row.d],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_fk(q: np.ndarray, table: tuple[DHRow, ...] = PAPER_DH) -> np.ndarray:
    """TCP pose (4, 4) in the base frame for joint angles ``q`` (6,) rad: the DH product."""
    T = np.eye(4)
    for theta, row in zip(np.asarray(q, dtype=float), table, strict=True):
        T = T @ dh_transform(float(theta), row)
    return T


def _quat_wxyz(R: np.ndarray) -> np.ndarray:
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(R).ravel())
    return quat


def _visual_capsule(body: mujoco.MjsBody, start: np.ndarray, end: np.ndarray, r: float) -> None:
    if np.linalg.norm(end - start) < 1e-6:
        return
    geom = body.add_geom()
    geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    geom.fromto = np.concatenate([start, end])
    geom.size = np.array([r, 0.0, 0.0])
    geom.contype = 0
    geom.conaffinity = 0
    geom.group = 1
    geom.rgba = np.array(_LINK_RGBA)
    # Visual geoms must not add mass: the bodies carry explicit inertials.
    geom.density = 0.0


def add_arm(spec: mujoco.MjSpec, arm: ArmSpec = PAPER_ARM) -> mujoco.MjsBody:
    """Add ``arm`` (bodies, joints, actuators, site ``tcp``, body ``held_object``) to ``spec``.

    The base sits at the world origin. Actuators ``pos{i}`` (position, kp) and ``vel{i}``
    (velocity reference, kv) are added per joint, in that order: ``ctrl[:6]`` are joint
    position references (rad), ``ctrl[6:]`` joint velocity references (rad/s).
    Returns the ``held_object`` body (TCP frame) to which object geoms are added.
    """
    base = spec.worldbody.add_body(name="arm_base")
    pedestal = base.add_geom()
    pedestal.type = mujoco.mjtGeom.mjGEOM_CYLINDER
    pedestal.size = np.array([0.07, 0.03, 0.0])
    pedestal.pos = np.array([0.0, 0.0, 0.03])
    pedestal.contype = 0
    pedestal.conaffinity = 0
    pedestal.group = 1
    pedestal.rgba = np.array([0.3, 0.3, 0.32, 1.0])

    table = arm.dh
    parent = base
    for i, row in enumerate(table):
        link = parent.add_body(name=f"link{i + 1}")
        if i > 0:
            # Placed by the constant part of the previous row, see the module docstring.
            _place(link, table[i - 1])
        link.gravcomp = 1.0
        link.explicitinertial = True
        link.mass = _LINK_MASS[i]
        link.inertia = np.full(3, _LINK_INERTIA[i])
        joint = link.add_joint()
        joint.name = JOINT_NAMES[i]
        joint.type = mujoco.mjtJoint.mjJNT_HINGE
        joint.axis = np.array([0.0, 0.0, 1.0])
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        # The spec's angle unit applies to joint ranges (MJCF's default is degrees).
        joint.range = arm.joint_limits[i] * (180.0 / np.pi if spec.compiler.degree else 1.0)
        joint.armature = float(ARMATURE[i])
        # Link geometry in this body's frame: along z by d, then along the rotated x by a.
        elbow = np.array([0.0, 0.0, row.d])
        tip = elbow + row.a * np.array([np.cos(row.offset), np.sin(row.offset), 0.0])
        _visual_capsule(link, np.zeros(3), elbow, _LINK_RADIUS[i])
        _visual_capsule(link, elbow, tip, _LINK_RADIUS[i])
        parent = link

    flange = parent.add_body(name="flange")
    _place(flange, table[-1])
    flange.gravcomp = 1.0
    tcp = flange.add_site()
    tcp.name = "tcp"
    tcp.size = np.array([0.01, 0.01, 0.01])
    tcp.rgba = np.array([1.0, 0.2, 0.2, 0.6])
    tcp.group = 2
    held = flange.add_body(name="held_object")

    for i in range(DOF):
        pos = spec.add_actuator()
        pos.name = f"pos{i + 1}"
        pos.target = JOINT_NAMES[i]
        pos.trntype = mujoco.mjtTrn.mjTRN_JOINT
        pos.set_to_position(kp=float(KP[i]))
    for i in range(DOF):
        vel = spec.add_actuator()
        vel.name = f"vel{i + 1}"
        vel.target = JOINT_NAMES[i]
        vel.trntype = mujoco.mjtTrn.mjTRN_JOINT
        vel.set_to_velocity(kv=float(KV[i]))
    return held


def _place(body: mujoco.MjsBody, row: DHRow) -> None:
    """Set ``body``'s pose in its parent to the constant part of DH row ``row``."""
    T = dh_transform(0.0, row)
    body.pos = T[:3, 3].copy()
    body.quat = _quat_wxyz(T[:3, :3])
