"""Presence of nodes: a liveliness token plus an application heartbeat, and a watcher.

Two signals, because they fail differently:

* the liveliness token ``alive/<role>`` disappears when the peer's session ends or its TCP
  link breaks (a killed process: the kernel closes its socket at once);
* a frozen process (SIGSTOP, a deadlock, a stuck driver) keeps its socket and its token for
  Zenoh's 10 s link lease, so the heartbeat ``heartbeat/<role>`` every ``period_s`` is what
  reveals it: no heartbeat for ``timeout_s`` means *silent*.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import zenoh

from touchpath.protocol import keys
from touchpath.protocol.codec import decode, encode
from touchpath.protocol.errors import ProtocolError
from touchpath.protocol.messages import Heartbeat
from touchpath.protocol.node_loop import Sequencer, stream_publisher

log = logging.getLogger(__name__)

HEARTBEAT_PERIOD_S = 0.1
"""Default heartbeat period, s."""
SILENCE_TIMEOUT_S = 0.5
"""Default time without heartbeat after which a peer is reported silent, s."""


class Presence:
    """Announce a node: liveliness token ``alive/<role>`` and a heartbeat every ``period_s``.

    The heartbeat is published from a thread of its own, so it keeps going while the node's
    loop is busy; it stops only when the process stops (or :meth:`close`).
    """

    def __init__(
        self,
        session: zenoh.Session,
        cell: str,
        role: str,
        period_s: float = HEARTBEAT_PERIOD_S,
        sender: str | None = None,
    ) -> None:
        self.role = role
        self.period_s = period_s
        self._stop = threading.Event()
        self._closed = False
        self._sequencer = Sequencer(sender or role)
        self._publisher = stream_publisher(session, keys.heartbeat(cell, role))
        self._token = session.liveliness().declare_token(keys.alive(cell, role))
        self._thread = threading.Thread(target=self._beat, name=f"heartbeat-{role}", daemon=True)
        self._thread.start()

    def _beat(self) -> None:
        beat = Heartbeat(role=self.role, period_s=self.period_s)
        next_t = time.monotonic()
        while not self._stop.is_set():
            try:
                self._publisher.put(encode(self._sequencer.stamp(beat)))
            except Exception:  # keep beating; a transient error must not end presence
                log.exception("heartbeat publish failed")
            # After a stall (SIGSTOP, overload) resume the rhythm instead of bursting.
            next_t = max(next_t + self.period_s, time.monotonic())
            self._stop.wait(max(0.0, next_t - time.monotonic()))

    def stop_heartbeat(self) -> None:
        """Stop beating but keep the token: what peers see of a frozen process (tests)."""
        self._stop.set()
        self._thread.join(timeout=2.0)

    def close(self) -> None:
        """Stop the heartbeat and withdraw the token (peers see the node gone at once)."""
        if self._closed:
            return
        self._closed = True
        self.stop_heartbeat()
        self._token.undeclare()
        self._publisher.undeclare()

    def __enter__(self) -> Presence:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()


PeerEventKind = Literal["present", "gone", "silent", "resumed"]


@dataclass(frozen=True)
class PeerEvent:
    """A change in a watched peer: token ``present``/``gone``; heartbeat ``silent``/``resumed``.

    ``at`` is ``time.monotonic()`` when the watcher noticed, s.
    """

    role: str
    kind: PeerEventKind
    at: float


class PeerWatcher:
    """Watch one role on a cell and report :class:`PeerEvent` s.

    Events go to ``on_event`` (called on the watcher's own thread, never on Zenoh's) and to
    :attr:`events`, a queue the caller may read instead. Silence is checked every
    ``timeout_s / 10``, so *silent* is reported between ``timeout_s`` and 1.1 ``timeout_s``
    after the last heartbeat.
    """

    def __init__(
        self,
        session: zenoh.Session,
        cell: str,
        role: str,
        timeout_s: float = SILENCE_TIMEOUT_S,
        on_event: Callable[[PeerEvent], None] | None = None,
    ) -> None:
        self.role = role
        self.timeout_s = timeout_s
        self.events: queue.Queue[PeerEvent] = queue.Queue()
        self._on_event = on_event
        self._lock = threading.Lock()
        self._present = False
        self._beating = False
        self._last_beat: float | None = None
        self._ever_silent = False
        self._changed = threading.Condition(self._lock)
        self._raw: queue.Queue[tuple[str, float]] = queue.Queue()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"watch-{role}", daemon=True)
        self._thread.start()
        # Declared after the thread exists; callbacks only enqueue (kind, arrival time).
        self._beats = session.declare_subscriber(keys.heartbeat(cell, role), self._on_beat)
        self._alive = session.liveliness().declare_subscriber(
            keys.alive(cell, role), self._on_token, history=True
        )

    # --- Zenoh callbacks: enqueue only ---

    def _on_beat(self, sample: zenoh.Sample) -> None:
        try:
            decode(sample.payload.to_bytes(), Heartbeat)
        except ProtocolError as exc:
            log.warning("ignoring malformed heartbeat of %s: %s", self.role, exc)
            return
        except Exception:  # never raise into Zenoh
            log.exception("ignoring unreadable heartbeat of %s", self.role)
            return
        self._raw.put(("beat", time.monotonic()))

    def _on_token(self, sample: zenoh.Sample) -> None:
        try:
            kind = "put" if sample.kind == zenoh.SampleKind.PUT else "delete"
        except Exception:
            log.exception("ignoring unreadable liveliness sample of %s", self.role)
            return
        self._raw.put((kind, time.monotonic()))

    # --- watcher thread ---

    def _emit(self, kind: PeerEventKind) -> None:
        event = PeerEvent(self.role, kind, time.monotonic())
        self.events.put(event)
        if self._on_event is not None:
            try:
                self._on_event(event)
            except Exception:
                log.exception("peer event callback failed")

    def _run(self) -> None:
        tick = self.timeout_s / 10
        while not self._stop.is_set():
            try:
                kind, at = self._raw.get(timeout=tick)
            except queue.Empty:
                kind, at = "tick", time.monotonic()
            emit: list[PeerEventKind] = []
            with self._lock:
                if kind == "put" and not self._present:
                    self._present = True
                    emit.append("present")
                elif kind == "delete" and self._present:
                    self._present = False
                    emit.append("gone")
                elif kind == "beat":
                    self._last_beat = at
                    if not self._beating:
                        self._beating = True
                        # The first heartbeat after silence is a resumption; the very first
                        # one simply starts the clock.
                        if self._ever_silent:
                            emit.append("resumed")
                silent_for = (
                    time.monotonic() - self._last_beat if self._last_beat is not None else 0.0
                )
                if self._beating and silent_for > self.timeout_s:
                    self._beating = False
                    self._ever_silent = True
                    emit.append("silent")
                self._changed.notify_all()
            for e in emit:
                self._emit(e)

    # --- queries ---

    @property
    def present(self) -> bool:
        """The peer's liveliness token exists."""
        with self._lock:
            return self._present

    @property
    def beating(self) -> bool:
        """A heartbeat arrived within the last ``timeout_s``."""
        with self._lock:
            return self._beating

    @property
    def alive(self) -> bool:
        """Present and beating: the peer is there and responsive."""
        with self._lock:
            return self._present and self._beating

    def heartbeat_age(self) -> float | None:
        """Seconds since the last heartbeat, or None if none ever arrived."""
        with self._lock:
            return None if self._last_beat is None else time.monotonic() - self._last_beat

    def wait_alive(self, timeout_s: float) -> bool:
        """Block until the peer is present and beating; False on timeout."""
        deadline = time.monotonic() + timeout_s
        with self._lock:
            while not (self._present and self._beating):
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._changed.wait(left)
            return True

    def close(self) -> None:
        """Undeclare the subscribers and stop the watcher thread."""
        if self._stop.is_set():
            return
        self._alive.undeclare()
        self._beats.undeclare()
        self._stop.set()
        self._thread.join(timeout=2.0)

    def __enter__(self) -> PeerWatcher:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()
