"""Objective L of (7) and its terms G1..G4, equation by equation (paper 4.4).

The functions here transcribe the equations directly, one contact at a time and vectorised
over evaluation poses only, with SciPy's ``Rotation`` for the rotation maths. They are the
specification and the reference, and import nothing of the fast objectives: the NumPy kernel
:mod:`touchpath.method.cost_kernel` (held to these functions at 1e-9 by a test) and the compiled
:mod:`touchpath.method.cost_jit` (held to the kernel at 1e-12) follow them, and
:func:`touchpath.method.correction.build_method_cost` builds the one an optimiser runs.

Reconstructions (docs/method.md section 2, ours, not the paper's text): g1^p (the lost (11)-(15)),
h^v (lost), h^psi (17) with its b_psi, and h^p (18) with its sign turned so that it is large
near the contact, as the paper describes it.

Frames: every pose, position and wrench is in ``base``; rotation vectors are relative to the
task's reference orientation and the relative rotation from r^c to r^q is
``Rot(r^q) Rot(r^c)^T``, so its axis is a base-frame axis comparable with the moment n^c.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from touchpath.method.contact import Contact
from touchpath.method.params import MethodParams

Array = NDArray[np.float64]

__all__ = [
    "AXIS_UNDEFINED_BELOW_RAD",
    "G1",
    "G2",
    "G3",
    "G4",
    "WRENCH_EPS",
    "G1_at_poses",
    "bump",
    "control_point_distances",
    "g1",
    "g1_orientation",
    "g1_position",
    "h_p",
    "h_psi",
    "h_v",
    "objective",
    "plateau_bump",
    "preferred_axis",
    "reference_cost",
    "reference_terms",
    "relative_rotation",
    "weight_matrix",
    "z_o",
]


#: Below this force (N) or moment (N·m) a contact gives no position (orientation) term.
WRENCH_EPS = 1e-9
#: Below this relative angle psi (rad) the rotation axis is undefined; theta is taken as pi.
AXIS_UNDEFINED_BELOW_RAD = 1e-6


# --- G1: contact cost ------------------------------------------------------------------


def bump(t: Array) -> Array:
    """C-infinity bump b(t) = exp(1 - 1/(1 - t^2)) for |t| < 1, else 0; b(0) = 1.

    Part of our reconstruction of the lost (11)-(15) (docs/method.md section 2).
    """
    t = np.asarray(t, dtype=float)
    out = np.zeros_like(t)
    inside = np.abs(t) < 1.0
    out[inside] = np.exp(1.0 - 1.0 / (1.0 - t[inside] ** 2))
    return out


def plateau_bump(s: Array, beta_p: float, gamma_p: float) -> Array:
    """Plateau bump P(s) along the force: 1 on [-beta_p, 0], falling to 0 over gamma_p on
    either side (s in m, offset along f_hat from the contact; the obstacle is at s < 0).

    Reconstruction of the lost (11)-(15), ours (docs/method.md section 2).
    """
    s = np.asarray(s, dtype=float)
    t = np.where(s > 0, s / gamma_p, np.where(s < -beta_p, (-beta_p - s) / gamma_p, 0.0))
    return bump(t)


def g1_position(p_q: Array, contact: Contact, params: MethodParams) -> Array:
    """Position cost g1^p(p^q, c) = P(s) exp(-rho^2 / sigma_p^2), (M,) for p_q (M, 3) in m.

    s = (p^q - p^c) . f_hat is the offset along the force, rho the distance across it.
    Reconstruction of the lost equations (11)-(15), ours (docs/method.md section 2). Zero if the
    contact's force is ~0 (no direction to avoid).
    """
    p_q = np.atleast_2d(np.asarray(p_q, dtype=float))
    f = contact.force
    fn = float(np.linalg.norm(f))
    if fn < WRENCH_EPS:
        return np.zeros(p_q.shape[0])
    f_hat = f / fn
    d = p_q - contact.position  # (M, 3)
    s = d @ f_hat  # (M,)
    rho2 = np.sum((d - s[:, None] * f_hat) ** 2, axis=1)
    gauss: Array = np.exp(-rho2 / params.sigma_p**2)
    out: Array = plateau_bump(s, params.beta_p, params.gamma_p) * gauss
    return out


def preferred_axis(n_c: Array) -> Array:
    """Preferred rotation axis v^c = n^c / |n^c| (16), base frame, (3,)."""
    n_c = np.asarray(n_c, dtype=float)
    out: Array = n_c / np.linalg.norm(n_c)
    return out


def relative_rotation(r_q: Array, r_c: Array) -> tuple[Array, Array]:
    """Axis v^q (M, 3) and angle psi (M,) in [0, pi] of Rot(r^q) Rot(r^c)^T.

    r_q (M, 3), r_c (3,): rotation vectors (rad) relative to R_ref. The axis is in the base
    frame; where psi < AXIS_UNDEFINED_BELOW_RAD it is returned as zeros.
    """
    r_q = np.atleast_2d(np.array(r_q, dtype=float))  # a copy: SciPy rejects read-only input
    rel = Rotation.from_rotvec(r_q) * Rotation.from_rotvec(np.array(r_c, dtype=float)).inv()
    rv = np.atleast_2d(rel.as_rotvec())
    psi = np.linalg.norm(rv, axis=1)
    axis = np.zeros_like(rv)
    ok = psi >= AXIS_UNDEFINED_BELOW_RAD
    axis[ok] = rv[ok] / psi[ok, None]
    return axis, psi


def h_v(theta: Array, a_v: float, b_v: float) -> Array:
    """Axis cost h^v = 1 / (1 + exp(-a_v (theta - b_v))), theta the angle (rad) between the
    rotation axis v^q and the moment axis v^c: low when turning about the moment.

    The paper's formula is lost; this logistic is our reconstruction (docs/method.md section 2).
    """
    out: Array = 1.0 / (1.0 + np.exp(-a_v * (np.asarray(theta, dtype=float) - b_v)))
    return out


def h_psi(psi: Array, a_psi: float, b_psi: float) -> Array:
    """Angle cost h^psi = 1 / (1 + exp(a_psi (psi - b_psi))) of (17), psi in rad.

    (17) as printed lacks b_psi although Table 1 lists it; the b_psi is our correction.
    """
    out: Array = 1.0 / (1.0 + np.exp(a_psi * (np.asarray(psi, dtype=float) - b_psi)))
    return out


def z_o(p_q: Array, p_c: Array) -> Array:
    """Distance z_o = |p^q - p^c| of (19), m, (M,)."""
    p_q = np.atleast_2d(np.asarray(p_q, dtype=float))
    out: Array = np.linalg.norm(p_q - np.asarray(p_c, dtype=float), axis=1)
    return out


def h_p(z: Array, a_p: float, b_p: float) -> Array:
    """Proximity cost h^p = 1 / (1 + exp(a_p (z_o - b_p))) of (18), z_o in m.

    (18) as printed has the opposite sign and grows with distance, against its own
    description; the sign here is our correction (docs/method.md section 2).
    """
    out: Array = 1.0 / (1.0 + np.exp(a_p * (np.asarray(z, dtype=float) - b_p)))
    return out


def g1_orientation(x_q: Array, contact: Contact, params: MethodParams) -> Array:
    """Orientation cost g1^r = h^p (h^v + h^psi) of (20), (M,) for poses x_q (M, 6).

    Zero if the contact's moment is ~0 (no preferred axis (16)).
    """
    x_q = np.atleast_2d(np.asarray(x_q, dtype=float))
    if np.linalg.norm(contact.moment) < WRENCH_EPS:
        return np.zeros(x_q.shape[0])
    v_c = preferred_axis(contact.moment)
    axis, psi = relative_rotation(x_q[:, 3:], contact.rotvec)
    theta = np.arccos(np.clip(axis @ v_c, -1.0, 1.0))
    theta = np.where(psi < AXIS_UNDEFINED_BELOW_RAD, np.pi, theta)
    hp = h_p(z_o(x_q[:, :3], contact.position), params.a_p, params.b_p)
    out: Array = hp * (h_v(theta, params.a_v, params.b_v) + h_psi(psi, params.a_psi, params.b_psi))
    return out


def g1(x_q: Array, contact: Contact, params: MethodParams) -> Array:
    """Contact cost g1 = w1^p g1^p + w1^o g1^r of (10), (M,) for poses x_q (M, 6)."""
    x_q = np.atleast_2d(np.asarray(x_q, dtype=float))
    out: Array = params.w1_p * g1_position(x_q[:, :3], contact, params)
    if params.w1_o != 0.0:
        out = out + params.w1_o * g1_orientation(x_q, contact, params)
    return out


def G1_at_poses(x_q: Array, contacts: Sequence[Contact], params: MethodParams) -> Array:  # noqa: N802 (the paper's names)
    """Point-wise cost G1^q = max_i g1(x^q, c_i) of (9), (M,); zeros with no contacts."""
    x_q = np.atleast_2d(np.asarray(x_q, dtype=float))
    best = np.zeros(x_q.shape[0])
    for c in contacts:  # a plain loop on purpose: this is the reference
        best = np.maximum(best, g1(x_q, c, params))
    return best


def G1(x_q: Array, contacts: Sequence[Contact], params: MethodParams) -> float:  # noqa: N802 (the paper's names)
    """Contact cost G1 = sum_k G1^q(x_k^q) of (8) over the evaluation poses x_q (N_q, 6)."""
    return float(np.sum(G1_at_poses(x_q, contacts, params)))


# --- G2..G4: path shape -----------------------------------------------------------------


def weight_matrix(w_p: float, w_o: float) -> Array:
    """W = diag(w_p, w_p, w_p, w_o, w_o, w_o) of (21), (6, 6)."""
    return np.diag([w_p, w_p, w_p, w_o, w_o, w_o]).astype(float)


def G2(X: Array, X_init: Array, W: Array) -> float:  # noqa: N802 (the paper's names)
    """Deviation from the taught via points, sum_{i=2}^{N-1} (x_i - x_i^init)^T W (.) of (22)."""
    d = (np.asarray(X, dtype=float) - np.asarray(X_init, dtype=float))[1:-1]
    return float(np.einsum("ij,jk,ik->", d, W, d))


def G3(x_q: Array, W: Array) -> float:  # noqa: N802 (the paper's names)
    """Sum of W-weighted squared increments between consecutive evaluation poses (23)."""
    d = np.diff(np.asarray(x_q, dtype=float), axis=0)
    return float(np.einsum("ij,jk,ik->", d, W, d))


def control_point_distances(X: Array, W: Array) -> Array:
    """d_{i(i+1)} = (x_{i+1} - x_i)^T W (x_{i+1} - x_i) of (25), (N-1,)."""
    d = np.diff(np.asarray(X, dtype=float), axis=0)
    out: Array = np.einsum("ij,jk,ik->i", d, W, d)
    return out


def G4(X: Array, W: Array) -> float:  # noqa: N802 (the paper's names)
    """Spacing non-uniformity sum_i |d_{i(i+1)} - d_ave| of (24), d_ave the mean of (26)."""
    d = control_point_distances(X, W)
    d_ave = float(np.mean(d))  # (26)
    return float(np.sum(np.abs(d - d_ave)))


def objective(g: Sequence[float], alpha: Sequence[float]) -> float:
    """L = alpha_1 G1 + alpha_2 G2 + alpha_3 G3 + alpha_4 G4 of (7)."""
    return float(sum(a * gi for a, gi in zip(alpha, g, strict=True)))


# --- the reference objective --------------------------------------------------------------


def reference_terms(
    X: Array,
    X_init: Array,
    contacts: Sequence[Contact],
    params: MethodParams,
    g1_total: Callable[[Array], float] | None = None,
) -> tuple[float, float, float, float]:
    """(G1, G2, G3, G4) for control points X (N, 6), straight from the equations.

    A fresh SciPy ``CubicSpline`` (not-a-knot, as :mod:`touchpath.method.spline`) is built on every
    call. ``g1_total`` replaces (8) when given (the baseline passes its joint-space G1).
    """
    X = np.asarray(X, dtype=float)
    u = np.linspace(0.0, 1.0, X.shape[0])
    x_q = CubicSpline(u, X, axis=0)(np.linspace(0.0, 1.0, params.n_q))
    W = weight_matrix(params.w_p, params.w_o)
    g_1 = G1(x_q, contacts, params) if g1_total is None else g1_total(x_q)
    return g_1, G2(X, X_init, W), G3(x_q, W), G4(X, W)


def reference_cost(
    X: Array, X_init: Array, contacts: Sequence[Contact], params: MethodParams
) -> float:
    """L(X, C) of (7) by direct transcription; slow, for tests and the benchmark."""
    return objective(reference_terms(X, X_init, contacts, params), params.alpha)
