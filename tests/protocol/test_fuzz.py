"""Hypothesis fuzzing of decode: any bytes give a message or a ProtocolError, nothing else."""

from __future__ import annotations

import contextlib
from typing import Any

import msgpack
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from touchpath.protocol import ProtocolError, decode, encode
from touchpath.protocol.examples import example_messages

EXAMPLES = {kind: msg.model_dump(mode="python") for kind, msg in example_messages().items()}

scalars = (
    st.none()
    | st.booleans()
    | st.integers(min_value=-(2**63), max_value=2**64 - 1)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=20)
    | st.binary(max_size=20)
)
values = st.recursive(
    scalars,
    lambda inner: (
        st.lists(inner, max_size=8) | st.dictionaries(st.text(max_size=10), inner, max_size=8)
    ),
    max_leaves=30,
)


@st.composite
def mutated_messages(draw: st.DrawFn) -> bytes:
    """A valid example map with one field replaced, removed or added, then packed."""
    kind = draw(st.sampled_from(sorted(EXAMPLES)))
    obj: dict[str, Any] = dict(EXAMPLES[kind])
    field = draw(st.sampled_from(sorted(obj)))
    action = draw(st.sampled_from(["replace", "remove", "add"]))
    if action == "replace":
        obj[field] = draw(values)
    elif action == "remove":
        del obj[field]
    else:
        obj[draw(st.text(max_size=10))] = draw(values)
    return bytes(msgpack.packb(obj, use_bin_type=True))


# Encoded once: example messages carry fresh ids and stamps, and a strategy whose data
# depend on them is not reproducible (hypothesis replays each example to shrink it).
ENCODED = {kind: encode(msg) for kind, msg in example_messages().items()}


@st.composite
def truncated_messages(draw: st.DrawFn) -> bytes:
    """A valid encoded message cut short or with one byte flipped."""
    data = bytearray(ENCODED[draw(st.sampled_from(sorted(ENCODED)))])
    if draw(st.booleans()):
        return bytes(data[: draw(st.integers(0, len(data) - 1))])
    i = draw(st.integers(0, len(data) - 1))
    data[i] = draw(st.integers(0, 255))
    return bytes(data)


payloads = (
    st.binary(max_size=256)
    | values.map(lambda v: bytes(msgpack.packb(v, use_bin_type=True)))
    | mutated_messages()
    | truncated_messages()
)


def _check(data: bytes) -> None:
    with contextlib.suppress(ProtocolError):
        decode(data)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(payloads)
def test_decode_raises_only_protocol_errors(data: bytes) -> None:
    """A few hundred random, structured and mutated payloads: no unexpected exception."""
    _check(data)


@pytest.mark.slow
@settings(max_examples=10_000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(payloads)
def test_decode_raises_only_protocol_errors_10k(data: bytes) -> None:
    """Ten thousand random, structured and mutated payloads: no unexpected exception."""
    _check(data)
