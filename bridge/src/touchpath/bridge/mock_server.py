"""Serve the KinematicMockExecutor over the protocol: ``touchpath mock``.

A stand-in executor for integration tests and for trying a planner without MuJoCo::

    touchpath mock --cell cell1 --box 0.45,-0.5,0,0.6,0.5,1 --time-scale 1
    python -m touchpath.bridge.mock_server ...     (the same, without the CLI)
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence

from touchpath.bridge.mock import Box, KinematicMockExecutor
from touchpath.bridge.serve import add_executor_arguments, serve_executor, setup_logging

log = logging.getLogger("touchpath.mock")


def _floats(text: str, n: int) -> tuple[float, ...]:
    values = tuple(float(v) for v in text.split(","))
    if len(values) != n:
        raise argparse.ArgumentTypeError(f"expected {n} comma-separated numbers, got {text!r}")
    return values


def _box(text: str) -> Box:
    v = _floats(text, 6)
    return Box(lower=(v[0], v[1], v[2]), upper=(v[3], v[4], v[5]))


def _point(text: str) -> tuple[float, ...]:
    return _floats(text, 3)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags: obstacles, held object points, pacing, watchdog, and the session flags."""
    parser.add_argument(
        "--box",
        type=_box,
        action="append",
        default=[],
        metavar="X0,Y0,Z0,X1,Y1,Z1",
        help="obstacle box corners in base, m (repeatable)",
    )
    parser.add_argument(
        "--point",
        type=_point,
        action="append",
        default=[],
        metavar="X,Y,Z",
        help="held-object point in the TCP frame, m (repeatable; default the TCP itself)",
    )
    parser.add_argument("--stiffness", type=float, default=2000.0, help="contact stiffness, N/m")
    parser.add_argument(
        "--time-scale", type=float, default=0.0, help="1 = real time, 0 = as fast as possible"
    )
    parser.add_argument("--max-speed", type=float, default=0.5, help="robot TCP speed limit, m/s")
    parser.add_argument("--scene", default=None, help="scene name reported in info")
    add_executor_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Serve until SIGINT/SIGTERM; returns the exit code."""
    setup_logging(args)
    executor = KinematicMockExecutor(
        boxes=args.box,
        points_tcp=args.point or [(0.0, 0.0, 0.0)],
        stiffness_n_m=args.stiffness,
        time_scale=args.time_scale,
        max_tcp_speed_m_s=args.max_speed,
        scene=args.scene,
    )
    code = serve_executor(
        executor,
        args,
        "mock",
        lambda: log.info("mock executor serving cell %r with %d boxes", args.cell, len(args.box)),
    )
    log.info("mock executor stopped")
    return code


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m touchpath.bridge.mock_server``."""
    parser = argparse.ArgumentParser(
        prog="python -m touchpath.bridge.mock_server", description=__doc__
    )
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
