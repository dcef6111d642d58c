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

The schemas live in :mod:`touchpath.protocol.messages_base` (version, field types, header),
:mod:`touchpath.protocol.messages_motion` (trajectory, result, check reply, state) and
:mod:`touchpath.protocol.messages_control` (commands, info, heartbeat, planner jobs); this
module re-exports every public name of them and is the one to import from.
"""

from __future__ import annotations

from touchpath.protocol.messages_base import (
    PROTOCOL_VERSION,
    QUAT_NORM_TOLERANCE,
    DHRow,
    Float,
    Fraction,
    Id,
    Interval,
    Message,
    NonNegFloat,
    Pose,
    PositiveFloat,
    Quaternion,
    Vector,
    Wrench,
)
from touchpath.protocol.messages_control import (
    Action,
    Command,
    CommandReply,
    ExecutorInfo,
    Heartbeat,
    JobEvent,
    JobEventKind,
    JobReply,
    JobRequest,
    Method,
    WorkspaceLimits,
)
from touchpath.protocol.messages_motion import (
    CheckKind,
    CheckReply,
    ContactReport,
    ExecutorState,
    Homing,
    Mode,
    Outcome,
    Result,
    Trajectory,
)

Contact = ContactReport
"""The name bridges written before ``ContactReport`` construct (``Contact(pose=..., ...)``): the
same class, kept so they run unchanged. New code names ``ContactReport``, which does not clash
with the method's ``touchpath.method.contact.Contact``."""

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

__all__ = [
    "MESSAGE_BY_KIND",
    "MESSAGE_TYPES",
    "PROTOCOL_VERSION",
    "QUAT_NORM_TOLERANCE",
    "Action",
    "CheckKind",
    "CheckReply",
    "Command",
    "CommandReply",
    "Contact",
    "ContactReport",
    "DHRow",
    "ExecutorInfo",
    "ExecutorState",
    "Float",
    "Fraction",
    "Heartbeat",
    "Homing",
    "Id",
    "Interval",
    "JobEvent",
    "JobEventKind",
    "JobReply",
    "JobRequest",
    "Message",
    "Method",
    "Mode",
    "NonNegFloat",
    "Outcome",
    "Pose",
    "PositiveFloat",
    "Quaternion",
    "Result",
    "Trajectory",
    "Vector",
    "WorkspaceLimits",
    "Wrench",
]
