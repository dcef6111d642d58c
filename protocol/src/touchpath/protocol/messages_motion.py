"""Motion messages of the touchpath wire protocol: the trajectory the planner sends, and the
result, dry-run check reply and state snapshot the executor answers with.

Part of :mod:`touchpath.protocol.messages`, which re-exports every public name here; import
from there.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, ClassVar, Literal

from pydantic import BeforeValidator, Field, NonNegativeInt, field_validator, model_validator

from touchpath.protocol.messages_base import (
    QUAT_NORM_TOLERANCE,
    Fraction,
    Id,
    Message,
    NonNegFloat,
    Pose,
    PositiveFloat,
    Quaternion,
    Vector,
    Wrench,
    _as_list,
    _Strict,
)

# --- planner -> executor ---------------------------------------------------------------------


class Trajectory(Message):
    """A sampled TCP path for the executor to follow (planner -> executor).

    The executor needs only ``reference_quat_xyzw``, ``poses`` and ``times``; the control
    points and spline name are metadata for logs and replay.
    """

    KIND: ClassVar[str] = "trajectory"
    kind: Literal["trajectory"] = "trajectory"
    trajectory_id: Id
    run_id: Id
    attempt: int = Field(ge=1)
    """Attempt number within the run, from 1."""
    reference_quat_xyzw: Quaternion
    """Reference orientation R_ref of the task, ``[x, y, z, w]``, base frame."""
    poses: Annotated[list[Pose], BeforeValidator(_as_list), Field(min_length=2)]
    """(M, 6) sampled poses; rotation vectors relative to R_ref: R_abs = Rot(r) @ R_ref."""
    times: Vector
    """(M,) time from start of each pose, s; starts at 0, strictly increasing."""
    control_points: Annotated[list[Pose], BeforeValidator(_as_list), Field(min_length=2)]
    """(N, 6) control points the poses were sampled from (metadata)."""
    spline: str = Field(default="cubic-uniform", min_length=1, max_length=64)
    max_tcp_speed_m_s: PositiveFloat
    """Largest TCP speed the executor may command, m/s."""
    contact_force_threshold_n: PositiveFloat
    """Contact is declared when the force norm |f| exceeds this, N."""

    @field_validator("reference_quat_xyzw")
    @classmethod
    def _unit_quaternion(cls, value: list[float]) -> list[float]:
        norm = math.sqrt(sum(c * c for c in value))
        if abs(norm - 1.0) > QUAT_NORM_TOLERANCE:
            raise ValueError(f"quaternion must have unit norm, got norm {norm:.9g}")
        return value

    @model_validator(mode="after")
    def _times_match_poses(self) -> Trajectory:
        if len(self.times) != len(self.poses):
            raise ValueError(
                f"times: length {len(self.times)} must equal the number of poses {len(self.poses)}"
            )
        if self.times[0] != 0.0:
            raise ValueError(f"times[0]: must be 0, got {self.times[0]}")
        for i in range(1, len(self.times)):
            if not self.times[i] > self.times[i - 1]:
                raise ValueError(
                    f"times[{i}]: must be strictly increasing, got {self.times[i]} after "
                    f"{self.times[i - 1]}"
                )
        return self


# --- executor -> planner ---------------------------------------------------------------------


class ContactReport(_Strict):
    """What the executor measured at the moment it declared contact (the ``contact`` map inside a
    Result). Not the method's ``touchpath.method.contact.Contact``, which the planner builds from
    it; ``touchpath.protocol.messages.Contact`` is kept as an alias of this class."""

    pose: Pose
    """TCP pose at contact, base frame, rotation relative to the trajectory's R_ref."""
    wrench: Wrench
    """Contact wrench on the held object, base frame, about the TCP, N and N·m."""
    joint_positions: Vector
    """Joint positions at contact, rad."""
    progress: Fraction
    """Fraction of the trajectory's samples passed, 0..1."""
    sample_index: NonNegativeInt
    """Index of the last trajectory sample reached before the contact."""
    time_s: NonNegFloat
    """Time from the trajectory's start at contact, s."""


Outcome = Literal["reached", "contact", "rejected", "fault"]
Homing = Literal["retrace", "reset", "none"]


class Result(Message):
    """How one trajectory ended (executor -> planner); one per trajectory_id, idempotent."""

    KIND: ClassVar[str] = "result"
    kind: Literal["result"] = "result"
    trajectory_id: Id
    run_id: Id
    attempt: int = Field(ge=1)
    outcome: Outcome
    reason: str = Field(default="", max_length=4096)
    """Why it was rejected or faulted; empty for reached and contact."""
    contact: ContactReport | None = None
    """Required iff outcome is ``contact``."""
    distance_m: NonNegFloat
    """TCP distance travelled until contact or goal, m (0 if rejected)."""
    final_joint_positions: Vector
    """Joint positions when the result was sent (after homing), rad."""
    homing: Homing
    """How the arm returned to the start: retraced the path, reset (simulation), or not."""

    @classmethod
    def ending(
        cls,
        traj: Trajectory,
        outcome: str,
        *,
        final_joint_positions: Any,
        homing: str,
        reason: str = "",
        contact: ContactReport | None = None,
        distance_m: float = 0.0,
        sender: str = "",
    ) -> Result:
        """The result that ends ``traj``: its trajectory id, run id and attempt, with the
        outcome and the rest validated as any Result is (raises ValidationError). ``sender``
        names the executor (a node stamps its own name over it when it publishes)."""
        return cls.model_validate(
            {
                "sender": sender,
                "trajectory_id": traj.trajectory_id,
                "run_id": traj.run_id,
                "attempt": traj.attempt,
                "outcome": outcome,
                "reason": reason,
                "contact": contact,
                "distance_m": distance_m,
                "final_joint_positions": final_joint_positions,
                "homing": homing,
            }
        )

    @model_validator(mode="after")
    def _outcome_consistent(self) -> Result:
        if self.outcome == "contact" and self.contact is None:
            raise ValueError("contact: required when outcome is 'contact'")
        if self.outcome != "contact" and self.contact is not None:
            raise ValueError(f"contact: must be null when outcome is {self.outcome!r}")
        if self.outcome in ("rejected", "fault") and not self.reason:
            raise ValueError(f"reason: required when outcome is {self.outcome!r}")
        if self.outcome in ("reached", "contact") and self.reason:
            raise ValueError(f"reason: must be empty when outcome is {self.outcome!r}")
        return self


CheckKind = Literal["ik", "singularity", "joint_limit", "workspace", "speed", "invalid"]
"""Why a dry-run check failed: no IK solution, too near a singularity (or a branch flip), a
joint limit, the TCP workspace, a TCP or joint speed limit, or a malformed trajectory."""


class CheckReply(Message):
    """Answer of the executor's ``check`` queryable to a Trajectory: would it be accepted?

    The executor runs every validation it does before motion, without moving. ``ok`` True, or
    the first failing sample (index into ``poses``), its pose, the kind and a human reason.
    ``margins`` (optional, empty if not computed): per trajectory sample, the smallest
    singular value of the arm's geometric Jacobian there (m and rad mixed, as the executor's
    own singularity test uses it); 0 where no joint solution was found.
    """

    KIND: ClassVar[str] = "check_reply"
    kind: Literal["check_reply"] = "check_reply"
    trajectory_id: Id
    ok: bool
    sample_index: NonNegativeInt | None = None
    """First trajectory sample that fails (None when ok)."""
    pose: Pose | None = None
    """That sample's pose, as in the trajectory (None when ok)."""
    reason_kind: CheckKind | None = None
    reason: str = Field(default="", max_length=4096)
    margins: Vector = Field(default_factory=list)

    @classmethod
    def passed(cls, traj: Trajectory, margins: Any = ()) -> CheckReply:
        """The reply for a trajectory that passes every check."""
        return cls(trajectory_id=traj.trajectory_id, ok=True, margins=list(margins))

    @classmethod
    def failed(
        cls, traj: Trajectory, sample_index: int, kind: str, reason: str, margins: Any = ()
    ) -> CheckReply:
        """The reply for ``traj`` failing at ``sample_index`` (clipped to its samples)."""
        k = min(max(int(sample_index), 0), len(traj.poses) - 1)
        return cls.model_validate(
            {
                "trajectory_id": traj.trajectory_id,
                "ok": False,
                "sample_index": k,
                "pose": traj.poses[k],
                "reason_kind": kind,
                "reason": reason or kind,
                "margins": list(margins),
            }
        )

    @model_validator(mode="after")
    def _failure_complete(self) -> CheckReply:
        if self.ok and (self.sample_index is not None or self.reason_kind is not None):
            raise ValueError("sample_index, reason_kind: must be null when ok")
        if not self.ok and (self.sample_index is None or self.reason_kind is None):
            raise ValueError("sample_index, reason_kind: required when not ok")
        if not self.ok and not self.reason:
            raise ValueError("reason: required when not ok")
        return self


Mode = Literal["idle", "executing", "homing", "stopped", "fault"]


class ExecutorState(Message):
    """Executor snapshot, published about 50 Hz, latest-only (executor -> any)."""

    KIND: ClassVar[str] = "executor_state"
    kind: Literal["executor_state"] = "executor_state"
    mode: Mode
    joint_positions: Vector
    """Joint positions, rad."""
    tcp_pose: Pose
    """Current TCP pose, base frame; rotation relative to the R_ref of the trajectory named
    in ``trajectory_id``, the identity when that is None (docs/protocol.md section 5.4)."""
    wrench: Wrench
    """Current measured wrench on the held object, base frame, about the TCP."""
    trajectory_id: str | None = None
    """The trajectory executing or last executed (one that moved), or None (before the
    first, or when an executor clears it once idle)."""
    progress: Fraction = 0.0
    """Fraction of the current trajectory's samples passed, 0..1."""
