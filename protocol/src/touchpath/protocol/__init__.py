"""touchpath wire protocol: messages, codec, key expressions and errors.

A hardware-bridge author needs only this package (zenoh, msgpack, pydantic, numpy). The
contract itself is written out in docs/protocol.md.
"""

from touchpath.protocol import keys
from touchpath.protocol.codec import HEADER_FIELDS, MAX_PAYLOAD_BYTES, decode, encode, from_map
from touchpath.protocol.errors import DecodeError, ProtocolError, ValidationError, VersionError
from touchpath.protocol.messages import (
    MESSAGE_BY_KIND,
    MESSAGE_TYPES,
    PROTOCOL_VERSION,
    CheckReply,
    Command,
    CommandReply,
    Contact,
    ContactReport,
    ExecutorInfo,
    ExecutorState,
    Heartbeat,
    JobEvent,
    JobReply,
    JobRequest,
    Message,
    Result,
    Trajectory,
    WorkspaceLimits,
)

__all__ = [
    "HEADER_FIELDS",
    "MAX_PAYLOAD_BYTES",
    "MESSAGE_BY_KIND",
    "MESSAGE_TYPES",
    "PROTOCOL_VERSION",
    "CheckReply",
    "Command",
    "CommandReply",
    "Contact",
    "ContactReport",
    "DecodeError",
    "ExecutorInfo",
    "ExecutorState",
    "Heartbeat",
    "JobEvent",
    "JobReply",
    "JobRequest",
    "Message",
    "ProtocolError",
    "Result",
    "Trajectory",
    "ValidationError",
    "VersionError",
    "WorkspaceLimits",
    "decode",
    "encode",
    "from_map",
    "keys",
]
