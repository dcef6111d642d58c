"""The protocol's exceptions: one root, one subclass per way a payload can be refused."""

from __future__ import annotations


class ProtocolError(Exception):
    """Root of every error the protocol raises; catch this to refuse any bad payload."""


class DecodeError(ProtocolError):
    """The bytes are not a message at all: oversize, not msgpack, or not a map."""


class ValidationError(ProtocolError):
    """The map is a message of a known shape, but a field is missing or invalid.

    The message names the field (``Trajectory.poses[3][1]: ...``) so a log line is enough
    to find the culprit on the sending side.
    """


class VersionError(ProtocolError):
    """The sender speaks another protocol version; the message says both versions."""

    def __init__(self, received: object, expected: int) -> None:
        super().__init__(
            f"protocol_version {received!r} received, this side speaks protocol_version {expected}"
        )
        self.received = received
        self.expected = expected
