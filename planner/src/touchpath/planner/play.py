"""`touchpath play RUN_ID`: send a stored run's path to the cell's executor once, uncorrected.

It replays the run's final path (or attempt K's, ``--attempt K``) exactly as the planner sends a
path: the spline through the stored control points, sampled and timed by
:class:`touchpath.planner.remote.RemoteFollower`, after the same scene set-up as the run (scene,
seed and noise, on a simulator; a real arm needs none). On a contact nothing is corrected: the
executor stops and homes as always, and play reports it.

play drives the executor itself, as the conformance check does: it announces itself as role
``planner`` (liveliness token and heartbeat, which the executor's watchdog requires) and
speaks only the protocol, so it needs no planner service and no protocol change. With a
planner service on the same cell the executor runs one trajectory at a time: play waits
while it is busy. The replay goes under a new run id ``<run_id>-play-<hex>`` and a new
trajectory id, so an executor never answers it from its result cache; it is not written to
the run store (the store is only read).

Exit codes: 0 the path reached its goal without contact, 1 it touched something, 2 an error
(unknown run or attempt, no executor on the cell, a rejection or fault, no result in time).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import threading
import uuid
from pathlib import Path
from typing import Any

from touchpath.planner.export import ExportError, RunPath, load_stored_path
from touchpath.planner.remote import (
    ExecutorRefusedError,
    RemoteFollower,
    RunStoppedError,
    SceneSetup,
)
from touchpath.planner.store import RunStore
from touchpath.planner.zlink import ZenohExecutorLink
from touchpath.protocol.liveliness import Presence
from touchpath.protocol.session import (
    add_session_arguments,
    config_from_args,
    install_stop_handlers,
    open_session,
)

EXIT_REACHED, EXIT_CONTACT, EXIT_ERROR = 0, 1, 2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath play`."""
    parser.add_argument("run_id", help="run id (or a unique prefix), see `touchpath runs`")
    parser.add_argument(
        "--attempt", type=int, default=None, metavar="K", help="attempt K's path (default: final)"
    )
    parser.add_argument("--store", type=Path, default=None, help="run store file")
    parser.add_argument("--json", action="store_true", help="print the outcome as JSON")
    parser.add_argument(
        "--wait", type=float, default=5.0, help="seconds to wait for an executor (default 5)"
    )
    parser.add_argument(
        "--timeout", type=float, default=300.0, help="seconds to wait for the result (default 300)"
    )
    add_session_arguments(parser)


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _fail(message: str) -> int:
    _say(f"touchpath play: {message}")
    return EXIT_ERROR


def run(args: argparse.Namespace) -> int:
    """Replay the path and report; exit 0 reached, 1 contact, 2 error."""
    try:
        path = load_stored_path(args.store, args.run_id, args.attempt)
    except ExportError as exc:
        return _fail(str(exc))
    if path.tcp_speed_m_s is None:
        return _fail(f"run {path.run.run_id}: its task {path.run.task!r} does not load here")
    stop = install_stop_handlers()
    with open_session(config_from_args(args, hub=False)) as session:
        presence = Presence(session, args.cell, "planner", sender="play")
        link = ZenohExecutorLink(session, args.cell, sender="play")
        try:
            if not link.watcher.wait_alive(args.wait):
                return _fail(
                    f"no executor on cell {args.cell!r} within {args.wait:.0f} s (start the "
                    "simulator with `touchpath sim --scene NAME` or a hardware bridge)"
                )
            return _play(path, link, stop, args)
        finally:
            link.close()
            presence.close()


def _play(
    path: RunPath, link: ZenohExecutorLink, stop: threading.Event, args: argparse.Namespace
) -> int:
    run = path.run
    play_id = f"{run.run_id}-play-{uuid.uuid4().hex[:8]}"
    what = f"attempt {path.attempt}" if path.which == "attempt" else "final path"
    _say(f"playing {what} of run {run.run_id} ({len(path.control_points)} control points)")
    with tempfile.TemporaryDirectory(prefix="touchpath-play-") as scratch_dir:
        # RemoteFollower records what it sends and receives; a scratch store keeps the run
        # store read-only.
        scratch = RunStore(Path(scratch_dir) / "play.sqlite3")
        try:
            scratch.create_run(
                play_id,
                cell=args.cell,
                task=run.task,
                method="play",
                seed=run.seed,
                noise_sigma=run.noise_sigma,
                max_attempts=1,
                job={"play": run.run_id, "attempt": path.attempt},
            )
            assert path.tcp_speed_m_s is not None
            follower = RemoteFollower(
                link=link,
                store=scratch,
                run_id=play_id,
                reference_quat_xyzw=path.reference_quat_xyzw,
                tcp_speed_m_s=path.tcp_speed_m_s,
                contact_force_threshold_n=path.contact_force_threshold_n,
                scene=SceneSetup(run.task, run.seed, run.noise_sigma),
                notify=lambda event, message, _attempt: _say(f"[{event}] {message}"),
                stop=stop,
                result_timeout_s=args.timeout,
                sender="play",
            )
            try:
                follower.wait_for_executor()
                outcome = follower.follow(path.control_points, 1)
            except (ExecutorRefusedError, RunStoppedError) as exc:
                return _fail(str(exc))
            results = scratch.results(play_id)
        finally:
            scratch.close()
    result = results[-1] if results else {}
    report: dict[str, Any] = {
        "run_id": run.run_id,
        "played": path.which,
        "attempt": path.attempt,
        "play_id": play_id,
        "trajectory_id": result.get("trajectory_id"),
        "outcome": result.get("outcome"),
        "collision_free": bool(outcome.reached),
        "distance_m": float(outcome.distance_m),
        "contact": result.get("contact"),
        "homing": result.get("homing"),
    }
    if outcome.reached:
        _say(f"collision-free: reached the goal after {outcome.distance_m:.3f} m")
    else:
        c = result.get("contact") or {}
        where = [round(v, 3) for v in c.get("pose", [])[:3]]
        _say(f"contact after {outcome.distance_m:.3f} m at {where} (homing {report['homing']})")
    if args.json:
        print(json.dumps(report), flush=True)
    return EXIT_REACHED if outcome.reached else EXIT_CONTACT
