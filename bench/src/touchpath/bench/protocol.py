"""``touchpath bench bus``: contact-event latency over tcp loopback.

Spawns an executor-like child process that publishes N contact Results (reliable, blocking
congestion control, as the executor does) at ``--rate`` Hz; this process receives them and
measures, per message, the time from the child's ``stamp_ns`` (taken just before the put) to
the subscriber callback, then decodes. Both processes share the host's wall clock, so
``time.time_ns()`` differences are meaningful. Prints ``{"messages", "p50_ms", "p99_ms"}``
with ``--json``.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import zenoh

from touchpath.protocol import keys
from touchpath.protocol.codec import decode, encode
from touchpath.protocol.examples import example_messages
from touchpath.protocol.messages import Result
from touchpath.protocol.node_loop import Sequencer, reliable_publisher
from touchpath.protocol.session import (
    free_loopback_port,
    install_stop_handlers,
    make_config,
    open_session,
)

CELL = "bench"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags: -n messages, --rate, --port, --json (and the hidden --child role)."""
    parser.add_argument("-n", "--messages", type=int, default=1000, help="messages to time")
    parser.add_argument("--rate", type=float, default=500.0, help="publish rate, Hz")
    parser.add_argument("--port", type=int, default=None, help="loopback port (default: free)")
    parser.add_argument("--timeout", type=float, default=60.0, help="give up after, s")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)


def _child(args: argparse.Namespace) -> int:
    """Publisher side: wait for the subscriber, then publish N stamped contact Results."""
    template = example_messages()["result"]
    assert isinstance(template, Result)
    sequencer = Sequencer("bench-executor")
    stop = install_stop_handlers()
    with open_session(make_config(port=args.port)) as session:
        publisher = reliable_publisher(session, keys.result(CELL))
        matched = threading.Event()
        listener = publisher.declare_matching_listener(
            lambda status: matched.set() if status.matching else None
        )
        if not matched.wait(args.timeout):
            return 1
        period = 1.0 / args.rate
        next_t = time.monotonic()
        for i in range(args.messages):
            msg = template.model_copy(update={"trajectory_id": f"bench-{i}"})
            publisher.put(encode(sequencer.stamp(msg)))  # stamp_ns taken right before put
            next_t += period
            time.sleep(max(0.0, next_t - time.monotonic()))
        # Stay until the parent has everything (it terminates us), or give up.
        stop.wait(args.timeout)
        listener.undeclare()
        publisher.undeclare()
    return 0


def measure(
    messages: int = 1000, rate_hz: float = 500.0, port: int | None = None, timeout_s: float = 60.0
) -> dict[str, float | int]:
    """Run the child publisher and return ``{"messages", "p50_ms", "p99_ms", "max_ms"}``."""
    port = port or free_loopback_port()
    arrivals: list[tuple[int, bytes]] = []
    done = threading.Event()

    def on_sample(sample: zenoh.Sample) -> None:
        # Only record: timestamp first, decoding happens after the run.
        arrivals.append((time.time_ns(), sample.payload.to_bytes()))
        if len(arrivals) >= messages:
            done.set()

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    with open_session(make_config(port=port)) as session:
        sub = session.declare_subscriber(keys.result(CELL), on_sample)
        child = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "touchpath.bench.protocol",
                "--child",
                "-n",
                str(messages),
                "--rate",
                str(rate_hz),
                "--port",
                str(port),
                "--timeout",
                str(timeout_s),
            ],
            env=env,
            start_new_session=True,
        )
        try:
            if not done.wait(timeout_s):
                raise TimeoutError(f"received {len(arrivals)} of {messages} messages")
        finally:
            if child.poll() is None:
                os.killpg(child.pid, signal.SIGTERM)
            try:
                child.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(child.pid, signal.SIGKILL)
                child.wait(timeout=10)
            sub.undeclare()
    latencies = []
    for t_ns, data in arrivals[:messages]:
        msg = decode(data, Result)
        latencies.append((t_ns - msg.stamp_ns) / 1e6)
    lat = np.asarray(latencies)
    return {
        "messages": len(lat),
        "p50_ms": round(float(np.percentile(lat, 50)), 4),
        "p99_ms": round(float(np.percentile(lat, 99)), 4),
        "max_ms": round(float(lat.max()), 4),
    }


def run(args: argparse.Namespace) -> int:
    """Entry point of ``touchpath bench bus``."""
    if args.child:
        return _child(args)
    figures = measure(args.messages, args.rate, args.port, args.timeout)
    if args.json:
        print(json.dumps(figures))
    else:
        print(
            f"{figures['messages']} contact results over tcp loopback: "
            f"p50 {figures['p50_ms']:.3f} ms, p99 {figures['p99_ms']:.3f} ms, "
            f"max {figures['max_ms']:.3f} ms"
        )
    return 0


def main() -> int:
    """``python -m touchpath.bench.protocol`` (used for the child process)."""
    parser = argparse.ArgumentParser(prog="touchpath bench bus", description=__doc__)
    add_arguments(parser)
    return run(parser.parse_args())


if __name__ == "__main__":
    sys.exit(main())
