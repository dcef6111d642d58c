"""Contact sensing as an arm with joint torque sensors does it (paper 3 and 5.1).

1. External joint torques from contact only: ``tau_ext = J_c^T f_c`` summed over contacts,
   read as the contact rows of MuJoCo's constraint force mapped through the constraint
   Jacobian (``mj_mulJacTVec`` on ``efc_force`` with every non-contact row zeroed), so
   joint-limit and other constraint forces are not counted; (6,) N m, arm joints.
2. The TCP wrench: ``F = pinv(J^T) tau_ext`` with ``J = [jacp; jacr]`` (6, 6) of the ``tcp``
   site. Since ``J^T F = jacp^T f + jacr^T n``, ``F = [f, n]`` is the force in the base frame and
   the moment about the TCP. ``efc_force`` is what the environment exerts on the arm, so ``F``
   is the wrench the environment exerts on the held object (docs/conventions.md): pushing into
   a wall gives a force pointing out of the wall.
3. Optional noise: ``N(0, sigma)`` added to each of the six components, from a seeded NumPy
   Generator (paper Table 3), drawn in blocks so the 1 kHz loop stays cheap.

Contact is declared when ``|f| > threshold`` on the measured (noisy) wrench.

Timing: after ``mj_step`` the constraint forces and the kinematics held in ``MjData`` are those
of the step's start, so reading both together is consistent.
"""

from __future__ import annotations

import mujoco
import numpy as np

from touchpath.simulator.model import ArmModel

__all__ = ["WrenchSensor"]

_CONTACT_TYPES = (
    mujoco.mjtConstraint.mjCNSTR_CONTACT_FRICTIONLESS,
    mujoco.mjtConstraint.mjCNSTR_CONTACT_PYRAMIDAL,
    mujoco.mjtConstraint.mjCNSTR_CONTACT_ELLIPTIC,
)
_NOISE_BLOCK = 4096  # noise samples drawn at a time
# The noise draws from its own stream of the trial seed, independent of the scene's
# perturbation (which uses default_rng(seed) itself).
_NOISE_STREAM = 2


class WrenchSensor:
    """Joint-torque based TCP wrench of an :class:`ArmModel`, with optional seeded noise.

    ``noise_sigma`` is the standard deviation (N for forces, N m for moments) of the Gaussian
    noise on each component; ``seed`` (the trial seed) seeds its Generator.
    """

    def __init__(self, arm: ArmModel, noise_sigma: float = 0.0, seed: int = 0) -> None:
        if not noise_sigma >= 0.0:
            raise ValueError(f"noise_sigma must be >= 0, got {noise_sigma}")
        self.arm = arm
        self.model = arm.model
        self.noise_sigma = float(noise_sigma)
        self.seed = int(seed)
        self.reseed()
        nv = self.model.nv
        self._qfrc = np.zeros(nv)
        self._jacp = np.zeros((3, nv))
        self._jacr = np.zeros((3, nv))

    def external_torques(self, data: mujoco.MjData) -> np.ndarray:
        """Joint torques (6,) N m that contact forces exert on the arm joints (``J_c^T f_c``)."""
        if data.ncon == 0 or data.nefc == 0:
            return np.zeros(6)
        efc_type = data.efc_type
        mask = np.isin(efc_type, _CONTACT_TYPES)
        if not mask.any():
            return np.zeros(6)
        force = np.where(mask, data.efc_force, 0.0)  # (nefc,)
        mujoco.mj_mulJacTVec(self.model, data, self._qfrc, force)
        return self._qfrc[self.arm.dof_adr].copy()

    def tcp_jacobian(self, data: mujoco.MjData) -> np.ndarray:
        """TCP site Jacobian (6, 6), rows [linear; angular], base frame, from ``data``."""
        mujoco.mj_jacSite(self.model, data, self._jacp, self._jacr, self.arm.tcp_site)
        dofs = self.arm.dof_adr
        return np.vstack([self._jacp[:, dofs], self._jacr[:, dofs]])

    def true_wrench(self, data: mujoco.MjData) -> np.ndarray:
        """Noise-free TCP wrench (6,) ``[f; n]``, base frame, about the TCP, N and N m."""
        tau = self.external_torques(data)
        if not tau.any():
            return np.zeros(6)
        J = self.tcp_jacobian(data)
        # J^T F = tau; pinv handles a near-singular arm without blowing up the estimate.
        return np.asarray(np.linalg.pinv(J.T, rcond=1e-8) @ tau)

    def reseed(self, *keys: int) -> None:
        """Restart the noise stream at ``(seed, keys...)``, e.g. keys = (attempt,).

        Seeding per attempt makes an attempt's noise a function of the trial seed and the
        attempt alone, not of what the process ran before: a resumed run, or one re-sent to a
        restarted simulator, sees the same noise as an uninterrupted run.
        """
        self.rng = np.random.default_rng([self.seed, _NOISE_STREAM, *keys])
        self._noise = np.zeros((0, 6))  # (block, 6) drawn noise
        self._f2: list[float] = []  # (block,) |f|^2 of each noise row
        self._next = 0

    def noise(self) -> np.ndarray:
        """The next noise sample (6,) (zeros when ``noise_sigma`` is 0)."""
        if self.noise_sigma == 0.0:
            return np.zeros(6)
        return self.next_noise()[0].copy()

    def next_noise(self) -> tuple[np.ndarray, float]:
        """The next noise sample (6,) (a read-only view) and its force part's squared norm.

        For the 1 kHz loop: without contact the measured wrench is the noise alone, and its
        ``|f|^2`` is precomputed per block.
        """
        if self._next >= len(self._noise):
            self._noise = self.rng.normal(0.0, self.noise_sigma, size=(_NOISE_BLOCK, 6))
            self._noise.flags.writeable = False
            self._f2 = np.einsum("ij,ij->i", self._noise[:, :3], self._noise[:, :3]).tolist()
            self._next = 0
        i = self._next
        self._next += 1
        return self._noise[i], self._f2[i]

    def measure(self, data: mujoco.MjData) -> np.ndarray:
        """Measured TCP wrench (6,): the true wrench plus one noise sample."""
        return self.true_wrench(data) + self.noise()
