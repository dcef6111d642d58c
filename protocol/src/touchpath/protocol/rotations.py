"""The few rotation formulas a bridge needs to turn wire poses into absolute orientations.

NumPy only (no SciPy in the protocol); ``quat_xyzw_to_matrix`` is
``touchpath.geometry``'s, re-imported here. A wire pose carries a rotation vector ``r`` relative to
the trajectory's reference ``R_ref`` (quaternion ``[x, y, z, w]``); the absolute TCP
orientation in ``base`` is ``R_abs = Rot(r) @ R_ref``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from touchpath.geometry.rotations import quat_xyzw_to_matrix

__all__ = ["absolute_rotation", "quat_xyzw_to_matrix", "rotvec_to_matrix"]


def rotvec_to_matrix(r: Sequence[float] | np.ndarray) -> np.ndarray:
    """(3, 3) rotation matrix of the rotation vector ``r = angle * axis`` (rad), Rodrigues."""
    r = np.asarray(r, dtype=float)
    angle = float(np.linalg.norm(r))
    k = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])  # [r]x
    if angle < 1e-8:
        # Second-order Taylor expansion avoids dividing by a vanishing angle.
        return np.eye(3) + k + 0.5 * (k @ k)
    k /= angle
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def absolute_rotation(
    r: Sequence[float] | np.ndarray, reference_quat_xyzw: Sequence[float] | np.ndarray
) -> np.ndarray:
    """(3, 3) absolute TCP orientation in base: ``Rot(r) @ R_ref``."""
    return rotvec_to_matrix(r) @ quat_xyzw_to_matrix(reference_quat_xyzw)
