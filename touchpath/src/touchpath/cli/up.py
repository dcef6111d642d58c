"""`touchpath up` (what `make up` runs): the simulator server and the planner service of one
cell in the foreground, as two processes; Ctrl-C stops both cleanly."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from touchpath.cli.services import start_cell, supervise
from touchpath.protocol.session import install_stop_handlers


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath up`."""
    parser.add_argument("--scene", default="part_extraction", help="scene the simulator loads")
    parser.add_argument("--cell", default="cell1", help="robot cell name")
    parser.add_argument("--port", type=int, default=7447, help="loopback port of the cell hub")
    parser.add_argument("--store", type=Path, default=None, help="run store file")
    parser.add_argument(
        "--secure",
        metavar="DIR",
        type=Path,
        default=None,
        help="mutual TLS and access control with the certificates in DIR (touchpath certs)",
    )


def run(args: argparse.Namespace) -> int:
    """Start both services and wait for Ctrl-C or for one of them to exit."""
    if args.secure is not None:
        from touchpath.protocol.secure import ROLES, cert_files

        for role in ROLES:
            cert_files(args.secure, role)  # SecureError (one line, exit 2) if one is missing
    stop = install_stop_handlers()
    services = start_cell(
        scene=args.scene, cell=args.cell, port=args.port, store=args.store, secure=args.secure
    )
    how = (
        f"tls/127.0.0.1:{args.port}, certificates {args.secure}"
        if args.secure
        else f"port {args.port}"
    )
    print(
        f"touchpath up: simulator (scene {args.scene}) and planner on cell {args.cell}, "
        f"{how}; Ctrl-C stops both",
        file=sys.stderr,
    )
    code = supervise(services, stop)
    print("touchpath up: stopped", file=sys.stderr)
    return code
