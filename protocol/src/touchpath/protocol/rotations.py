"""The few rotation formulas a bridge needs to turn wire poses into absolute orientations.

NumPy only (no SciPy in the protocol). A wire pose carries a rotation vector ``r`` relative to
the trajectory's reference ``R_ref`` (quaternion ``[x, y, z, w]``); the absolute TCP
orientation in ``base`` is ``R_abs = Rot(r) @ R_ref``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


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


def quat_xyzw_to_matrix(q: Sequence[float] | np.ndarray) -> np.ndarray:
    """(3, 3) rotation matrix of a quaternion ``[x, y, z, w]`` (normalised here)."""
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def absolute_rotation(
    r: Sequence[float] | np.ndarray, reference_quat_xyzw: Sequence[float] | np.ndarray
) -> np.ndarray:
    """(3, 3) absolute TCP orientation in base: ``Rot(r) @ R_ref``."""
    return rotvec_to_matrix(r) @ quat_xyzw_to_matrix(reference_quat_xyzw)
