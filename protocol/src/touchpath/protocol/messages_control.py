"""Command, info and planner-job messages of the touchpath wire protocol: the executor's
command and info queryables, node heartbeats, and the planner service's jobs and events.

Part of :mod:`touchpath.protocol.messages`, which re-exports every public name here; import
from there.
"""

from __future__ import annotations

from typing import Annotated, Any, ClassVar, Literal

from pydantic import BeforeValidator, Field, NonNegativeInt, model_validator

from touchpath.protocol.messages_base import (
    DHRow,
    Float,
    Id,
    Interval,
    Message,
    NoiseSigma,
    NonNegFloat,
    PositiveFloat,
    _as_list,
    _new_msg_id,
    _Strict,
)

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
    noise_sigma: NoiseSigma | None = None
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
    noise_sigma: NoiseSigma | None = None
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
