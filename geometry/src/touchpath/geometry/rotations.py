"""Rotation formulas in NumPy alone (no SciPy: the protocol depends on this module)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["quat_xyzw_to_matrix"]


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
