"""Child process: announce a role (token + heartbeat) until SIGTERM/SIGINT."""

from __future__ import annotations

import argparse

from touchpath.protocol.liveliness import Presence
from touchpath.protocol.session import install_stop_handlers, make_config, open_session


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--port", type=int, required=True)
    parser.add_argument("--cell", default="test")
    parser.add_argument("--role", default="peer")
    parser.add_argument("--period", type=float, default=0.1)
    args = parser.parse_args()
    stop = install_stop_handlers()
    with (
        open_session(make_config(hub=False, port=args.port)) as session,
        Presence(session, args.cell, args.role, period_s=args.period),
    ):
        while not stop.wait(0.1):
            pass
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
