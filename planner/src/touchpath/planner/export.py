"""`touchpath export RUN_ID`: a stored run's path, for a robot program or a spreadsheet.

Three views of one path (the run's final path, or attempt K's with ``--attempt K``), each as
JSON (one document, ``docs/export.schema.json``) or CSV (a header row, then one row per
point); columns, units and what is available are in ``docs/export.md``:

* ``control-points``: the spline's control points ``[x, y, z, rx, ry, rz]`` (base frame; the
  rotation vector relative to the task's reference orientation);
* ``dense``: the timed TCP samples the executor followed (the stored Trajectory's ``times`` and
  ``poses``), with the absolute orientation as a quaternion ``[qx, qy, qz, qw]``;
* ``joints``: the joint positions the executor reported for that path (at contact and when its
  Result was sent); an executor reports no joints per sample.

Everything is read from the run store; nothing is re-optimised. Exit codes: 0 written, 2 an
unknown run or attempt, no store, or nothing of that kind to export.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from touchpath.method.spline import sample_for_execution
from touchpath.planner.store import RunRow, RunStore, StoreError, default_store_path
from touchpath.scenes.task import TaskError, load_task

Array = NDArray[np.float64]
What = Literal["control-points", "dense", "joints"]

EXIT_OK, EXIT_ERROR = 0, 2
FORMAT = "touchpath-export"
FORMAT_VERSION = 1
SAMPLE_STEP_M = 0.005
"""Sample spacing of a resampled path, m: the planner's
(touchpath.planner.remote.RemoteFollower)."""

__all__ = [
    "ExportError",
    "RunPath",
    "add_arguments",
    "export_document",
    "load_path",
    "render",
    "run",
]


class ExportError(RuntimeError):
    """Nothing to export: an unknown run or attempt, or no data of the kind asked for."""


@dataclass(frozen=True)
class RunPath:
    """One path of a stored run and what the store knows about its execution.

    ``attempt`` is the attempt the path was sent as (None: the final path of a run that ended
    before sending it, e.g. a run that gave up after its last correction). ``times``/``poses``
    are the stored trajectory's samples when it was sent (``dense_source`` "executed"), else
    the planner's sampling of the control points ("resampled"). ``trajectory``/``result`` are
    the stored messages (None when absent). ``tcp_speed_m_s`` is the task's nominal TCP speed
    (None when the task file does not load on this host).
    """

    run: RunRow
    which: Literal["final", "attempt"]
    attempt: int | None
    control_points: Array
    reference_quat_xyzw: list[float]
    times: Array
    poses: Array
    dense_source: Literal["executed", "resampled"]
    trajectory: dict[str, Any] | None
    result: dict[str, Any] | None
    tcp_speed_m_s: float | None
    contact_force_threshold_n: float


def _task_limits(run: RunRow) -> tuple[list[float], float, float] | str:
    """The run's reference quaternion, TCP speed and contact threshold from its task file, or
    why the task does not load here (a task file on another host)."""
    try:
        task = load_task(run.task)
    except TaskError as exc:
        return f"its task {run.task!r} does not load here: {exc}"
    return (
        [float(v) for v in task.reference_quat_xyzw],
        float(task.tcp_speed_m_s),
        float(task.contact_force_threshold_n),
    )


def load_stored_path(store_file: Path | str | None, run_id: str, attempt: int | None) -> RunPath:
    """:func:`load_path` from the run store file ``store_file`` (None: the default store);
    ExportError when the file does not exist."""
    store_path = Path(store_file or default_store_path())
    if not store_path.exists():
        raise ExportError(f"no run store at {store_path}")
    with RunStore(store_path) as store:
        return load_path(store, run_id, attempt)


def load_path(store: RunStore, run_id: str, attempt: int | None = None) -> RunPath:
    """The final path of run ``run_id`` (a unique prefix is accepted), or attempt ``attempt``'s.

    Raises :class:`ExportError` for an unknown run or attempt, or a run without a path yet.
    """
    try:
        run = store.get_run(run_id)
    except StoreError as exc:
        raise ExportError(str(exc)) from exc
    trajectories = store.trajectories(run.run_id)
    results = {r["trajectory_id"]: r for r in store.results(run.run_id)}
    limits = _task_limits(run)
    speed = None if isinstance(limits, str) else limits[1]
    traj: dict[str, Any] | None
    if attempt is not None:
        sent = [t for t in trajectories if t["attempt"] == attempt]
        if not sent:
            have = sorted({int(t["attempt"]) for t in trajectories})
            span = f"attempts {have[0]}..{have[-1]}" if have else "no attempts"
            raise ExportError(f"run {run.run_id} has no attempt {attempt} ({span})")
        traj = sent[-1]
        X = np.asarray(traj["control_points"], dtype=float)
        which: Literal["final", "attempt"] = "attempt"
    else:
        state = store.latest_state(run.run_id)
        if state is None:
            raise ExportError(f"run {run.run_id} has no path yet (status {run.status})")
        X = np.asarray(state["X"], dtype=float)
        # The final path was sent if a trajectory carries exactly these control points.
        same = [
            t
            for t in trajectories
            if np.shape(t["control_points"]) == X.shape
            and np.allclose(t["control_points"], X, rtol=0.0, atol=1e-12)
        ]
        traj = same[-1] if same else None
        which = "final"
    if traj is not None:
        return RunPath(
            run=run,
            which=which,
            attempt=int(traj["attempt"]),
            control_points=X,
            reference_quat_xyzw=[float(v) for v in traj["reference_quat_xyzw"]],
            times=np.asarray(traj["times"], dtype=float),
            poses=np.asarray(traj["poses"], dtype=float),
            dense_source="executed",
            trajectory=traj,
            result=results.get(traj["trajectory_id"]),
            tcp_speed_m_s=speed,
            contact_force_threshold_n=float(traj["contact_force_threshold_n"]),
        )
    if isinstance(limits, str):
        raise ExportError(f"run {run.run_id}: the final path was never sent and {limits}")
    quat, speed, threshold = limits
    poses, times = sample_for_execution(X, SAMPLE_STEP_M, speed)
    return RunPath(
        run=run,
        which=which,
        attempt=None,
        control_points=X,
        reference_quat_xyzw=quat,
        times=times,
        poses=poses,
        dense_source="resampled",
        trajectory=None,
        result=None,
        tcp_speed_m_s=speed,
        contact_force_threshold_n=threshold,
    )


def absolute_quaternions(poses: Array, reference_quat_xyzw: list[float]) -> Array:
    """Absolute TCP orientations ``Rot(r) · R_ref`` as quaternions ``[x, y, z, w]`` (M, 4).

    Signs form a continuous sequence (each quaternion on the same side as the one before,
    the first with w >= 0), so the values can be interpolated row to row.
    """
    ref = Rotation.from_quat(np.asarray(reference_quat_xyzw, dtype=float))
    q = (Rotation.from_rotvec(np.asarray(poses, dtype=float)[:, 3:6]) * ref).as_quat()
    q = np.atleast_2d(q)
    if q[0, 3] < 0:
        q[0] = -q[0]
    for i in range(1, len(q)):
        if float(np.dot(q[i], q[i - 1])) < 0:
            q[i] = -q[i]
    return q


POSE_COLUMNS = ["x", "y", "z", "rx", "ry", "rz"]
POSE_UNITS = ["m", "m", "m", "rad", "rad", "rad"]
JOINT_HEAD = ["event", "outcome", "homing", "time_s", "sample_index", "progress"]
JOINT_HEAD_UNITS = ["", "", "", "s", "", ""]


def _table(path: RunPath, what: What) -> tuple[list[str], list[str], list[list[Any]]]:
    """Columns, units and rows of ``what``."""
    if what == "control-points":
        rows = [[i, *map(float, p)] for i, p in enumerate(path.control_points)]
        return ["index", *POSE_COLUMNS], ["", *POSE_UNITS], rows
    if what == "dense":
        quats = absolute_quaternions(path.poses, path.reference_quat_xyzw)
        rows = [
            [i, float(t), *map(float, p), *map(float, q)]
            for i, (t, p, q) in enumerate(zip(path.times, path.poses, quats, strict=True))
        ]
        cols = ["index", "t", *POSE_COLUMNS, "qx", "qy", "qz", "qw"]
        return cols, ["", "s", *POSE_UNITS, "", "", "", ""], rows
    return _joint_table(path)


def _joint_table(path: RunPath) -> tuple[list[str], list[str], list[list[Any]]]:
    res = path.result
    if res is None:
        why = (
            "it was never sent to the executor"
            if path.trajectory is None
            else "the store holds no result for it"
        )
        what = f"attempt {path.attempt}" if path.which == "attempt" else "the final path"
        raise ExportError(
            f"run {path.run.run_id}: no joint positions for {what}: {why} "
            "(try --what control-points or dense, or --attempt K of an executed attempt)"
        )
    outcome, homing = res["outcome"], res["homing"]
    rows: list[list[Any]] = []
    contact = res.get("contact")
    if contact:
        rows.append(
            [
                "contact",
                outcome,
                homing,
                float(contact["time_s"]),
                int(contact["sample_index"]),
                float(contact["progress"]),
                *map(float, contact["joint_positions"]),
            ]
        )
    end_time = float(path.times[-1]) if outcome == "reached" else None
    end_index = len(path.times) - 1 if outcome == "reached" else None
    end_progress = 1.0 if outcome == "reached" else None
    rows.append(
        [
            "result",
            outcome,
            homing,
            end_time,
            end_index,
            end_progress,
            *map(float, res["final_joint_positions"]),
        ]
    )
    dof = max(len(r) for r in rows) - len(JOINT_HEAD)
    for r in rows:
        r.extend([None] * (len(JOINT_HEAD) + dof - len(r)))
    cols = [*JOINT_HEAD, *(f"q{j + 1}" for j in range(dof))]
    return cols, [*JOINT_HEAD_UNITS, *(["rad"] * dof)], rows


def export_document(path: RunPath, what: What) -> dict[str, Any]:
    """The JSON document of ``what`` for ``path`` (docs/export.md, docs/export.schema.json)."""
    columns, units, rows = _table(path, what)
    run = path.run
    return {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "what": what,
        "run_id": run.run_id,
        "task": run.task,
        "method": run.method,
        "seed": run.seed,
        "noise_sigma": run.noise_sigma,
        "run_status": run.status,
        "path": path.which,
        "attempt": path.attempt,
        "trajectory_id": None if path.trajectory is None else path.trajectory["trajectory_id"],
        "outcome": None if path.result is None else path.result["outcome"],
        "dense_source": path.dense_source,
        "frame": "base",
        "reference_quat_xyzw": path.reference_quat_xyzw,
        "tcp_speed_m_s": path.tcp_speed_m_s,
        "contact_force_threshold_n": path.contact_force_threshold_n,
        "columns": columns,
        "units": units,
        "rows": rows,
    }


def render(document: dict[str, Any], fmt: Literal["json", "csv"]) -> str:
    """The document as JSON text, or as CSV (header row, then the rows; no metadata)."""
    if fmt == "json":
        return json.dumps(document, allow_nan=False) + "\n"
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(document["columns"])
    for row in document["rows"]:
        writer.writerow(["" if v is None else repr(v) if isinstance(v, float) else v for v in row])
    return buf.getvalue()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath export`."""
    parser.add_argument("run_id", help="run id (or a unique prefix), see `touchpath runs`")
    parser.add_argument(
        "--attempt", type=int, default=None, metavar="K", help="attempt K's path (default: final)"
    )
    parser.add_argument("--format", choices=["json", "csv"], default="json")
    parser.add_argument(
        "--what", choices=["control-points", "dense", "joints"], default="control-points"
    )
    parser.add_argument("--store", type=Path, default=None, help="run store file")
    parser.add_argument("--out", type=Path, default=None, help="output file (default stdout)")


def _fail(message: str) -> int:
    print(f"touchpath export: {message}", file=sys.stderr)
    return EXIT_ERROR


def run(args: argparse.Namespace) -> int:
    """Write the export; one-line error and exit 2 when there is nothing to export."""
    try:
        path = load_stored_path(args.store, args.run_id, args.attempt)
        text = render(export_document(path, args.what), args.format)
    except ExportError as exc:
        return _fail(str(exc))
    if args.out is None:
        sys.stdout.write(text)
    else:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
        print(args.out, file=sys.stderr)
    return EXIT_OK
