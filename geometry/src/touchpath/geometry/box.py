"""An axis-aligned box obstacle and how far a point is inside it (kinematic contact models).

The bridge kit's kinematic mock (``touchpath.bridge.mock``) and the method's kinematic test
executor (``touchpath.bench.kinematic_executor``) both model obstacles with it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Box"]

_OUTWARD_NORMALS = np.vstack([-np.eye(3), np.eye(3)])  # of the -x,-y,-z,+x,+y,+z faces


@dataclass(frozen=True)
class Box:
    """An axis-aligned obstacle box, corners ``lower`` and ``upper`` in base (m)."""

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]

    def push_out(self, p: np.ndarray) -> np.ndarray | None:
        """Penetration vector (m) that moves point ``p`` out through the nearest face, or None
        when ``p`` is outside."""
        lo, hi = np.asarray(self.lower), np.asarray(self.upper)
        if np.any(p <= lo) or np.any(p >= hi):
            return None
        depths = np.concatenate([p - lo, hi - p])  # (6,) distance to -x,-y,-z,+x,+y,+z faces
        face = int(np.argmin(depths))
        out = np.zeros(3)
        out[face % 3] = -depths[face] if face < 3 else depths[face]
        return out

    def penetration(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For points (..., 3): the inside mask (...,) and the push (..., 3) of each point out
        through its nearest face (meaningful where inside), vectorised."""
        lo, hi = np.asarray(self.lower), np.asarray(self.upper)
        depth = np.concatenate([pts - lo, hi - pts], axis=-1)  # (..., 6): -x,-y,-z,+x,+y,+z
        inside = np.all(depth > 0, axis=-1)
        face = np.argmin(depth, axis=-1)
        push = _OUTWARD_NORMALS[face] * np.min(depth, axis=-1)[..., None]
        return inside, push
