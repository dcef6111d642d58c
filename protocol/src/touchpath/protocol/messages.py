"""Message schemas of the touchpath wire protocol (pydantic v2, strict, frozen).

Every message is a flat map: the header fields of :class:`Message` plus its own fields and a
``kind`` string naming its type. All vectors are in SI units in the ``base`` frame (see
docs/conventions.md):

* pose ``[x, y, z, rx, ry, rz]``: TCP position (m) and a rotation vector (rad) relative to the
  task's reference orientation, ``R_abs = Rot(r) @ R_ref``;
* wrench ``[fx, fy, fz, nx, ny, nz]`` (N, N·m): exerted by the environment on the held object,
  moment about the TCP;
* quaternion ``[x, y, z, w]``, scalar last, unit norm.

Python constructors accept lists, tuples or NumPy arrays for vectors and store plain lists of
floats; NaN and Inf are refused everywhere.
"""

from __future__ import annotations

import math
import time
import uuid
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    FiniteFloat,
    NonNegativeInt,
    field_validator,
    model_validator,
)

PROTOCOL_VERSION = 1
"""Version of this contract; a receiver refuses any other (no silent field guessing)."""

QUAT_NORM_TOLERANCE = 1e-6
"""Largest accepted deviation of a quaternion's norm from 1."""


def _as_list(value: object) -> object:
    # NumPy arrays and tuples become lists so planner code can pass arrays directly; the
    # element checks (finite float, length) still run after this.
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple):
        return list(value)
    return value


def _to_float(value: object) -> object:
    # NumPy scalars (np.float64 from array maths) are accepted as floats.
    if isinstance(value, np.floating):
        return float(value)
    return value


Float = Annotated[FiniteFloat, BeforeValidator(_to_float)]
"""A finite float (NaN and +-Inf refused)."""

NonNegFloat = Annotated[Float, Field(ge=0.0)]
PositiveFloat = Annotated[Float, Field(gt=0.0)]
Fraction = Annotated[Float, Field(ge=0.0, le=1.0)]

Vector = Annotated[list[Float], BeforeValidator(_as_list)]
"""A list of finite floats of any length (e.g. joint positions, rad)."""

Pose = Annotated[list[Float], BeforeValidator(_as_list), Field(min_length=6, max_length=6)]
"""``[x, y, z, rx, ry, rz]``: m and rad, base frame, rotation relative to the reference."""

Wrench = Annotated[list[Float], BeforeValidator(_as_list), Field(min_length=6, max_length=6)]
"""``[fx, fy, fz, nx, ny, nz]``: N and N·m, base frame, on the held object, about the TCP."""

Quaternion = Annotated[list[Float], BeforeValidator(_as_list), Field(min_length=4, max_length=4)]
"""``[x, y, z, w]``, scalar last, unit norm."""

Interval = Annotated[list[Float], BeforeValidator(_as_list), Field(min_length=2, max_length=2)]
DHRow = Annotated[list[Float], BeforeValidator(_as_list), Field(min_length=4, max_length=4)]

Id = Annotated[str, Field(min_length=1, max_length=256)]
"""A non-empty identifier (trajectory, run, command)."""


def _new_msg_id() -> str:
    return uuid.uuid4().hex


class _Strict(BaseModel):
    """Shared model settings: strict types, unknown fields refused, immutable."""

    model_config = ConfigDict(strict=True, extra="forbid", frozen=True)


class Message(_Strict):
    """Header carried by every message (flat, next to the message's own fields).

    In Python every header field has a default, so ``Trajectory(...)`` needs only its own
    fields; on the wire the codec requires all of them (see
    ``touchpath.protocol.codec.HEADER_FIELDS``).
    """

    KIND: ClassVar[str] = ""

    protocol_version: int = PROTOCOL_VERSION
    sender: str = Field(default="", max_length=256)
    """Name of the sending node (e.g. ``executor``, ``planner``), free text."""
    seq: NonNegativeInt = 0
    """Per-sender, per-key sequence number, counting from 0 (see
    ``touchpath.protocol.node.Sequencer``)."""
    msg_id: Id = Field(default_factory=_new_msg_id)
    """Unique id of this message (uuid4 hex by default)."""
    frame: str = Field(default="base", min_length=1, max_length=64)
    """Frame of every pose and wrench in the message; always ``base`` in version 1."""
    stamp_ns: NonNegativeInt = Field(default_factory=time.time_ns)
    """Send time, ns since the Unix epoch (sender's wall clock)."""

    @field_validator("protocol_version")
    @classmethod
    def _same_version(cls, value: int) -> int:
        if value != PROTOCOL_VERSION:
            raise ValueError(f"must be {PROTOCOL_VERSION}, got {value}")
        return value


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


class Contact(_Strict):
    """What the executor measured at the moment it declared contact (inside a Result)."""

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
    contact: Contact | None = None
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
        contact: Contact | None = None,
        distance_m: float = 0.0,
    ) -> Result:
        """The result that ends ``traj``: its trajectory id, run id and attempt, with the
        outcome and the rest validated as any Result is (raises ValidationError)."""
        return cls.model_validate(
            {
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
    """Current TCP pose, base frame (rotation relative to the current trajectory's R_ref,
    or to the identity when idle with no trajectory)."""
    wrench: Wrench
    """Current measured wrench on the held object, base frame, about the TCP."""
    trajectory_id: str | None = None
    """The trajectory being executed or homed from, else None."""
    progress: Fraction = 0.0
    """Fraction of the current trajectory's samples passed, 0..1."""


# --- commands and info -----------------------------------------------------------------------

Action = Literal["home", "stop", "reset_scene"]


class Command(Message):
    """A request to the executor's ``command`` queryable; answered by a CommandReply."""

    KIND: ClassVar[str] = "command"
    kind: Literal["command"] = "command"
    command_id: Id = Field(default_factory=_new_msg_id)
    action: Action
    scene: str | None = None
    """reset_scene only: scene name to load (None keeps the current scene)."""
    seed: int | None = None
    """reset_scene only: seed for obstacle perturbation and noise (None keeps it)."""
    noise_sigma: NonNegFloat | None = None
    """reset_scene only: wrench noise standard deviation, N and N·m (None keeps it)."""


class CommandReply(Message):
    """Answer to a Command, same command_id; ``ok`` False with a reason if refused."""

    KIND: ClassVar[str] = "command_reply"
    kind: Literal["command_reply"] = "command_reply"
    command_id: Id
    ok: bool
    reason: str = Field(default="", max_length=4096)


class WorkspaceLimits(_Strict):
    """Where the executor lets the TCP go: a reach sphere above a floor (base frame).

    A trajectory with a sample outside is rejected before motion; a planner that knows these
    limits keeps its paths inside them.
    """

    center: Annotated[list[Float], BeforeValidator(_as_list), Field(min_length=3, max_length=3)]
    """Centre of the reach sphere (the shoulder), m."""
    radius_m: PositiveFloat
    """Reach about ``center``, m."""
    z_min_m: Float
    """Lowest allowed TCP height, m."""


class ExecutorInfo(Message):
    """Static description of an executor, answered by its ``info`` queryable."""

    KIND: ClassVar[str] = "executor_info"
    kind: Literal["executor_info"] = "executor_info"
    robot: str = Field(min_length=1, max_length=256)
    dof: int = Field(ge=1, le=64)
    joint_limits: Annotated[list[Interval], BeforeValidator(_as_list)]
    """(dof, 2) ``[lo, hi]`` per joint, rad."""
    max_tcp_speed_m_s: PositiveFloat
    dh: Annotated[list[DHRow], BeforeValidator(_as_list)] = Field(default_factory=list)
    """(dof, 4) standard DH rows ``[theta_offset, d, a, alpha]`` (rad, m, m, rad), or empty."""
    features: list[str] = Field(default_factory=list)
    """Optional capabilities, e.g. ``reset_scene``, ``noise``, ``check`` (the dry-run
    ``check`` queryable)."""
    scene: str | None = None
    """Loaded scene (simulators), else None."""
    workspace: WorkspaceLimits | None = None
    """TCP limits checked before motion, if the executor publishes them."""

    @model_validator(mode="after")
    def _rows_match_dof(self) -> ExecutorInfo:
        if len(self.joint_limits) != self.dof:
            raise ValueError(
                f"joint_limits: {len(self.joint_limits)} rows, expected dof={self.dof}"
            )
        for i, (lo, hi) in enumerate(self.joint_limits):
            if lo > hi:
                raise ValueError(f"joint_limits[{i}]: lower limit {lo} above upper {hi}")
        if self.dh and len(self.dh) != self.dof:
            raise ValueError(f"dh: {len(self.dh)} rows, expected 0 or dof={self.dof}")
        return self


class Heartbeat(Message):
    """Application heartbeat of a node, published every ``period_s`` on heartbeat/<role>."""

    KIND: ClassVar[str] = "heartbeat"
    kind: Literal["heartbeat"] = "heartbeat"
    role: str = Field(min_length=1, max_length=64)
    period_s: PositiveFloat


# --- planner service jobs --------------------------------------------------------------------

Method = Literal["proposed", "baseline"]


class JobRequest(Message):
    """Ask the planner service to correct a task's path (query to planner/job)."""

    KIND: ClassVar[str] = "job_request"
    kind: Literal["job_request"] = "job_request"
    task: str = Field(min_length=1, max_length=4096)
    """Scene name or path of a task file."""
    method: Method = "proposed"
    seed: int = 0
    noise_sigma: NonNegFloat | None = None
    """Wrench noise sigma, N and N·m; None takes the task's default."""
    max_attempts: int = Field(default=20, ge=1)
    resume_run_id: str | None = None
    """Resume this stored run instead of starting a new one."""


class JobReply(Message):
    """Answer to a JobRequest."""

    KIND: ClassVar[str] = "job_reply"
    kind: Literal["job_reply"] = "job_reply"
    accepted: bool
    run_id: str | None = None
    reason: str = Field(default="", max_length=4096)


JobEventKind = Literal[
    "accepted",
    "waiting_executor",
    "attempt_started",
    "contact",
    "corrected",
    "replanned",
    "reached",
    "failed",
    "error",
    "info",
]


class JobEvent(Message):
    """Progress of a run, published on planner/events/<run_id>."""

    KIND: ClassVar[str] = "job_event"
    kind: Literal["job_event"] = "job_event"
    run_id: Id
    event: JobEventKind
    attempt: NonNegativeInt = 0
    n_contacts: NonNegativeInt = 0
    cost_before: Float | None = None
    cost_after: Float | None = None
    optimisation_s: NonNegFloat | None = None
    distance_m: NonNegFloat | None = None
    message: str = Field(default="", max_length=65536)
    summary: dict[str, Any] | None = None
    """Final run summary on ``reached``/``failed`` (free-form, msgpack-encodable)."""


MESSAGE_TYPES: tuple[type[Message], ...] = (
    Trajectory,
    Result,
    ExecutorState,
    Command,
    CommandReply,
    ExecutorInfo,
    CheckReply,
    Heartbeat,
    JobRequest,
    JobReply,
    JobEvent,
)
"""Every top-level message type, one per ``kind``."""

MESSAGE_BY_KIND: dict[str, type[Message]] = {cls.KIND: cls for cls in MESSAGE_TYPES}
