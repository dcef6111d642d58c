"""The Results and ContactReport the MuJoCo executor reports for trajectories that do not move or
that end in contact.

Split from :mod:`touchpath.simulator.mujoco_executor` (whose :class:`MujocoExecutor` calls these).
"""

from __future__ import annotations

import numpy as np

from touchpath.protocol.messages import ContactReport, Result, Trajectory
from touchpath.simulator.follow import TrackOutcome
from touchpath.simulator.pose import relative_rotvec


def rejected(traj: Trajectory, reason: str, q: np.ndarray) -> Result:
    """``traj`` rejected before motion for ``reason``; the arm is at joints ``q``."""
    return Result.ending(
        traj,
        "rejected",
        reason=reason,
        final_joint_positions=q.tolist(),
        homing="none",
        sender="mujoco",
    )


def stopped_in_planning(traj: Trajectory, q: np.ndarray) -> Result:
    """``traj`` stopped on request while it was being checked (nothing moved): a fault."""
    return Result.ending(
        traj,
        "fault",
        reason="stopped on request during planning (nothing moved)",
        final_joint_positions=q.tolist(),
        homing="none",
        sender="mujoco",
    )


def contact_at(
    out: TrackOutcome, t_path: float, times: np.ndarray, R_ref: np.ndarray
) -> ContactReport:
    """The contact a follow ended in, at trajectory time ``t_path`` s of a trajectory sampled
    at ``times`` (M,) s; the pose's rotation is relative to ``R_ref``."""
    sample = int(np.searchsorted(times, t_path, side="right") - 1)
    return ContactReport(
        pose=np.concatenate([out.position, relative_rotvec(out.rotation, R_ref)]).tolist(),
        wrench=out.wrench.tolist(),
        joint_positions=out.q.tolist(),
        progress=min(1.0, max(0.0, sample / (len(times) - 1))),
        sample_index=max(0, sample),
        time_s=t_path,
    )
