"""The branch-free exp, sine, cosine and arctangent of the compiled cost's vectorised loops
agree with NumPy / the C library over wide ranges, tails and special values."""

from __future__ import annotations

import math

import numba
import numpy as np

from touchpath.method.fastmath import SINCOS_MAX_ARG, acos_nn, atan2_nn, exp_, sincos_


@numba.njit
def _exp_all(x: np.ndarray) -> np.ndarray:
    out = np.empty_like(x)
    for i in range(x.shape[0]):
        out[i] = exp_(x[i])
    return out


@numba.njit
def _atan2_all(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    out = np.empty_like(y)
    for i in range(y.shape[0]):
        out[i] = atan2_nn(y[i], x[i])
    return out


def test_exp_is_within_1_ulp_of_numpy_over_the_normal_range() -> None:
    """Uniform over [-708, 709.7] and dense near 0 and near the -700 floor of the cost."""
    rng = np.random.default_rng(0)
    x = np.concatenate(
        [
            rng.uniform(-708.0, 709.7, 200_000),
            rng.uniform(-1.0, 1.0, 100_000),
            rng.uniform(-701.0, -699.0, 50_000),
            rng.normal(0.0, 1e-8, 10_000),
            np.arange(-1000, 1001) * (math.log(2) / 2),  # reduction boundaries
        ]
    )
    x = x[(x > -708.0) & (x < 709.7)]
    got, ref = _exp_all(x), np.exp(x)
    ulp = np.abs(got - ref) / np.spacing(ref)
    assert ulp.max() <= 1.0
    assert exp_(-700.0) == math.exp(-700.0)
    assert exp_(0.0) == 1.0 and abs(exp_(1.0) - math.e) <= np.spacing(math.e)


def test_exp_tails_underflow_and_overflow_like_numpy() -> None:
    """Subnormal results within one subnormal step, 0 below, inf above."""
    x = np.concatenate([np.linspace(-745.2, -708.0, 20_000), np.linspace(709.7, 709.78, 1000)])
    got, ref = _exp_all(x), np.exp(x)
    assert np.all(np.abs(got - ref) <= 2 * 5e-324 + 1.0 * np.spacing(ref))
    with np.errstate(over="ignore"):
        big = np.array([709.79, 710.0, 800.0, 1e300])
        assert np.all(_exp_all(big) == np.inf) and np.all(np.exp(big) == np.inf)
    assert np.all(_exp_all(np.array([-745.2, -746.0, -800.0, -1e300])) == 0.0)


def test_exp_special_values() -> None:
    assert exp_(math.inf) == math.inf
    assert exp_(-math.inf) == 0.0
    assert math.isnan(exp_(math.nan))
    assert exp_(-0.0) == 1.0


def test_branch_free_atan2_is_within_2_ulp_of_the_c_library() -> None:
    """Over y, x >= 0 spanning 16 decades of y / x (homogeneous Cephes form), ends exact."""
    rng = np.random.default_rng(1)
    y = np.abs(rng.normal(size=100_000)) * 10 ** rng.uniform(-8, 8, 100_000)
    x = np.abs(rng.normal(size=100_000))
    got, ref = _atan2_all(y, x), np.arctan2(y, x)
    assert np.max(np.abs(got - ref) / ref) <= 2 * 2.3e-16
    assert atan2_nn(0.0, 1.0) == 0.0 and atan2_nn(0.0, 0.0) == 0.0
    assert atan2_nn(1.0, 0.0) == math.pi / 2
    assert atan2_nn(1.0, 1.0) == math.pi / 4


@numba.njit
def _sincos_all(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    s, c = np.empty_like(x), np.empty_like(x)
    for i in range(x.shape[0]):
        s[i], c[i] = sincos_(x[i])
    return s, c


def test_branch_free_sincos_is_within_2_ulp_of_numpy_up_to_its_range() -> None:
    """Within 2 ulp or 2e-16 absolute of np.sin / np.cos for |x| up to SINCOS_MAX_ARG,
    dense at the quadrant boundaries k pi / 4 where the reduction switches."""
    rng = np.random.default_rng(3)
    x = np.concatenate(
        [
            rng.uniform(-10.0, 10.0, 200_000),
            rng.uniform(-SINCOS_MAX_ARG, SINCOS_MAX_ARG, 50_000),
            np.arange(-400, 401) * (math.pi / 4) + rng.normal(0.0, 1e-12, 801),
            rng.normal(0.0, 1e-6, 10_000),
        ]
    )
    s, c = _sincos_all(x)
    for got, ref in ((s, np.sin(x)), (c, np.cos(x))):
        err = np.abs(got - ref)
        assert np.all(err <= np.maximum(2.0 * np.spacing(np.abs(ref)), 2e-16))
    assert sincos_(0.0) == (0.0, 1.0)
    assert sincos_(-0.0)[1] == 1.0


@numba.njit
def _acos_all(c: np.ndarray) -> np.ndarray:
    out = np.empty_like(c)
    for i in range(c.shape[0]):
        out[i] = acos_nn(c[i])
    return out


def test_one_root_arccos_is_within_4_ulp_of_numpy() -> None:
    """acos from one square root over [-1, 1], dense next to +-1 (theta near 0 and pi) and
    at the reduction switches, with the ends exact."""
    rng = np.random.default_rng(4)
    c = np.concatenate(
        [
            rng.uniform(-1.0, 1.0, 200_000),
            1.0 - 10 ** rng.uniform(-16, -1, 20_000),
            -1.0 + 10 ** rng.uniform(-16, -1, 20_000),
            np.cos(3 * np.pi / 4) + rng.normal(0.0, 1e-9, 1000),  # theta / 2 = 3 pi / 8
            np.cos(2 * np.arctan(0.66)) + rng.normal(0.0, 1e-9, 1000),  # tan(theta / 2) = 0.66
        ]
    )
    got, ref = _acos_all(c), np.arccos(c)
    nz = ref > 0
    assert np.max(np.abs(got[nz] - ref[nz]) / ref[nz]) <= 4 * 2.3e-16
    assert acos_nn(1.0) == 0.0 and acos_nn(-1.0) == math.pi and acos_nn(0.0) == math.pi / 2
