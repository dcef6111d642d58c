"""Running an executor as a process: the command-line flags every executor server shares and
the serve loop (Zenoh session, ExecutorNode, SIGINT/SIGTERM). Used by the simulator server and
the mock server; a hardware bridge's entry point can use it the same way.

One executor per cell: when another executor's token is already on the cell the process
refuses to serve, prints one line naming the cell and the other executor on stderr and exits
with :data:`EXIT_CELL_TAKEN`. It looks before building its executor (a slow MuJoCo model or a
hardware connection), so the refusal comes within a second of starting."""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Callable

from touchpath.bridge.envelope import Envelope, EnvelopeError, add_envelope_arguments
from touchpath.bridge.executor import Executor
from touchpath.bridge.node import CellTakenError, ExecutorNode, require_free_cell
from touchpath.protocol.errors import ProtocolError
from touchpath.protocol.liveliness import SILENCE_TIMEOUT_S
from touchpath.protocol.session import (
    add_session_arguments,
    config_from_args,
    install_stop_handlers,
    open_session,
    secure_expects_peer,
    secure_problem,
)


def add_executor_arguments(parser: argparse.ArgumentParser) -> None:
    """Watchdog, safety envelope, logging and Zenoh flags of an executor server."""
    parser.add_argument(
        "--planner-timeout",
        type=float,
        default=SILENCE_TIMEOUT_S,
        metavar="S",
        help="stop motion when the planner heartbeat is silent this long, s",
    )
    parser.add_argument(
        "--no-require-planner",
        action="store_true",
        help="accept trajectories without a planner heartbeat (tests, manual driving)",
    )
    parser.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    add_envelope_arguments(parser)
    add_session_arguments(parser, role="executor")


EXIT_CELL_TAKEN = 3
"""Exit code of an executor process that refused a cell another executor serves."""


def setup_logging(args: argparse.Namespace) -> None:
    """Log to stderr at INFO, or DEBUG with ``-v``."""
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.INFO,
        format="%(asctime)s %(name)s %(levelname)s %(message)s",
    )


def serve_executor(
    executor: Executor | Callable[[], Executor],
    args: argparse.Namespace,
    sender: str,
    on_ready: Callable[[], None] | None = None,
    prog: str | None = None,
) -> int:
    """Serve ``executor`` on ``args.cell`` until SIGINT/SIGTERM; returns the exit code: 0, or
    :data:`EXIT_CELL_TAKEN` when another executor already serves the cell, 2 for an unusable
    safety envelope (``--envelope``, ``--max-*``).

    ``executor`` may be a factory, called only once the cell is known to be free (and its
    errors propagate). ``on_ready`` runs once the node is declared (e.g. to log what is being
    served). ``prog`` names the command in the refusal line (default: the sender).
    """
    try:
        envelope = Envelope.from_args(args)
    except EnvelopeError as exc:
        print(f"{prog or sender}: {exc}", file=sys.stderr)
        return 2
    logging.getLogger(__name__).info("safety envelope: %s", envelope.describe())
    try:
        config = config_from_args(args, hub=True)
    except ProtocolError as exc:  # an unusable --secure folder, another cell's certificates
        print(f"{prog or sender}: {exc}", file=sys.stderr)
        return 2
    stop = install_stop_handlers()
    expect_peer = secure_expects_peer(args)
    with open_session(config) as session:
        problem = secure_problem(session, args, expect_peer)
        if problem is not None:  # --secure, the hub is another node's, and it refused us
            print(f"{prog or sender}: {problem}", file=sys.stderr)
            return 2
        try:
            require_free_cell(session, args.cell)
            backend = executor if isinstance(executor, Executor) else executor()
            node = ExecutorNode(
                backend,
                args.cell,
                session,
                planner_timeout_s=args.planner_timeout,
                require_planner=not args.no_require_planner,
                sender=sender,
                envelope=envelope,
            )
            node.start()
        except CellTakenError as exc:
            print(f"{prog or sender}: {exc}", file=sys.stderr)
            return EXIT_CELL_TAKEN
        if on_ready is not None:
            on_ready()
        node.serve(stop)
    return 0
