"""A kinematic test executor: a rigid point set against axis-aligned boxes (the method's tests
and `touchpath bench record-data` run on it).

The held object is a set of points fixed in the TCP frame; at pose [p, r] a point o sits at
p + R o with R = Rot(r) @ R_ref (docs/conventions.md). The path is sampled as an executor
would (touchpath.method.spline.sample_for_execution); the first sample at which a point lies inside
an obstacle is the contact. Each penetrating point pushes back along the normal of the
nearest face of its box, proportionally to its depth, so the force points out of the
obstacle; the moment is sum (point - tcp) x force, about the TCP, as the conventions say.
The boxes are ``touchpath.geometry.box.Box`` (``Box.penetration``), the bridge mock's type.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from touchpath.geometry.box import Box
from touchpath.method.contact import Contact
from touchpath.method.loop import FollowOutcome
from touchpath.method.spline import sample_for_execution

Array = NDArray[np.float64]


def box_points(size: Sequence[float], spacing: float = 0.01) -> Array:
    """Points (P, 3) on the surface of a TCP-centred box of edge lengths ``size`` (m)."""
    axes = [np.linspace(-s / 2, s / 2, max(2, round(s / spacing) + 1)) for s in size]
    g = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    on_surface = np.any(np.isclose(np.abs(g), np.asarray(size) / 2), axis=1)
    out: Array = g[on_surface]
    return out


@dataclass
class KinematicExecutor:
    """A PathFollower over a static scene of boxes (contact wrench in N, N·m, base frame)."""

    obstacles: list[Box]
    held_points: Array  # (P, 3), TCP frame
    reference_quat_xyzw: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    step_m: float = 0.005
    speed_m_s: float = 0.2
    stiffness_n_m: float = 2000.0
    ik: Callable[[Array], Array] | None = None  # fills Contact.joint_positions when given
    followed: list[Array] = field(default_factory=list)

    def _world_points(self, poses: Array) -> Array:
        """Held points in base (M, P, 3) at poses (M, 6)."""
        R_ref = Rotation.from_quat(self.reference_quat_xyzw).as_matrix()
        R = Rotation.from_rotvec(poses[:, 3:]).as_matrix() @ R_ref  # (M, 3, 3)
        return poses[:, None, :3] + np.einsum("mij,pj->mpi", R, self.held_points)

    def follow(self, X: Array, attempt: int) -> FollowOutcome:
        """Follow the spline through X (N, 6); stop at the first sample in contact."""
        self.followed.append(np.array(X))
        poses, _ = sample_for_execution(X, self.step_m, self.speed_m_s)
        pts = self._world_points(poses)  # (M, P, 3)
        hit = np.zeros(poses.shape[0], dtype=bool)
        for box in self.obstacles:
            inside, _ = box.penetration(pts)
            hit |= inside.any(axis=1)
        seg = np.linalg.norm(np.diff(poses[:, :3], axis=0), axis=1)
        if not hit.any():
            return FollowOutcome(True, None, float(seg.sum()))
        m = int(np.argmax(hit))
        tcp = poses[m, :3]
        force = np.zeros(3)
        moment = np.zeros(3)
        for box in self.obstacles:
            inside, push = box.penetration(pts[m])
            f = self.stiffness_n_m * push[inside]  # (k, 3)
            force += f.sum(axis=0)
            moment += np.cross(pts[m][inside] - tcp, f).sum(axis=0)
        joints = None if self.ik is None else np.asarray(self.ik(poses[m : m + 1]))[0]
        contact = Contact(poses[m], np.concatenate([force, moment]), joints)
        return FollowOutcome(False, contact, float(seg[:m].sum()))
