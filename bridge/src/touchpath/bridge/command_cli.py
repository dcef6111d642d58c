"""`touchpath command home|stop --cell CELL`: send one Command to the cell's executor.

The operator's tool of docs/protocol.md section 10: after a ``reached`` run the arm stands at
the goal, and ``home`` brings it back to the first pose of its last trajectory; ``stop`` halts
a motion in place (a ``fault``). It speaks the protocol alone (section 5.5) and announces no
planner: a ``home`` runs whether a planner beats or not. In a secure cell only the
``planner`` certificate may command, so with ``--secure DIR`` it uses that one: run it while
no planner service runs on the cell.

Exit codes: 0 the executor answered ok, 1 it refused (the reason is printed), 2 no executor
on the cell or no reply in time.
"""

from __future__ import annotations

import argparse
import json
import sys

from touchpath.bridge.executor_client import ExecutorClient
from touchpath.protocol.session import add_session_arguments, config_from_args, open_session

EXIT_OK, EXIT_REFUSED, EXIT_ERROR = 0, 1, 2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath command`."""
    parser.add_argument("action", choices=("home", "stop"), help="the command to send")
    parser.add_argument(
        "--timeout",
        type=float,
        default=60.0,
        metavar="S",
        help="how long to wait for the executor and its reply, s (a home retraces the path)",
    )
    parser.add_argument("--json", action="store_true", help="print the reply as JSON")
    add_session_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Send ``args.action`` to the executor of ``args.cell``; the exit code."""
    with (
        open_session(config_from_args(args)) as session,
        ExecutorClient(session, args.cell, sender="operator", heartbeat=False) as client,
    ):
        if not client.executor.wait_alive(min(args.timeout, 10.0)):
            print(f"touchpath command: no executor on cell {args.cell!r}", file=sys.stderr)
            return EXIT_ERROR
        try:
            reply = client.command(args.action, args.timeout)
        except TimeoutError as exc:
            print(f"touchpath command: {args.action}: {exc}", file=sys.stderr)
            return EXIT_ERROR
    if args.json:
        print(json.dumps(reply.model_dump(mode="json")))
    elif reply.ok:
        print(f"{args.action}: ok")
    else:
        print(f"{args.action} refused: {reply.reason}")
    return EXIT_OK if reply.ok else EXIT_REFUSED
