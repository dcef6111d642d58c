"""``touchpath sim``: the MuJoCo executor served over Zenoh as the cell's executor.

The server is thin: it builds a
:class:`~touchpath.simulator.mujoco_executor.MujocoExecutor` for the scene and hands it to
:class:`touchpath.bridge.node.ExecutorNode`, which owns every Zenoh entity, the worker
thread, state publishing and the planner-heartbeat watchdog (it calls ``executor.stop()`` when
the planner goes silent; ``execute`` polls that every 1 ms tick). The simulator is the cell's
hub: it listens on ``tcp/127.0.0.1:<port>`` unless told otherwise.

Usage::

    touchpath sim --scene part_extraction --seed 3 --noise 0.1 [--realtime] [--cell cell1]
    touchpath sim --arm ur5e --scene part_extraction     (Universal Robots' UR5e instead)
"""

from __future__ import annotations

import argparse
import logging
import sys

from touchpath.bridge.executor import Executor
from touchpath.bridge.serve import add_executor_arguments, serve_executor, setup_logging
from touchpath.protocol.messages_base import MAX_NOISE_SIGMA

__all__ = ["add_arguments", "run"]

log = logging.getLogger("touchpath.sim")

ARM_NAMES = ("paper", "ur5e")
"""The arms of ``touchpath.simulator.arm.ARMS`` (named here so that ``--help`` needs no MuJoCo)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of ``touchpath sim``: scene, seed, noise, pacing, homing, watchdog, Zenoh."""
    parser.add_argument(
        "--scene",
        default=None,
        help="scene name (see scenes/) or a task.json path; omitted: the bare arm over a floor",
    )
    parser.add_argument("--seed", type=int, default=0, help="scene perturbation and noise seed")
    parser.add_argument(
        "--arm",
        choices=ARM_NAMES,
        default="paper",
        help="robot: the paper's arm (Table A1, default) or Universal Robots' UR5e",
    )
    parser.add_argument(
        "--noise",
        type=float,
        default=None,
        metavar="SIGMA",
        help="wrench noise standard deviation, N and N m (default: the task's Table 3 level)",
    )
    parser.add_argument(
        "--realtime", action="store_true", help="pace motion to the wall clock (for watching)"
    )
    parser.add_argument(
        "--homing",
        choices=("reset", "retrace"),
        default="reset",
        help="after a contact: reset the simulation to the start, or retrace the path",
    )
    parser.add_argument(
        "--no-jump",
        action="store_true",
        help="like a real arm, reject a trajectory whose first pose is more than 5 mm or "
        "0.01 rad from the TCP (by default the simulation starts at the first pose)",
    )
    add_executor_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Serve the simulator until SIGINT/SIGTERM; returns the exit code."""
    setup_logging(args)
    if args.noise is not None and not 0.0 <= args.noise <= MAX_NOISE_SIGMA:
        print(
            f"touchpath sim: --noise must be in [0, {MAX_NOISE_SIGMA:g}] N, got {args.noise}",
            file=sys.stderr,
        )
        return 2
    if args.scene is not None:
        from touchpath.scenes.task import TaskError, load_task  # light: pydantic only

        try:
            load_task(args.scene)  # a bad scene is refused before anything goes on the bus
        except TaskError as exc:
            print(f"touchpath sim: {exc}", file=sys.stderr)
            return 2
    built: list[Executor] = []

    def build() -> Executor:
        # Called once the cell is known to be free: a second simulator on a cell is refused
        # before it spends a second on MuJoCo. Heavy imports here, so `touchpath sim --help`
        # stays quick.
        from touchpath.simulator.mujoco_executor import MujocoExecutor

        built.append(
            MujocoExecutor(
                args.scene,
                seed=args.seed,
                noise_sigma=args.noise,
                realtime=args.realtime,
                homing=args.homing,
                arm=args.arm,
                no_jump=args.no_jump,
            )
        )
        return built[0]

    def ready() -> None:
        log.info(
            "simulator serving the %s arm, scene %s (seed %d, noise %.3g) on cell %r",
            args.arm,
            args.scene or "(bare arm)",
            args.seed,
            getattr(built[0], "noise_sigma", 0.0),
            args.cell,
        )

    try:
        return serve_executor(build, args, "mujoco", ready, prog="touchpath sim")
    except (ValueError, OSError) as exc:  # TaskError is a ValueError
        print(f"touchpath sim: {exc}", file=sys.stderr)
        return 2
