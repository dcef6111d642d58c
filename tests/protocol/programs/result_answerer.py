"""Child process: answer every Trajectory with a 'reached' Result of the same id.

Listens as the hub. On SIGTERM prints one JSON line: the trajectory ids it received, in
arrival order, and whether their seq numbers were consecutive; exits 0.
"""

from __future__ import annotations

import argparse
import json

from touchpath.protocol import Result, Trajectory, keys
from touchpath.protocol.liveliness import Presence
from touchpath.protocol.node_loop import Inbox, Outbox, Sequencer, reliable_publisher
from touchpath.protocol.session import install_stop_handlers, make_config, open_session


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--port", type=int, required=True)
    parser.add_argument("--cell", default="test")
    args = parser.parse_args()
    stop = install_stop_handlers()
    inbox = Inbox()
    received: list[str] = []
    seqs: list[int] = []
    with open_session(make_config(hub=True, port=args.port)) as session:
        results = Outbox(reliable_publisher(session, keys.result(args.cell)), Sequencer("answerer"))
        sub = session.declare_subscriber(
            keys.trajectory(args.cell), inbox.subscriber("trajectory", Trajectory)
        )
        presence = Presence(session, args.cell, "answerer")
        while not stop.is_set():
            event = inbox.get(timeout=0.1)
            if event is None or not isinstance(event.msg, Trajectory):
                continue
            traj = event.msg
            received.append(traj.trajectory_id)
            seqs.append(traj.seq)
            results.put(
                Result(
                    trajectory_id=traj.trajectory_id,
                    run_id=traj.run_id,
                    attempt=traj.attempt,
                    outcome="reached",
                    distance_m=0.1,
                    final_joint_positions=[0.0] * 6,
                    homing="none",
                )
            )
        presence.close()
        sub.undeclare()
        results.close()
    in_order = seqs == list(range(seqs[0], seqs[0] + len(seqs))) if seqs else True
    print(json.dumps({"received": received, "consecutive_seq": in_order}), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
