"""Lengths of sampled paths."""

from __future__ import annotations

import numpy as np

__all__ = ["polyline_length"]


def polyline_length(poses: np.ndarray) -> float:
    """Euclidean length (m) of the polyline through the position part of poses (M, >= 3).

    The length of the samples as given, nothing interpolated between them (for the length of a
    spline through control points, see ``touchpath.method.spline.path_length``).
    """
    return float(np.linalg.norm(np.diff(np.asarray(poses)[:, :3], axis=0), axis=1).sum())
