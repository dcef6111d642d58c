"""`touchpath run TASK`: submit a correction job to a running planner and follow it live.

Progress goes to stderr, one line per event (attempt, contacts so far, cost before and after,
optimisation time, distance travelled). With ``--json`` the final summary is printed to stdout
as one object; without it, a short table. Exit codes: 0 collision-free path found, 1 the run
gave up or failed, 3 no planner or no executor on the cell, 4 the planner went away mid-run
(resume with ``--resume RUN_ID``), 2 bad request.

The task is checked here, on the user's side, before anything goes on the bus: it must load
(a scene name, or a task file read relative to the client's working directory, sent to the
planner as an absolute path) and hold only numbers the planner can compute with. A bad task
or flag is one line on stderr and exit 2 (``touchpath.cli``).
"""

from __future__ import annotations

import argparse
import json
import math
import queue
import sys
import time
from pathlib import Path
from typing import Any

import zenoh

from touchpath.cli.main import (
    non_negative_float,
    non_negative_int,
    one_line,
    positive_float,
    positive_int,
)
from touchpath.protocol import keys
from touchpath.protocol.codec import decode, encode
from touchpath.protocol.errors import ProtocolError
from touchpath.protocol.liveliness import PeerWatcher
from touchpath.protocol.messages import JobEvent, JobReply, JobRequest
from touchpath.protocol.session import (
    add_session_arguments,
    config_from_args,
    open_session,
    secure_expects_peer,
    secure_problem,
)
from touchpath.scenes.task import TaskError, TaskSpec, load_task

EXIT_OK, EXIT_FAILED, EXIT_BAD_REQUEST, EXIT_NO_PEER, EXIT_PLANNER_LOST = 0, 1, 2, 3, 4
PRESENCE_TIMEOUT_S = 1.8
"""How long the client waits by default, in all, for a planner and an executor before saying
one is missing (the promise to the user is an answer within 2 s; ``--wait`` for scripts that
start a cell on a loaded machine)."""
MAX_TASK_MAGNITUDE = 1e6
"""Largest magnitude of any number in a task file. Far beyond any arm's reach in m, a force
in N or a rotation in rad; a larger one (1e300) overflows the planner's spline sampling."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath run`."""
    parser.add_argument("task", nargs="?", help="scene name or task file (not with --resume)")
    parser.add_argument("--method", choices=["proposed", "baseline"], default="proposed")
    parser.add_argument(
        "--seed", type=non_negative_int, default=0, help="trial seed (scene jitter, noise)"
    )
    parser.add_argument(
        "--noise",
        type=non_negative_float,
        default=0.0,
        help="wrench noise sigma, N and N·m (default 0)",
    )
    parser.add_argument("--max-attempts", type=positive_int, default=20)
    parser.add_argument("--resume", metavar="RUN_ID", help="continue a stored run")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument(
        "--timeout",
        type=positive_float,
        default=1800.0,
        help="give up waiting after this many seconds",
    )
    parser.add_argument(
        "--wait",
        type=positive_float,
        default=PRESENCE_TIMEOUT_S,
        metavar="S",
        help=f"seconds to look for the planner and the executor (default {PRESENCE_TIMEOUT_S})",
    )
    add_session_arguments(parser, role="operator")


def _say(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def _huge_numbers(value: Any, where: str) -> list[str]:
    if isinstance(value, bool):
        return []
    if isinstance(value, float | int):
        bad = not math.isfinite(value) or abs(value) > MAX_TASK_MAGNITUDE
        return [f"{where} = {value:g}"] if bad else []
    if isinstance(value, dict):
        return [w for k, v in value.items() for w in _huge_numbers(v, f"{where}.{k}")]
    if isinstance(value, list | tuple):
        return [w for i, v in enumerate(value) for w in _huge_numbers(v, f"{where}[{i}]")]
    return []


def check_task_values(task: TaskSpec, source: str = "") -> None:
    """Refuse a task holding a number beyond :data:`MAX_TASK_MAGNITUDE` (TaskError);
    ``source`` (the name or file it came from) goes into the message."""
    fields = task.model_dump()
    bad = [w for k, v in fields.items() for w in _huge_numbers(v, k)]
    if bad:
        shown = ", ".join(bad[:3]) + (f" and {len(bad) - 3} more" if len(bad) > 3 else "")
        where = f" ({source})" if source and source != task.name else ""
        limit = f"|x| <= {MAX_TASK_MAGNITUDE:g}"
        raise TaskError(f"task {task.name}{where}: number out of range ({limit}): {shown}")


def prepare_task(text: str) -> str:
    """Check the task on the user's side and return what the job request carries.

    ``text`` is loaded as the planner would (TaskError if it cannot be used). A task file or
    folder is read relative to this process's working directory, so it goes out as an
    absolute path (the planner runs elsewhere); a scene name goes out as it is.
    """
    task = load_task(text)
    check_task_values(task, text)
    path = Path(text)
    if path.is_file() or (path.is_dir() and (path / "task.json").is_file()):
        return str(path.resolve())
    return text


def format_event(ev: JobEvent) -> str:
    """One progress line for an event."""
    parts = [f"[{ev.event}]"]
    if ev.attempt:
        parts.append(f"attempt {ev.attempt}")
    parts.append(f"contacts {ev.n_contacts}")
    if ev.cost_before is not None and ev.cost_after is not None:
        parts.append(f"cost {ev.cost_before:.3f} -> {ev.cost_after:.3f}")
    if ev.optimisation_s is not None:
        parts.append(f"opt {ev.optimisation_s:.3f} s")
    if ev.distance_m is not None:
        parts.append(f"travelled {ev.distance_m:.3f} m")
    if ev.message:
        parts.append(f"- {ev.message}")
    return " ".join(parts)


def format_summary(summary: dict[str, Any]) -> str:
    """A short human table of a finished run."""
    length = summary.get("path_length_m", 0.0)
    initial = summary.get("initial_path_length_m", 0.0)
    rows = [
        ("run", summary.get("run_id")),
        ("task", summary.get("task")),
        ("method", summary.get("method")),
        ("success", summary.get("success")),
        ("corrections", summary.get("corrections")),
        ("attempts", summary.get("attempts")),
        ("planning s", f"{summary.get('total_planning_seconds', 0.0):.3f}"),
        ("path m", f"{length:.3f} / {initial:.3f} (final / initial)"),
    ]
    if summary.get("error"):
        rows.append(("error", summary["error"]))
    return "\n".join(f"{k:<12} {v}" for k, v in rows)


def run(args: argparse.Namespace) -> int:
    """Submit the job, stream its events, and print the outcome; returns the exit code."""
    if (args.task is None) == (args.resume is None):
        _say("touchpath run: give a TASK, or --resume RUN_ID (not both)")
        return EXIT_BAD_REQUEST
    task = "resume" if args.task is None else prepare_task(args.task)
    expect_peer = secure_expects_peer(args, always=True)
    with open_session(config_from_args(args, hub=False)) as session:
        problem = secure_problem(session, args, expect_peer)
        if problem is not None:  # --secure and refused: say so rather than "no planner"
            _say(f"touchpath run: {problem}")
            return EXIT_BAD_REQUEST
        return _run(session, args, task)


def _run(session: zenoh.Session, args: argparse.Namespace, task: str) -> int:
    cell = args.cell
    planner = PeerWatcher(session, cell, "planner")
    executor = PeerWatcher(session, cell, "executor")
    events: queue.Queue[JobEvent] = queue.Queue()

    def on_event(sample: zenoh.Sample) -> None:
        try:
            events.put_nowait(decode(sample.payload.to_bytes(), JobEvent))
        except ProtocolError as exc:
            _say(f"touchpath run: ignoring malformed event: {exc}")

    sub = session.declare_subscriber(keys.planner_events_all(cell), on_event)
    try:
        _say(f"looking for the planner and the executor on cell {cell!r}")
        deadline = time.monotonic() + args.wait
        if not planner.wait_alive(args.wait):
            _say(f"touchpath run: no planner on cell {cell!r} (start one: touchpath planner)")
            return EXIT_NO_PEER
        if not executor.wait_alive(max(0.0, deadline - time.monotonic())):
            _say(
                f"touchpath run: no executor on cell {cell!r} (start the simulator with "
                "`touchpath sim --scene NAME` or a hardware bridge)"
            )
            return EXIT_NO_PEER
        request = JobRequest(
            sender="client",
            task=task,
            method=args.method,
            seed=args.seed,
            noise_sigma=args.noise,
            max_attempts=args.max_attempts,
            resume_run_id=args.resume,
        )
        reply = _submit(session, cell, request)
        if reply is None:
            _say("touchpath run: the planner did not answer the job request")
            return EXIT_NO_PEER
        if not reply.accepted or reply.run_id is None:
            _say(f"touchpath run: job refused: {one_line(reply.reason)}")
            return EXIT_BAD_REQUEST
        _say(f"run {reply.run_id} accepted")
        return _follow(reply.run_id, events, planner, args)
    finally:
        sub.undeclare()
        planner.close()
        executor.close()


def _submit(session: zenoh.Session, cell: str, request: JobRequest) -> JobReply | None:
    replies = session.get(keys.planner_job(cell), payload=encode(request), timeout=10.0)
    for rep in replies:
        if rep.ok is None:
            continue
        try:
            return decode(rep.ok.payload.to_bytes(), JobReply)
        except ProtocolError as exc:
            _say(f"touchpath run: malformed job reply: {exc}")
    return None


def _follow(
    run_id: str, events: queue.Queue[JobEvent], planner: PeerWatcher, args: argparse.Namespace
) -> int:
    deadline = time.monotonic() + args.timeout
    while time.monotonic() < deadline:
        try:
            ev = events.get(timeout=0.1)
        except queue.Empty:
            if not planner.present:
                _say(f"touchpath run: planner gone; resume with: touchpath run --resume {run_id}")
                return EXIT_PLANNER_LOST
            continue
        if ev.run_id != run_id:
            continue
        _say(format_event(ev))
        if ev.event in ("reached", "failed", "error"):
            summary = ev.summary or {"run_id": run_id, "success": False, "error": ev.message}
            if args.json:
                print(json.dumps(summary), flush=True)
            else:
                print(format_summary(summary), flush=True)
            return EXIT_OK if ev.event == "reached" else EXIT_FAILED
    _say(f"touchpath run: no end of run {run_id} within {args.timeout:.0f} s")
    return EXIT_FAILED
