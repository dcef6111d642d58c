"""Where the simulated arm's TCP may go: the paper arm's :class:`Workspace` (a reach sphere above
a floor, the type of ``touchpath.geometry.workspace``, re-imported here).

Re-exported by :mod:`touchpath.simulator.mujoco_executor` (``Workspace``, ``DEFAULT_WORKSPACE``).
"""

from __future__ import annotations

from touchpath.geometry.workspace import Workspace

__all__ = ["DEFAULT_WORKSPACE", "Workspace"]

DEFAULT_WORKSPACE = Workspace(center=(0.0, 0.0, 0.106), radius_m=0.95, z_min_m=0.0)
"""The paper arm's: 0.95 m about its shoulder (on the base z axis at d1), above z = 0."""
