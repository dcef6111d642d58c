"""The planner's one exception root."""

from __future__ import annotations

__all__ = ["IKError", "PlannerError"]


class PlannerError(ValueError):
    """Invalid input to the planner core (bad shapes, parameters, unknown names)."""


class IKError(PlannerError):
    """Inverse kinematics did not converge to the requested pose within tolerance."""
