"""The baseline of paper 5.2: contacts as mere proof of an obstacle, in joint space.

g1 of (9) is replaced by the Gaussian (29) in joint angles, width sigma_hat (0.1 rad in the
paper); G2..G4 stay as they are. The joint angles of the evaluation poses come from the same
IK the executor uses, passed in as ``ik(poses (M, 6)) -> joints (M, n)``; the planner core
never imports a robot model.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from touchpath.method.contact import Contact
from touchpath.method.cost_kernel import CostFunction, build_cost
from touchpath.method.errors import IKError, PlannerError
from touchpath.method.params import MethodParams

Array = NDArray[np.float64]
IK = Callable[[Array], Array]

__all__ = ["IK", "JointSpaceG1", "build_baseline_cost", "g1_hat"]


def g1_hat(theta_q: Array, theta_i: Array, sigma_hat: float) -> Array:
    """Joint-space contact cost exp(-|theta^q - theta_i|^2 / sigma_hat^2) of (29), (M,).

    theta_q (M, n) and theta_i (n,) in rad.
    """
    d = np.asarray(theta_q, dtype=float) - np.asarray(theta_i, dtype=float)
    out: Array = np.exp(-np.einsum("ij,ij->i", d, d) / sigma_hat**2)
    return out


class JointSpaceG1:
    """G1 of (8) with (29) in place of g1 in (9): sum_k max_i g1_hat(theta_k^q, theta_i).

    Poses the IK cannot reach cost ``unreachable_cost`` each (larger than any reachable
    pose's G1^q <= 1), so the optimiser steers away from them instead of failing.
    """

    def __init__(
        self,
        contacts: Sequence[Contact],
        sigma_hat: float,
        ik: IK,
        unreachable_cost: float = 10.0,
    ) -> None:
        self.ik = ik
        self.inv_s2 = 1.0 / sigma_hat**2
        self.unreachable_cost = unreachable_cost
        thetas = []
        for c in contacts:
            if c.joint_positions is not None:
                thetas.append(np.asarray(c.joint_positions, dtype=float))
            else:
                thetas.append(np.asarray(ik(c.pose[None, :]), dtype=float)[0])
        if thetas and not np.all(np.isfinite(np.array(thetas))):
            raise PlannerError("baseline: a contact pose has no IK solution")
        self.thetas = np.array(thetas) if thetas else np.zeros((0, 0))  # (K, n)

    def __call__(self, x_q: Array) -> float:
        """G1 of the evaluation poses x_q (N_q, 6)."""
        try:
            th = np.asarray(self.ik(x_q), dtype=float)  # (N_q, n)
        except IKError:
            return self.unreachable_cost * x_q.shape[0]
        bad = ~np.all(np.isfinite(th), axis=1)
        if self.thetas.shape[0] == 0:
            return float(self.unreachable_cost * bad.sum())
        th = np.where(bad[:, None], 0.0, th)
        d = th[:, None, :] - self.thetas[None, :, :]  # (N_q, K, n)
        g = np.exp(-np.einsum("qkn,qkn->qk", d, d) * self.inv_s2)
        best = g.max(axis=1)
        return float(np.where(bad, self.unreachable_cost, best).sum())


def build_baseline_cost(
    X_init: Array, contacts: Sequence[Contact], params: MethodParams, ik: IK
) -> CostFunction:
    """L of (7) with the baseline's G1 (29); same free variables as :func:`build_cost`."""
    g1 = JointSpaceG1(contacts, params.sigma_hat, ik)
    return build_cost(X_init, contacts, params, g1_override=g1)
