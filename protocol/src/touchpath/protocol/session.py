"""Opening a Zenoh session the touchpath way: explicit config, loopback by default.

Default topology on one machine, the same config for every node (so start order does not
matter): each node tries to listen on the *hub* endpoint ``tcp/127.0.0.1:7447`` (the first
node up gets it; for the others the failure is ignored), also listens on an ephemeral loopback
port, and connects to the hub endpoint. Zenoh's gossip then tells every peer the others'
ephemeral locators, so all nodes link to each other directly, and they stay linked if the
hub's owner exits (the next node started takes the port over). Multicast scouting is off, so
nothing leaves the host.

For several hosts, routers, TLS or access control, pass a JSON5 Zenoh config file with
``--zenoh-config`` (or set ``ZENOH_CONFIG``); no code changes.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import signal
import socket
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from types import FrameType

import zenoh

from touchpath.protocol import keys
from touchpath.protocol.codec import MAX_PAYLOAD_BYTES

log = logging.getLogger(__name__)

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 7447
CONFIG_ENV = "ZENOH_CONFIG"
MAX_MESSAGE_BYTES = MAX_PAYLOAD_BYTES + 64 * 1024
"""Largest message a node's transport reassembles (``transport.link.rx.max_message_size``):
the protocol's 4 MiB payload limit and headroom for Zenoh's framing; larger ones are dropped."""
PORT_ENV = "TOUCHPATH_ZENOH_PORT"
"""Environment variable overriding DEFAULT_PORT (e.g. to run two stacks side by side)."""


def free_loopback_port() -> int:
    """A TCP port that was free on 127.0.0.1 a moment ago (bound to port 0 and released), for
    a hub that tests, demos and benchmarks start on their own."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def endpoint(port: int | None = None, host: str = DEFAULT_HOST) -> str:
    """A TCP locator ``tcp/<host>:<port>``; port defaults to $TOUCHPATH_ZENOH_PORT or 7447."""
    if port is None:
        port = int(os.environ.get(PORT_ENV, DEFAULT_PORT))
    return f"tcp/{host}:{port}"


def make_config(
    *,
    hub: bool | None = None,
    listen: Sequence[str] | None = None,
    connect: Sequence[str] | None = None,
    config_file: str | Path | None = None,
    port: int | None = None,
) -> zenoh.Config:
    """Build the Zenoh config of a node (peer mode, loopback, multicast scouting off).

    Defaults: listen on ``endpoint(port)`` if free (failure ignored) and on an ephemeral
    loopback port; connect to ``endpoint(port)``. Explicit ``listen``/``connect`` lists
    replace those defaults, and then a listen failure is fatal. With ``config_file`` (or
    $ZENOH_CONFIG) the file is the base and only explicit lists override it. ``hub`` is
    accepted for callers that name their role; it no longer changes the defaults, which are
    the same for every node.
    """
    del hub  # same defaults for every node; see the module docstring
    path = config_file if config_file is not None else os.environ.get(CONFIG_ENV) or None
    if path is not None:
        config = zenoh.Config.from_file(str(path))
        if listen:
            config.insert_json5("listen/endpoints", json.dumps(list(listen)))
        if connect:
            config.insert_json5("connect/endpoints", json.dumps(list(connect)))
        return config
    hub_endpoint = endpoint(port)
    config = zenoh.Config()
    # insert_json5 takes JSON text, hence json.dumps even for plain strings.
    config.insert_json5("mode", json.dumps("peer"))
    if listen:
        config.insert_json5("listen/endpoints", json.dumps(list(listen)))
    else:
        config.insert_json5("listen/endpoints", json.dumps([hub_endpoint, endpoint(0)]))
        # The hub port is taken when another node owns it: carry on with the ephemeral one.
        config.insert_json5("listen/exit_on_failure", "false")
    config.insert_json5("connect/endpoints", json.dumps(list(connect or [hub_endpoint])))
    config.insert_json5("scouting/multicast/enabled", "false")
    # Larger than any protocol payload (4 MiB) plus framing: dropped in the transport, before
    # it is reassembled or reaches the application (touchpath.protocol.secure sets the same).
    config.insert_json5("transport/link/rx/max_message_size", str(MAX_MESSAGE_BYTES))
    return config


@contextmanager
def open_session(config: zenoh.Config) -> Iterator[zenoh.Session]:
    """Open a session for a ``with`` block and always close it (hangs at exit otherwise).

    Close the node's own entities (advanced subscribers first) before the block ends.
    """
    session = zenoh.open(config)
    log.debug("zenoh session %s open", session.zid())
    try:
        yield session
    finally:
        session.close()


def install_stop_handlers(stop: threading.Event | None = None) -> threading.Event:
    """Make SIGINT and SIGTERM set ``stop`` (returned) instead of killing the process.

    A node's loop polls the event and shuts down cleanly (undeclare, close the session). The
    first signal restores the default handlers, so a second Ctrl-C kills a stuck process.
    Call from the main thread.
    """
    event = stop if stop is not None else threading.Event()

    def handler(signum: int, _frame: FrameType | None) -> None:
        log.info("signal %s: stopping", signal.Signals(signum).name)
        event.set()
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    return event


def add_session_arguments(parser: argparse.ArgumentParser, role: str = "planner") -> None:
    """Add the common flags: --cell, --connect, --listen, --port, --zenoh-config, --secure.

    ``role`` is whose certificate ``--secure DIR`` uses (planner, executor, operator or
    monitor; :mod:`touchpath.protocol.secure`).
    """
    parser.set_defaults(zenoh_role=role)
    group = parser.add_argument_group("zenoh")
    group.add_argument("--cell", default=keys.DEFAULT_CELL, help="robot cell name (key namespace)")
    group.add_argument(
        "--connect",
        action="append",
        metavar="ENDPOINT",
        help="endpoint to connect to, e.g. tcp/127.0.0.1:7447 (repeatable)",
    )
    group.add_argument(
        "--listen",
        action="append",
        metavar="ENDPOINT",
        help="endpoint to listen on (repeatable)",
    )
    group.add_argument(
        "--port",
        type=int,
        default=None,
        help=f"loopback hub port every node meets on (default ${PORT_ENV} or {DEFAULT_PORT})",
    )
    group.add_argument(
        "--zenoh-config",
        metavar="FILE",
        default=None,
        help=f"JSON5 Zenoh config file (default ${CONFIG_ENV}); replaces the loopback defaults",
    )
    group.add_argument(
        "--secure",
        metavar="DIR",
        default=None,
        help=f"mutual TLS and access control with the cell certificates in DIR (from "
        f"`touchpath certs`; this process uses {role}.pem); tls/ endpoints instead of tcp/",
    )


def config_from_args(args: argparse.Namespace, *, hub: bool | None = None) -> zenoh.Config:
    """The Zenoh config for parsed :func:`add_session_arguments` flags (``hub``: see
    :func:`make_config`)."""
    keys.validate_name(args.cell)
    secure_dir = getattr(args, "secure", None)
    if secure_dir is not None:
        from touchpath.protocol.secure import SecureError, secure_config

        if args.zenoh_config is not None:
            raise SecureError(
                "--secure and --zenoh-config do not go together (a config file "
                "carries its own TLS and access-control settings)"
            )
        return secure_config(
            secure_dir,
            getattr(args, "zenoh_role", "planner"),
            args.cell,
            hub_port(args),
            listen=args.listen,
            connect=args.connect,
        )
    return make_config(
        hub=hub,
        listen=args.listen,
        connect=args.connect,
        config_file=args.zenoh_config,
        port=args.port,
    )


def hub_port(args: argparse.Namespace) -> int:
    """The hub port of parsed session flags: --port, $TOUCHPATH_ZENOH_PORT or 7447."""
    return int(args.port) if args.port is not None else int(os.environ.get(PORT_ENV, DEFAULT_PORT))


def secure_expects_peer(args: argparse.Namespace, *, always: bool = False) -> bool:
    """Call before opening the session: with ``--secure``, must this node find a peer?

    True for a client (``always``), with an explicit ``--connect``, or when the hub port is
    already taken (another node owns it, so being alone means its handshake refused us).
    """
    if getattr(args, "secure", None) is None:
        return False
    if always or args.connect:
        return True
    from touchpath.protocol.secure import hub_taken

    return hub_taken(hub_port(args))


def secure_problem(
    session: zenoh.Session, args: argparse.Namespace, expect_peer: bool
) -> str | None:
    """After opening: why a ``--secure`` session that had to find a peer is linked to
    nothing (a refused certificate, or nobody listening), or None. A refused TLS peer does
    not make ``zenoh.open`` fail; this waits up to 2 s for a link and then says which."""
    if not expect_peer:
        return None
    from touchpath.protocol.secure import connection_problem

    return connection_problem(
        session,
        args.secure,
        hub_port(args),
        expect_peer=True,
        joins_router=bool(args.connect) and not args.listen,
    )
