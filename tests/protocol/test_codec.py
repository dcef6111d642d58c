"""Codec round trips and the refusal of every kind of bad payload."""

from __future__ import annotations

import contextlib
import math
import os
from typing import Any

import msgpack
import numpy as np
import pytest

from touchpath.protocol import (
    MAX_PAYLOAD_BYTES,
    MESSAGE_TYPES,
    PROTOCOL_VERSION,
    DecodeError,
    ExecutorState,
    ProtocolError,
    Result,
    Trajectory,
    ValidationError,
    VersionError,
    decode,
    encode,
)
from touchpath.protocol.examples import example_messages, straight_trajectory

EXAMPLES = example_messages()


def _map(kind: str) -> dict[str, Any]:
    return dict(EXAMPLES[kind].model_dump(mode="python"))


def _pack(obj: object) -> bytes:
    return bytes(msgpack.packb(obj, use_bin_type=True))


def test_examples_cover_every_message_type() -> None:
    """There is one example per message type, so the round trip below covers them all."""
    assert {cls.KIND for cls in MESSAGE_TYPES} == set(EXAMPLES)


@pytest.mark.parametrize("kind", sorted(EXAMPLES))
def test_round_trip_preserves_every_field(kind: str) -> None:
    """encode then decode gives back an equal message of the same type."""
    msg = EXAMPLES[kind]
    back = decode(encode(msg))
    assert type(back) is type(msg)
    assert back == msg


@pytest.mark.parametrize("kind", sorted(EXAMPLES))
def test_decode_with_expected_type_returns_that_type(kind: str) -> None:
    """decode(data, expected=cls) returns an instance of cls."""
    msg = EXAMPLES[kind]
    assert isinstance(decode(encode(msg), type(msg)), type(msg))


def test_decode_with_other_expected_type_names_kind() -> None:
    """A Result where a Trajectory is expected is refused, naming the kind field."""
    with pytest.raises(ValidationError, match="kind"):
        decode(encode(EXAMPLES["result"]), Trajectory)


def test_numpy_arrays_are_accepted_and_stored_as_lists() -> None:
    """Constructors take NumPy arrays for poses and times and store plain floats."""
    traj = straight_trajectory()
    again = traj.model_copy()
    built = Trajectory(
        **{
            **again.model_dump(),
            "poses": np.asarray(traj.poses),
            "times": np.asarray(traj.times),
        }
    )
    assert built.poses == traj.poses
    assert isinstance(built.poses[0][0], float)


def test_wrong_version_raises_version_error_with_both_versions() -> None:
    """A message of another protocol version is refused with both version numbers."""
    obj = _map("trajectory")
    obj["protocol_version"] = PROTOCOL_VERSION + 1
    with pytest.raises(VersionError) as info:
        decode(_pack(obj))
    text = str(info.value)
    assert str(PROTOCOL_VERSION) in text and str(PROTOCOL_VERSION + 1) in text


def test_version_is_checked_before_fields() -> None:
    """A wrong version wins over invalid fields: the error is VersionError."""
    obj = _map("trajectory")
    obj["protocol_version"] = 99
    obj["poses"] = "garbage"
    with pytest.raises(VersionError):
        decode(_pack(obj))


def test_missing_version_names_field() -> None:
    """A map without protocol_version is refused naming that field."""
    obj = _map("heartbeat")
    del obj["protocol_version"]
    with pytest.raises(ValidationError, match="protocol_version"):
        decode(_pack(obj))


@pytest.mark.parametrize("field", ["sender", "seq", "msg_id", "stamp_ns", "kind", "frame"])
def test_missing_header_field_names_field(field: str) -> None:
    """Every header field is required on the wire even though Python gives defaults."""
    obj = _map("heartbeat")
    del obj[field]
    with pytest.raises(ValidationError, match=field):
        decode(_pack(obj))


@pytest.mark.parametrize(
    ("kind", "field"),
    [("trajectory", "trajectory_id"), ("trajectory", "times"), ("result", "outcome")],
)
def test_missing_body_field_names_field(kind: str, field: str) -> None:
    """A missing message field is refused with ValidationError naming it."""
    obj = _map(kind)
    del obj[field]
    with pytest.raises(ValidationError, match=field):
        decode(_pack(obj))


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_nan_or_inf_in_pose_names_field(bad: float) -> None:
    """NaN/Inf in a trajectory pose is refused naming the pose element."""
    obj = _map("trajectory")
    obj["poses"][1][4] = bad
    with pytest.raises(ValidationError, match=r"poses\[1\]\[4\]"):
        decode(_pack(obj))


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_nan_or_inf_in_wrench_names_field(bad: float) -> None:
    """NaN/Inf in a contact wrench is refused naming the wrench element."""
    obj = _map("result")
    obj["contact"]["wrench"][2] = bad
    with pytest.raises(ValidationError, match=r"contact\.wrench\[2\]"):
        decode(_pack(obj))


def test_nan_in_state_wrench_names_field() -> None:
    """NaN in the streamed state's wrench is refused naming the field."""
    obj = _map("executor_state")
    obj["wrench"][0] = math.nan
    with pytest.raises(ValidationError, match=r"wrench\[0\]"):
        decode(_pack(obj))


@pytest.mark.parametrize("length", [5, 7])
def test_wrong_pose_length_names_field(length: int) -> None:
    """A pose with 5 or 7 components is refused naming the pose."""
    obj = _map("trajectory")
    obj["poses"][0] = [0.0] * length
    with pytest.raises(ValidationError, match=r"poses\[0\]"):
        decode(_pack(obj))


def test_wrong_wrench_length_names_field() -> None:
    """A wrench with 3 components is refused naming the wrench."""
    obj = _map("result")
    obj["contact"]["wrench"] = [1.0, 2.0, 3.0]
    with pytest.raises(ValidationError, match="wrench"):
        decode(_pack(obj))


def test_times_length_must_match_poses() -> None:
    """times must have one entry per pose."""
    obj = _map("trajectory")
    obj["times"] = obj["times"][:-1]
    with pytest.raises(ValidationError, match="times"):
        decode(_pack(obj))


def test_times_must_increase_strictly() -> None:
    """times must start at 0 and increase strictly."""
    obj = _map("trajectory")
    obj["times"][2] = obj["times"][1]
    with pytest.raises(ValidationError, match=r"times\[2\]"):
        decode(_pack(obj))


def test_quaternion_must_be_unit() -> None:
    """A non-normalised reference quaternion is refused naming the field."""
    obj = _map("trajectory")
    obj["reference_quat_xyzw"] = [0.0, 0.0, 0.0, 2.0]
    with pytest.raises(ValidationError, match="reference_quat_xyzw"):
        decode(_pack(obj))


@pytest.mark.parametrize("kind", ["command", "job_request"])
@pytest.mark.parametrize("sigma", [100.5, 1e308])
def test_a_noise_sigma_above_100_is_refused_naming_the_field(kind: str, sigma: float) -> None:
    """A reset_scene or job noise sigma above 100 N is refused (at 1e308 a noisy wrench
    overflowed to inf and killed a backend); 100 itself passes."""
    obj = _map(kind)
    obj["noise_sigma"] = sigma
    with pytest.raises(ValidationError, match="noise_sigma"):
        decode(_pack(obj))
    obj["noise_sigma"] = 100.0
    assert decode(_pack(obj)).noise_sigma == 100.0  # type: ignore[attr-defined]


def test_result_contact_required_iff_outcome_contact() -> None:
    """outcome 'contact' needs a contact, any other outcome forbids one."""
    obj = _map("result")
    obj["contact"] = None
    with pytest.raises(ValidationError, match="contact"):
        decode(_pack(obj))
    obj = _map("result")
    obj["outcome"] = "reached"
    with pytest.raises(ValidationError, match="contact"):
        decode(_pack(obj))


def test_result_ending_copies_the_trajectory_ids_and_validates_like_any_result() -> None:
    """Result.ending takes trajectory id, run id and attempt from the trajectory, and keeps
    the outcome rules: a rejection without a reason is refused."""
    traj = straight_trajectory("run7-a3").model_copy(update={"attempt": 3})
    res = Result.ending(traj, "reached", final_joint_positions=[0.0] * 6, homing="none")
    assert (res.trajectory_id, res.run_id, res.attempt) == ("run7-a3", traj.run_id, 3)
    assert res.distance_m == 0.0 and res.contact is None and res.reason == ""
    assert decode(encode(res)) == res
    with pytest.raises(Exception, match="reason"):
        Result.ending(traj, "rejected", final_joint_positions=[], homing="none")


def test_rejected_result_needs_reason() -> None:
    """A rejected Result without a reason is refused naming reason."""
    with pytest.raises(Exception, match="reason"):
        Result(
            trajectory_id="t",
            run_id="r",
            attempt=1,
            outcome="rejected",
            distance_m=0.0,
            final_joint_positions=[],
            homing="none",
        )


def test_strings_are_not_coerced_to_numbers() -> None:
    """Strict mode: "1.0" is not accepted for a float field."""
    obj = _map("executor_state")
    obj["progress"] = "0.5"
    with pytest.raises(ValidationError, match="progress"):
        decode(_pack(obj))


def test_unknown_field_is_refused() -> None:
    """extra='forbid': an unknown field is refused, naming it."""
    obj = _map("heartbeat")
    obj["colour"] = "red"
    with pytest.raises(ValidationError, match="colour"):
        decode(_pack(obj))


def test_unknown_kind_lists_valid_kinds() -> None:
    """An unknown kind is refused and the message lists the valid kinds."""
    obj = _map("heartbeat")
    obj["kind"] = "teleport"
    with pytest.raises(ValidationError, match="trajectory"):
        decode(_pack(obj))


def test_oversize_payload_is_refused_before_parsing() -> None:
    """A payload over MAX_PAYLOAD_BYTES is a DecodeError mentioning the limit."""
    with pytest.raises(DecodeError, match=str(MAX_PAYLOAD_BYTES)):
        decode(b"\x00" * (MAX_PAYLOAD_BYTES + 1))


def test_oversize_message_is_refused_on_encode() -> None:
    """encode refuses a message the receiver would drop as oversize."""
    n = MAX_PAYLOAD_BYTES // 8  # 9 bytes per msgpack float64
    state = ExecutorState(
        mode="idle",
        joint_positions=[0.123456789] * n,
        tcp_pose=[0.0] * 6,
        wrench=[0.0] * 6,
    )
    with pytest.raises(DecodeError, match="limit"):
        encode(state)


def test_random_bytes_raise_decode_error() -> None:
    """Random bytes are a ProtocolError (DecodeError when not even a map)."""
    rng = np.random.default_rng(0)
    for _ in range(200):
        data = rng.bytes(int(rng.integers(1, 64)))
        with pytest.raises(ProtocolError):
            decode(data)
    with pytest.raises(DecodeError):
        decode(os.urandom(0))


@pytest.mark.parametrize("obj", [[1, 2, 3], 42, "trajectory", None, b"bytes"])
def test_non_map_top_level_is_decode_error(obj: object) -> None:
    """A msgpack value that is not a map is refused as DecodeError."""
    with pytest.raises(DecodeError, match="map"):
        decode(_pack(obj))


def test_invalid_utf8_is_decode_error() -> None:
    """A msgpack string with invalid UTF-8 is a DecodeError, not a UnicodeDecodeError."""
    with pytest.raises(DecodeError):
        decode(b"\x81\xa1\xff\x01")


def test_deeply_nested_payload_is_a_protocol_error() -> None:
    """Arrays nested 100,000 deep (a stack-overflow attempt) are refused cleanly."""
    with pytest.raises(DecodeError):
        decode(b"\x91" * 100_000 + b"\x00")
    obj = _map("job_event")
    obj["summary"] = {"deep": 0}
    # msgpack's packer refuses such depth, so splice the nesting into the encoded bytes.
    data = _pack(obj).replace(b"\xa4deep\x00", b"\xa4deep" + b"\x91" * 5000 + b"\x00")
    with contextlib.suppress(ProtocolError):
        decode(data)
