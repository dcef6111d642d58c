"""Where the planner listens and what clients connect to, on one machine.

The executor is the cell's hub on ``tcp/127.0.0.1:<port>`` (``protocol.session``). The
planner connects to it and also listens on ``<port> + 1``; clients connect to both. So a
killed executor does not cut the planner off from its clients (the client can still be told
"no executor" or "executor gone"), and a restarted executor or planner re-links on its own
(Zenoh retries configured endpoints). Explicit ``--listen``/``--connect`` flags or a JSON5
config file (``--zenoh-config`` / ``ZENOH_CONFIG``) replace these defaults.
"""

from __future__ import annotations

import argparse
import os

import zenoh

from protocol import keys
from protocol.session import CONFIG_ENV, DEFAULT_PORT, PORT_ENV, endpoint, make_config

PLANNER_PORT_OFFSET = 1
"""The planner listens on the executor hub's port plus this."""


def hub_port(args: argparse.Namespace) -> int:
    """The executor hub's port: ``--port``, else $TOUCHPATH_ZENOH_PORT, else 7447."""
    port = getattr(args, "port", None)
    return int(port if port is not None else os.environ.get(PORT_ENV, DEFAULT_PORT))


def _explicit(args: argparse.Namespace) -> bool:
    return bool(args.listen or args.connect or args.zenoh_config or os.environ.get(CONFIG_ENV))


def planner_config(args: argparse.Namespace) -> zenoh.Config:
    """Zenoh config of the planner service (see the module docstring)."""
    keys.validate_name(args.cell)
    if _explicit(args):
        return make_config(
            hub=False, listen=args.listen, connect=args.connect, config_file=args.zenoh_config
        )
    port = hub_port(args)
    return make_config(
        hub=False, listen=[endpoint(port + PLANNER_PORT_OFFSET)], connect=[endpoint(port)]
    )


def client_config(args: argparse.Namespace) -> zenoh.Config:
    """Zenoh config of a client (`touchpath run`, the demo): connect to executor and planner."""
    keys.validate_name(args.cell)
    if _explicit(args):
        return make_config(
            hub=False, listen=args.listen, connect=args.connect, config_file=args.zenoh_config
        )
    port = hub_port(args)
    return make_config(
        hub=False,
        listen=[endpoint(0)],
        connect=[endpoint(port), endpoint(port + PLANNER_PORT_OFFSET)],
    )
