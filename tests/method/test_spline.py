"""Path model: basis, boundary conditions, length, execution sampling."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from touchpath.method.errors import PlannerError
from touchpath.method.spline import (
    basis,
    evaluate,
    path_length,
    sample_for_execution,
    tangent_at_knots,
)


def _random_path(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(n, 6))


@pytest.mark.parametrize("n", [2, 3, 4, 6, 8])
def test_basis_reproduces_scipy_not_a_knot_spline(n: int) -> None:
    """B @ X equals SciPy's default (not-a-knot) cubic spline on uniform knots, for every N."""
    X = _random_path(n)
    u = np.linspace(0, 1, 101)
    ref = CubicSpline(np.linspace(0, 1, n), X, axis=0)(u)
    np.testing.assert_allclose(basis(n, 101) @ X, ref, atol=1e-12)
    np.testing.assert_allclose(evaluate(X, 101)[[0, -1]], X[[0, -1]], atol=1e-12)


def test_basis_is_cached_and_read_only() -> None:
    """The basis for one (N, N_q) is computed once and cannot be modified by a caller."""
    assert basis(5, 101) is basis(5, 101)
    with pytest.raises(ValueError):
        basis(5, 101)[0, 0] = 1.0


def test_two_and_three_points_give_line_and_parabola() -> None:
    """N = 2 gives the straight segment, N = 3 the single parabola through the points."""
    X2 = np.array([[0.0] * 6, [1.0] * 6])
    np.testing.assert_allclose(evaluate(X2, 5)[:, 0], np.linspace(0, 1, 5), atol=1e-12)
    X3 = np.zeros((3, 6))
    X3[1, 2] = 1.0
    u = np.linspace(0, 1, 11)
    np.testing.assert_allclose(evaluate(X3, 11)[:, 2], 1 - (2 * u - 1) ** 2, atol=1e-12)


def test_path_length_of_straight_line_and_tangent() -> None:
    """A straight path's length is its end-to-end distance; the tangent points along it."""
    X = np.zeros((4, 6))
    X[:, 0] = np.linspace(0, 0.6, 4)
    X[:, 1] = np.linspace(0, 0.8, 4)
    assert path_length(X) == pytest.approx(1.0, abs=1e-9)
    t = tangent_at_knots(X)
    np.testing.assert_allclose(t / np.linalg.norm(t, axis=1)[:, None], [[0.6, 0.8, 0]] * 4)


def test_sample_for_execution_bounds_steps_and_times_at_constant_speed() -> None:
    """Samples are at most step_m apart in position and step_rad in rotation; times follow
    the position path at the given speed (rotation not binding) and increase strictly."""
    X = np.zeros((3, 6))
    X[:, 0] = [0.0, 0.3, 0.6]
    X[1, 2] = 0.1
    X[1, 5] = 0.8
    poses, times = sample_for_execution(
        X, step_m=0.005, speed_m_s=0.2, step_rad=0.02, angular_speed_rad_s=10.0
    )
    dp = np.linalg.norm(np.diff(poses[:, :3], axis=0), axis=1)
    dr = np.linalg.norm(np.diff(poses[:, 3:], axis=0), axis=1)
    assert dp.max() <= 0.005 * 1.01 and dr.max() <= 0.02 * 1.01
    assert dp.max() > 0.004  # not needlessly dense
    np.testing.assert_allclose(poses[[0, -1]], X[[0, -1]], atol=1e-12)
    assert np.all(np.diff(times) > 0) and times[0] == 0.0
    assert times[-1] == pytest.approx(path_length(X) / 0.2, rel=2e-3)


def test_pure_rotation_is_timed_by_angular_speed() -> None:
    """A path that only turns still takes time (turn angle / angular speed)."""
    X = np.zeros((3, 6))
    X[:, 5] = [0.0, 0.5, 1.0]
    _, times = sample_for_execution(X, 0.005, 0.1, angular_speed_rad_s=0.5)
    assert times[-1] == pytest.approx(2.0, rel=1e-3)


def test_bad_sampling_arguments_are_rejected() -> None:
    """Non-positive steps or speeds raise PlannerError."""
    with pytest.raises(PlannerError):
        sample_for_execution(np.zeros((3, 6)), step_m=0.0, speed_m_s=0.1)
