"""Base of the touchpath message schemas: the protocol version, the field types and the
:class:`Message` header every message carries.

Part of :mod:`touchpath.protocol.messages`, which re-exports every public name here; import
from there.
"""

from __future__ import annotations

import time
import uuid
from typing import Annotated, ClassVar

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    FiniteFloat,
    NonNegativeInt,
    field_validator,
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
MAX_NOISE_SIGMA = 100.0
"""The largest wrench noise sigma a message may ask for, N and N·m: far above any sensor's,
and small enough that a noisy wrench stays finite (a sigma near 1e308 overflowed to inf)."""
NoiseSigma = Annotated[Float, Field(ge=0.0, le=MAX_NOISE_SIGMA)]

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
    ``touchpath.protocol.node_loop.Sequencer``)."""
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
