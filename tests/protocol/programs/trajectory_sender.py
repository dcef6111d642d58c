"""Child process: publish N trajectories once the answerer is up, collect their Results.

Prints one JSON line with the result ids in arrival order and exits 0 when all arrived
(exit 1 on timeout).
"""

from __future__ import annotations

import argparse
import json
import threading
import time

from touchpath.protocol import Result, keys
from touchpath.protocol.examples import straight_trajectory
from touchpath.protocol.liveliness import PeerWatcher
from touchpath.protocol.node_loop import Inbox, Outbox, Sequencer, reliable_publisher
from touchpath.protocol.session import make_config, open_session


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--port", type=int, required=True)
    parser.add_argument("--cell", default="test")
    parser.add_argument("-n", type=int, default=50)
    parser.add_argument("--timeout", type=float, default=20.0)
    args = parser.parse_args()
    inbox = Inbox()
    ids: list[str] = []
    with open_session(make_config(hub=False, port=args.port)) as session:
        sub = session.declare_subscriber(keys.result(args.cell), inbox.subscriber("result", Result))
        publisher = reliable_publisher(session, keys.trajectory(args.cell))
        matched = threading.Event()
        listener = publisher.declare_matching_listener(
            lambda status: matched.set() if status.matching else None
        )
        watcher = PeerWatcher(session, args.cell, "answerer")
        # Wait for the answerer's token and for its trajectory subscriber, not on a sleep.
        if not (watcher.wait_alive(args.timeout) and matched.wait(args.timeout)):
            print(json.dumps({"error": "answerer not found"}), flush=True)
            return 1
        trajectories = Outbox(publisher, Sequencer("sender"))
        for i in range(args.n):
            trajectories.put(straight_trajectory(trajectory_id=f"t{i:04d}"))
        deadline = time.monotonic() + args.timeout
        while len(ids) < args.n and time.monotonic() < deadline:
            event = inbox.get(timeout=0.1)
            if event is not None and isinstance(event.msg, Result):
                ids.append(event.msg.trajectory_id)
        watcher.close()
        listener.undeclare()
        sub.undeclare()
        trajectories.close()
    print(json.dumps({"results": ids}), flush=True)
    return 0 if len(ids) == args.n else 1


if __name__ == "__main__":
    raise SystemExit(main())
