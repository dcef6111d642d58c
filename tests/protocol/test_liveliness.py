"""Presence and PeerWatcher: present, gone on close or SIGKILL, silent on SIGSTOP."""

from __future__ import annotations

import os
import queue
import signal
import subprocess
import time
from collections.abc import Callable

import pytest

from touchpath.protocol.liveliness import PeerEvent, PeerWatcher, Presence
from touchpath.protocol.session import make_config, open_session

CELL = "test"


def _next(watcher: PeerWatcher, kind: str, timeout_s: float) -> PeerEvent:
    deadline = time.monotonic() + timeout_s
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            raise AssertionError(f"no {kind!r} event within {timeout_s} s")
        try:
            event = watcher.events.get(timeout=left)
        except queue.Empty:
            continue
        if event.kind == kind:
            return event


def test_presence_in_process_is_seen_then_gone_on_close(port: int) -> None:
    """A Presence closed in the same process is reported present, then gone."""
    with (
        open_session(make_config(hub=True, port=port)) as hub,
        open_session(make_config(hub=False, port=port)) as peer,
        PeerWatcher(hub, CELL, "node") as watcher,
    ):
        presence = Presence(peer, CELL, "node")
        assert watcher.wait_alive(5.0)
        presence.close()
        _next(watcher, "gone", 2.0)
        assert not watcher.present


@pytest.mark.integration
def test_sigkilled_peer_is_reported_gone_within_1s(
    port: int, spawn: Callable[..., subprocess.Popen[str]]
) -> None:
    """A peer killed with SIGKILL loses its liveliness token within 1 s."""
    with (
        open_session(make_config(hub=True, port=port)) as hub,
        PeerWatcher(hub, CELL, "victim") as watcher,
    ):
        proc = spawn("presence_peer.py", "--port", str(port), "--cell", CELL, "--role", "victim")
        assert watcher.wait_alive(15.0), "peer never came up"
        killed = time.monotonic()
        os.killpg(proc.pid, signal.SIGKILL)
        gone = _next(watcher, "gone", 1.0)
        delay = gone.at - killed
        print(f"SIGKILL -> gone: {delay * 1000:.0f} ms")
        assert delay < 1.0


@pytest.mark.integration
def test_sigstopped_peer_is_reported_silent_within_1s(
    port: int, spawn: Callable[..., subprocess.Popen[str]]
) -> None:
    """A peer frozen with SIGSTOP keeps its token but is reported silent within 1 s."""
    with (
        open_session(make_config(hub=True, port=port)) as hub,
        PeerWatcher(hub, CELL, "sleeper", timeout_s=0.5) as watcher,
    ):
        proc = spawn("presence_peer.py", "--port", str(port), "--cell", CELL, "--role", "sleeper")
        assert watcher.wait_alive(15.0), "peer never came up"
        stopped = time.monotonic()
        os.killpg(proc.pid, signal.SIGSTOP)
        try:
            silent = _next(watcher, "silent", 1.0)
            delay = silent.at - stopped
            print(f"SIGSTOP -> silent: {delay * 1000:.0f} ms")
            assert delay < 1.0
            assert watcher.present, "token should outlive a frozen process (10 s lease)"
            os.killpg(proc.pid, signal.SIGCONT)
            _next(watcher, "resumed", 2.0)
        finally:
            os.killpg(proc.pid, signal.SIGCONT)
        proc.terminate()
        assert proc.wait(timeout=10) == 0
