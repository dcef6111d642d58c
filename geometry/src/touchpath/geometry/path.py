"""Lengths of sampled paths."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["polyline_length", "segment_speeds"]


def polyline_length(poses: ArrayLike) -> float:
    """Euclidean length (m) of the polyline through the position part of poses (M, >= 3).

    The length of the samples as given, nothing interpolated between them (for the length of a
    spline through control points, see ``touchpath.method.spline.path_length``).
    """
    return float(np.linalg.norm(np.diff(np.asarray(poses)[:, :3], axis=0), axis=1).sum())


def segment_speeds(poses: ArrayLike, times: ArrayLike) -> np.ndarray:
    """(M-1,) TCP speed (m/s) of each segment between consecutive samples: the position part
    of poses (M, >= 3) at times (M,) s."""
    p = np.asarray(poses)[:, :3]
    return np.asarray(np.linalg.norm(np.diff(p, axis=0), axis=1) / np.diff(np.asarray(times)))
