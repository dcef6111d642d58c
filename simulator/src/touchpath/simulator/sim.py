"""The simulated arm's state: one MjData, the servo inputs, the wrench sensor, scene dynamics.

:class:`ArmSim` is what the follower ticks and the executor resets. Units: rad, rad/s, m.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from touchpath.simulator.arm import DOF
from touchpath.simulator.model import TIMESTEP_S, ArmModel
from touchpath.simulator.sensing import WrenchSensor

__all__ = ["ArmSim"]


class ArmSim:
    """Physics of one :class:`ArmModel` at 1 kHz with a :class:`WrenchSensor`.

    ``ctrl[:6]`` is the joint position reference and ``ctrl[6:12]`` the joint velocity
    reference of the PD servo (see :mod:`touchpath.simulator.arm`).
    """

    def __init__(self, arm: ArmModel, noise_sigma: float = 0.0, seed: int = 0) -> None:
        self.arm = arm
        self.model = arm.model
        self.data = mujoco.MjData(arm.model)
        self.sensor = WrenchSensor(arm, noise_sigma=noise_sigma, seed=seed)
        self.dynamics: Any = arm.dynamics
        self.dt = float(self.model.opt.timestep)
        assert abs(self.dt - TIMESTEP_S) < 1e-12
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        """Simulation time, s."""
        return float(self.data.time)

    def joints(self) -> np.ndarray:
        """Arm joint positions (6,) rad."""
        return self.data.qpos[self.arm.qpos_adr].copy()

    def tcp(self) -> tuple[np.ndarray, np.ndarray]:
        """TCP position (3,) m and rotation (3, 3), base frame, as of the last kinematics."""
        site = self.arm.tcp_site
        return self.data.site_xpos[site].copy(), self.data.site_xmat[site].reshape(3, 3).copy()

    def set_joints(self, q: np.ndarray) -> None:
        """Place the arm at ``q`` (6,) rad at rest, servo holding there (a simulation reset).

        Only the arm's joints are reset; the scene keeps its state (a moved cart stays moved).
        """
        q = np.asarray(q, dtype=float)
        self.data.qpos[self.arm.qpos_adr] = q
        self.data.qvel[self.arm.dof_adr] = 0.0
        self.data.qacc_warmstart[self.arm.dof_adr] = 0.0
        self.data.ctrl[:DOF] = q
        self.data.ctrl[DOF : 2 * DOF] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def reset_scene_state(self) -> None:
        """Reset the whole MjData (scene bodies included) to the model's initial state."""
        mujoco.mj_resetData(self.model, self.data)
        if self.dynamics is not None and hasattr(self.dynamics, "reset"):
            self.dynamics.reset(self.data)  # parks the cart (touchpath.simulator.scene_dynamics)
        mujoco.mj_forward(self.model, self.data)

    def step(self, q_ref: np.ndarray, qd_ref: np.ndarray) -> None:
        """Advance one 1 ms step with servo references ``q_ref``, ``qd_ref`` (6,)."""
        self.data.ctrl[:DOF] = q_ref
        self.data.ctrl[DOF : 2 * DOF] = qd_ref
        if self.dynamics is not None:
            self.dynamics.step(self.model, self.data)
        mujoco.mj_step(self.model, self.data)

    def hold(self, ticks: int) -> None:
        """Hold the current joint positions for ``ticks`` steps (the arm stops)."""
        q = self.joints()
        zero = np.zeros(DOF)
        for _ in range(ticks):
            self.step(q, zero)
