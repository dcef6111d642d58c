"""Path model (paper 4.1): a cubic spline through the control points on uniform knots.

A path is given by its control points ``X`` (N, 6): rows ``[x, y, z, rx, ry, rz]`` in the
``base`` frame, the rotation vector relative to the task's reference orientation (see
docs/conventions.md). Every coordinate is interpolated independently over the path parameter
``u`` in [0, 1] with knots ``u_i = i / (N - 1)``.

Boundary condition: *not-a-knot* (SciPy's ``CubicSpline`` default), which for N >= 4 makes the
third derivative continuous at the second and the penultimate knot, so a taught path is not
bent by an arbitrary end condition. With N = 3 not-a-knot degenerates to the single parabola
through the three points and with N = 2 to the straight segment; SciPy does exactly that, and
we keep it: both are the lowest-degree curves through the points, so nothing is invented.

Because the spline is linear in its data, ``path(u) = B(u) @ X`` with a basis ``B`` that
depends only on N and the sample parameters; it is computed once per (N, N_q) and cached.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline

from touchpath.geometry.path import polyline_length
from touchpath.method.errors import PlannerError

Array = NDArray[np.float64]

__all__ = [
    "basis",
    "basis_at",
    "evaluate",
    "evaluation_params",
    "knots",
    "path_length",
    "sample_for_execution",
    "tangent_at_knots",
]


def knots(n: int) -> Array:
    """Uniform knots ``u_i = i / (N - 1)``, (N,)."""
    if n < 2:
        raise PlannerError(f"a path needs at least 2 control points, got {n}")
    return np.linspace(0.0, 1.0, n)


def evaluation_params(n_q: int) -> Array:
    """The N_q evaluation parameters, uniform in u over [0, 1], (N_q,)."""
    if n_q < 2:
        raise PlannerError(f"need at least 2 evaluation poses, got {n_q}")
    return np.linspace(0.0, 1.0, n_q)


def _spline_of_identity(n: int) -> CubicSpline:
    # Column j of the identity is control point j's cardinal function.
    return CubicSpline(knots(n), np.eye(n), axis=0)


def basis_at(n: int, u: Array, nu: int = 0) -> Array:
    """Basis (len(u), N) such that ``basis_at(N, u) @ X`` is the path (or its ``nu``-th
    derivative with respect to u) at the parameters ``u``."""
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    out: Array = np.ascontiguousarray(_spline_of_identity(n)(u, nu))
    return out


@lru_cache(maxsize=64)
def _basis_cached(n: int, n_q: int) -> Array:
    b = basis_at(n, evaluation_params(n_q))
    b.setflags(write=False)
    return b


def basis(n: int, n_q: int) -> Array:
    """Cached read-only basis B (N_q, N) for the N_q uniform evaluation poses."""
    return _basis_cached(int(n), int(n_q))


def evaluate(X: Array, n_q: int) -> Array:
    """The N_q evaluation poses ``B @ X``, (N_q, 6), base frame."""
    X = np.asarray(X, dtype=float)
    return basis(X.shape[0], n_q) @ X


def tangent_at_knots(X: Array) -> Array:
    """Position tangent dp/du at each control point, (N, 3), metres per unit u."""
    X = np.asarray(X, dtype=float)
    return basis_at(X.shape[0], knots(X.shape[0]), nu=1) @ X[:, :3]


def path_length(X: Array, n_samples: int = 2001) -> float:
    """Euclidean length of the position part of the path, metres (polyline over
    ``n_samples`` uniform parameters; 2001 samples are well under 0.1 mm off for paths of
    the paper's size)."""
    return polyline_length(evaluate(X, n_samples))


def sample_for_execution(
    X: Array,
    step_m: float = 0.005,
    speed_m_s: float = 0.1,
    *,
    step_rad: float = 0.02,
    angular_speed_rad_s: float = 0.5,
    n_fine: int = 4001,
) -> tuple[Array, Array]:
    """Densely sampled, timed poses for an executor.

    Samples are spaced at most ``step_m`` in position and ``step_rad`` in rotation vector
    (whichever binds). Timing is at constant TCP speed ``speed_m_s`` along the position
    path; where the TCP barely moves but the orientation turns, a segment is given at least
    the time to turn at ``angular_speed_rad_s``, so a pure rotation is never instantaneous.

    Returns ``(poses (M, 6), times (M,))``: base-frame poses as ``[x, y, z, rx, ry, rz]``
    and seconds from start, ``times[0] == 0``, strictly increasing.
    """
    if not (step_m > 0 and speed_m_s > 0 and step_rad > 0 and angular_speed_rad_s > 0):
        raise PlannerError("step_m, speed_m_s, step_rad and angular_speed_rad_s must be > 0")
    X = np.asarray(X, dtype=float)
    fine = evaluate(X, n_fine)  # (n_fine, 6)
    dp = np.linalg.norm(np.diff(fine[:, :3], axis=0), axis=1)
    dr = np.linalg.norm(np.diff(fine[:, 3:], axis=0), axis=1)
    # A "distance" in steps: the number of samples a piece needs under either bound.
    effort = np.concatenate([[0.0], np.cumsum(np.maximum(dp / step_m, dr / step_rad))])
    m = max(2, int(np.ceil(effort[-1])) + 1)
    u_fine = evaluation_params(n_fine)
    u = np.interp(np.linspace(0.0, effort[-1], m), effort, u_fine) if effort[-1] > 0 else None
    if u is None:
        u = np.linspace(0.0, 1.0, m)
    poses = basis_at(X.shape[0], u) @ X  # (M, 6)
    seg_p = np.linalg.norm(np.diff(poses[:, :3], axis=0), axis=1)
    seg_r = np.linalg.norm(np.diff(poses[:, 3:], axis=0), axis=1)
    dt = np.maximum(seg_p / speed_m_s, seg_r / angular_speed_rad_s)
    dt = np.maximum(dt, 1e-6)  # keep times strictly increasing even for a degenerate path
    times = np.concatenate([[0.0], np.cumsum(dt)])
    return poses, times
