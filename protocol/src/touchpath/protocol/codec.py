"""msgpack codec: ``encode(msg) -> bytes`` and ``decode(bytes) -> Message``.

Decoding runs in a fixed order so a receiver can tell its peer exactly what went wrong: size limit,
msgpack parse, top-level map, protocol version, header presence, kind, then field validation. Every
failure is a :class:`~touchpath.protocol.errors.ProtocolError`; nothing else escapes
``decode`` whatever the bytes.
"""

from __future__ import annotations

from typing import Any, TypeVar, overload

import msgpack
import pydantic

from touchpath.protocol.errors import DecodeError, ProtocolError, ValidationError, VersionError
from touchpath.protocol.messages import MESSAGE_BY_KIND, PROTOCOL_VERSION, Message

MAX_PAYLOAD_BYTES = 4 * 1024 * 1024
"""Largest payload accepted (4 MiB), checked before parsing so a huge blob costs nothing.
A 10,000-sample trajectory is about 0.6 MB."""

HEADER_FIELDS = ("protocol_version", "sender", "seq", "msg_id", "frame", "stamp_ns", "kind")
"""Fields every message must carry on the wire (in Python they have defaults)."""

M = TypeVar("M", bound=Message)


def encode(msg: Message) -> bytes:
    """Serialise a message to msgpack bytes (a map of its fields, ``kind`` included).

    Raises :class:`DecodeError` if the result would exceed :data:`MAX_PAYLOAD_BYTES`, so a
    sender learns of the limit before the receiver drops the message.
    """
    data = msgpack.packb(msg.model_dump(mode="python"), use_bin_type=True)
    if len(data) > MAX_PAYLOAD_BYTES:
        raise DecodeError(
            f"{type(msg).__name__} encodes to {len(data)} bytes, over the "
            f"{MAX_PAYLOAD_BYTES}-byte limit"
        )
    return bytes(data)


@overload
def decode(data: bytes | bytearray | memoryview, expected: type[M]) -> M: ...
@overload
def decode(data: bytes | bytearray | memoryview, expected: None = None) -> Message: ...


def decode(data: bytes | bytearray | memoryview, expected: type[M] | None = None) -> Message:
    """Parse and validate one message.

    ``expected`` (a message class) additionally requires that ``kind``; without it the class is
    chosen by ``kind``. Raises DecodeError (not a message), VersionError (other version) or
    ValidationError (bad or missing field; the text names the field).
    """
    try:
        return _decode(data, expected)
    except ProtocolError:
        raise
    except Exception as exc:  # backstop: decode must never raise anything else
        raise DecodeError(f"undecodable payload ({type(exc).__name__}: {exc})") from exc


def _decode(data: bytes | bytearray | memoryview, expected: type[M] | None) -> Message:
    if not isinstance(data, bytes | bytearray | memoryview):
        raise DecodeError(f"payload must be bytes, got {type(data).__name__}")
    size = len(data)
    if size > MAX_PAYLOAD_BYTES:
        raise DecodeError(f"payload of {size} bytes is over the {MAX_PAYLOAD_BYTES}-byte limit")
    if size == 0:
        raise DecodeError("empty payload")
    try:
        # unpackb bounds every string/array/map length by the buffer size, so the size
        # check above also bounds memory.
        obj = msgpack.unpackb(data, raw=False, strict_map_key=True)
    except Exception as exc:  # msgpack raises several unrelated types for junk
        raise DecodeError(f"not a msgpack message ({type(exc).__name__}: {exc})") from exc
    if not isinstance(obj, dict):
        raise DecodeError(f"message must be a msgpack map, got {type(obj).__name__}")
    return from_map(obj, expected)


def from_map(obj: dict[str, Any], expected: type[M] | None = None) -> Message:
    """Validate an already parsed map (e.g. from JSON) as a message; same checks as decode."""
    if "protocol_version" not in obj:
        raise ValidationError("protocol_version: missing header field")
    version = obj["protocol_version"]
    if type(version) is not int or version != PROTOCOL_VERSION:
        raise VersionError(version, PROTOCOL_VERSION)
    missing = [name for name in HEADER_FIELDS if name not in obj]
    if missing:
        raise ValidationError(f"{missing[0]}: missing header field (missing: {missing})")
    kind = obj["kind"]
    cls = MESSAGE_BY_KIND.get(kind) if isinstance(kind, str) else None
    if cls is None:
        raise ValidationError(
            f"kind: unknown message kind {kind!r}; valid kinds: {sorted(MESSAGE_BY_KIND)}"
        )
    if expected is not None and cls is not expected:
        raise ValidationError(f"kind: expected {expected.KIND!r}, got {kind!r}")
    try:
        return cls.model_validate(obj)
    except pydantic.ValidationError as exc:
        raise ValidationError(describe(exc, cls.__name__)) from None


def describe(exc: pydantic.ValidationError, model: str) -> str:
    """One line per pydantic error, each starting with the field path (``poses[3][1]``)."""
    lines = []
    for err in exc.errors(include_url=False)[:8]:
        path = _path(err.get("loc", ()))
        msg = str(err.get("msg", "invalid"))
        # Model-level checks already start their message with the field name.
        msg = msg.removeprefix("Value error, ")
        lines.append(f"{model}.{path}: {msg}" if path else f"{model}.{msg}")
    extra = exc.error_count() - len(lines)
    if extra > 0:
        lines.append(f"... and {extra} more")
    return "; ".join(lines)


def _path(loc: tuple[int | str, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out
