"""Pose conversions between the wire convention and absolute rotations.

A wire pose is ``[x, y, z, rx, ry, rz]`` in the base frame with ``r`` a rotation vector
relative to the task's reference orientation: ``R_abs = Rot(r) @ R_ref``, ``R_ref`` given as a
quaternion ``[x, y, z, w]`` (docs/conventions.md). MuJoCo's ``[w, x, y, z]`` never leaves
``simulator/``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from touchpath.geometry.rotations import quat_xyzw_to_matrix

__all__ = [
    "absolute_rotations",
    "quat_xyzw_to_matrix",
    "relative_rotvec",
    "rotation_error",
]


def absolute_rotations(rotvecs: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
    """Absolute TCP orientations (M, 3, 3) from rotation vectors (M, 3) relative to ``R_ref``."""
    rel = Rotation.from_rotvec(np.atleast_2d(rotvecs)).as_matrix()  # (M, 3, 3)
    return np.asarray(rel @ R_ref)


def relative_rotvec(R_abs: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
    """Rotation vector (3,) rad, base-frame axis, with ``R_abs = Rot(r) @ R_ref``."""
    return np.asarray(Rotation.from_matrix(R_abs @ R_ref.T).as_rotvec())


def rotation_error(R_target: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Axis-angle vector (3,) rad, base frame, of the rotation taking ``R`` to ``R_target``.

    ``R_err = R_target R^T``; for angles well below pi the vector comes from the skew part
    (``l = [R32 - R23, R13 - R31, R21 - R12]``, angle ``atan2(|l|, trace - 1)``), which is
    exact and smooth; near pi the skew part vanishes and the axis is read from the diagonal,
    as in the method the paper cites for its IK (ref. [26]).
    """
    E = R_target @ R.T
    (e00, e01, e02), (e10, e11, e12), (e20, e21, e22) = E.tolist()
    lx, ly, lz = e21 - e12, e02 - e20, e10 - e01
    norm_l = math.sqrt(lx * lx + ly * ly + lz * lz)
    trace = e00 + e11 + e22
    if norm_l > 1e-9:
        s = math.atan2(norm_l, trace - 1.0) / norm_l
        return np.array([s * lx, s * ly, s * lz])
    if trace > 0.0:
        return np.zeros(3)  # identity
    # Angle pi: axis from the diagonal, signs fixed by the off-diagonal terms.
    diag = np.array([E[0, 0], E[1, 1], E[2, 2]])
    axis = np.sqrt(np.clip((diag + 1.0) / 2.0, 0.0, None))
    k = int(np.argmax(axis))
    sign = np.sign(np.array([E[k, 0] + E[0, k], E[k, 1] + E[1, k], E[k, 2] + E[2, k]]))
    sign[k] = 1.0
    return np.asarray(np.pi * axis * np.where(sign == 0.0, 1.0, sign))
