"""Inbox callbacks (decode, enqueue, drop junk without raising) and the Sequencer."""

from __future__ import annotations

import logging
import threading
from dataclasses import dataclass

import pytest

from touchpath.protocol import Heartbeat, Trajectory, encode
from touchpath.protocol.node_loop import Inbox, Sequencer


@dataclass
class _Payload:
    data: bytes

    def to_bytes(self) -> bytes:
        return self.data


@dataclass
class _Sample:
    """The two attributes of zenoh.Sample the callback reads."""

    payload: _Payload
    key_expr: str = "touchpath/test/x"


def test_subscriber_callback_enqueues_decoded_messages() -> None:
    """A valid payload becomes an Event carrying the decoded message."""
    inbox = Inbox()
    inbox.subscriber("hb")(_Sample(_Payload(encode(Heartbeat(role="r", period_s=0.1)))))  # type: ignore[arg-type]
    event = inbox.get(timeout=1.0)
    assert event is not None and isinstance(event.msg, Heartbeat) and event.source == "hb"


@pytest.mark.parametrize("data", [b"", b"\xc1", encode(Heartbeat(role="r", period_s=0.1))])
def test_subscriber_callback_drops_junk_and_wrong_kind_with_a_log(
    data: bytes, caplog: pytest.LogCaptureFixture
) -> None:
    """Junk, or a valid message of the wrong kind, is logged with its reason and dropped."""
    inbox = Inbox()
    with caplog.at_level(logging.WARNING):
        inbox.subscriber("trajectory", Trajectory)(_Sample(_Payload(data)))  # type: ignore[arg-type]
    assert inbox.get(timeout=0.05) is None
    assert inbox.dropped == 1
    assert "dropping malformed trajectory" in caplog.text


def test_callback_never_raises_even_on_a_broken_sample() -> None:
    """A sample whose payload access itself fails is dropped, not raised into Zenoh."""
    inbox = Inbox()
    inbox.subscriber("x")(object())  # type: ignore[arg-type]
    assert inbox.dropped == 1


def test_full_inbox_drops_instead_of_blocking() -> None:
    """When the queue is full the callback drops the event and returns at once."""
    inbox = Inbox(maxsize=1)
    cb = inbox.subscriber("hb")
    for _ in range(3):
        cb(_Sample(_Payload(encode(Heartbeat(role="r", period_s=0.1)))))  # type: ignore[arg-type]
    assert inbox.dropped == 2


def test_sequencer_numbers_messages_from_zero_across_threads() -> None:
    """seq values are unique and consecutive even when stamped from several threads."""
    seq = Sequencer("node")
    beat = Heartbeat(role="r", period_s=0.1)
    seen: list[int] = []
    lock = threading.Lock()

    def stamp_many() -> None:
        for _ in range(200):
            s = seq.stamp(beat).seq
            with lock:
                seen.append(s)

    threads = [threading.Thread(target=stamp_many) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(seen) == list(range(800))
    assert seq.stamp(beat).sender == "node"
