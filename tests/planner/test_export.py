"""`touchpath export` on a run store written the way the planner writes it (no processes)."""

from __future__ import annotations

import argparse
import csv
import io
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest

from touchpath.method.spline import sample_for_execution
from touchpath.planner.export import (
    ExportError,
    absolute_quaternions,
    add_arguments,
    export_document,
    load_path,
    render,
)
from touchpath.planner.export import run as export_run
from touchpath.planner.store import RunStore
from touchpath.protocol.messages import ContactReport, Result, Trajectory
from touchpath.protocol.rotations import absolute_rotation, quat_xyzw_to_matrix
from touchpath.scenes.task import load_task

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = json.loads((ROOT / "docs" / "export.schema.json").read_text())
VALIDATOR = jsonschema.Draft202012Validator(SCHEMA)
TASK = load_task("part_extraction")
RUN = "part_extraction-0123abcd"


def _trajectory(X: np.ndarray, attempt: int) -> dict[str, Any]:
    poses, times = sample_for_execution(X, 0.005, TASK.tcp_speed_m_s)
    return Trajectory(
        sender="planner",
        trajectory_id=f"{RUN}-a{attempt:03d}",
        run_id=RUN,
        attempt=attempt,
        reference_quat_xyzw=list(TASK.reference_quat_xyzw),
        poses=poses.tolist(),
        times=times.tolist(),
        control_points=X.tolist(),
        max_tcp_speed_m_s=TASK.tcp_speed_m_s * 1.05,
        contact_force_threshold_n=TASK.contact_force_threshold_n,
    ).model_dump(mode="json")


def _result(traj: dict[str, Any], contact: bool) -> dict[str, Any]:
    q = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6]
    return Result(
        sender="executor",
        trajectory_id=traj["trajectory_id"],
        run_id=RUN,
        attempt=traj["attempt"],
        outcome="contact" if contact else "reached",
        contact=ContactReport(
            pose=traj["poses"][5],
            wrench=[3.0, 0, 0, 0, 0, 0],
            joint_positions=q,
            progress=5 / (len(traj["times"]) - 1),
            sample_index=5,
            time_s=traj["times"][5],
        )
        if contact
        else None,
        distance_m=0.05 if contact else 0.6,
        final_joint_positions=[0.0] * 6 if contact else q,
        homing="reset" if contact else "none",
    ).model_dump(mode="json")


@pytest.fixture
def store(tmp_path: Path) -> Iterator[RunStore]:
    """A run that touched once and then reached its goal on attempt 2, plus one that gave up
    with a corrected path never sent."""
    s = RunStore(tmp_path / "store.sqlite3")
    X1 = np.asarray(TASK.control_points, dtype=float)
    X2 = X1.copy()
    X2[1, 2] += 0.05
    job = {"task": "part_extraction"}
    s.create_run(RUN, cell="c", task="part_extraction", method="proposed", seed=0,
                 noise_sigma=0.0, max_attempts=20, job=job)  # fmt: skip
    for attempt, X, contact in ((1, X1, True), (2, X2, False)):
        traj = _trajectory(X, attempt)
        s.record_trajectory(RUN, attempt, traj["trajectory_id"], traj)
        res = _result(traj, contact)
        s.record_result(RUN, attempt, traj["trajectory_id"], res["outcome"], res)
    s.save_state(RUN, 1, {"X": X2.tolist()})
    s.set_status(RUN, "reached", {"success": True})
    gave_up = "part_extraction-ffff0000"
    s.create_run(gave_up, cell="c", task="part_extraction", method="proposed", seed=0,
                 noise_sigma=0.0, max_attempts=1, job=job)  # fmt: skip
    traj = _trajectory(X1, 1)
    s.record_trajectory(gave_up, 1, f"{gave_up}-a001", {**traj, "trajectory_id": "g-a001"})
    s.save_state(gave_up, 1, {"X": X2.tolist()})
    s.set_status(gave_up, "failed", {"success": False})
    yield s
    s.close()


def _valid(doc: dict[str, Any]) -> None:
    errors = [f"{list(e.absolute_path)}: {e.message}" for e in VALIDATOR.iter_errors(doc)]
    assert not errors, errors
    assert all(len(row) == len(doc["columns"]) for row in doc["rows"])
    assert len(doc["units"]) == len(doc["columns"])


def test_schema_is_a_valid_json_schema() -> None:
    jsonschema.Draft202012Validator.check_schema(SCHEMA)


@pytest.mark.parametrize("what", ["control-points", "dense", "joints"])
@pytest.mark.parametrize("attempt", [None, 1, 2])
def test_every_view_validates_against_the_schema(
    store: RunStore, what: str, attempt: int | None
) -> None:
    doc = export_document(load_path(store, RUN, attempt), what)  # type: ignore[arg-type]
    _valid(doc)
    assert doc["run_id"] == RUN
    assert doc["attempt"] == (attempt or 2)


def test_final_path_is_the_last_state_and_its_executed_samples(store: RunStore) -> None:
    path = load_path(store, RUN[:20])  # a unique prefix is enough
    traj = store.trajectories(RUN)[1]
    np.testing.assert_array_equal(path.control_points, traj["control_points"])
    np.testing.assert_array_equal(path.poses, traj["poses"])
    np.testing.assert_array_equal(path.times, traj["times"])
    assert path.dense_source == "executed" and path.attempt == 2
    assert path.result is not None and path.result["outcome"] == "reached"


def test_dense_quaternions_are_the_absolute_orientation(store: RunStore) -> None:
    path = load_path(store, RUN, 1)
    doc = export_document(path, "dense")
    for row in doc["rows"][:: max(1, len(doc["rows"]) // 7)]:
        q = np.asarray(row[8:12])
        assert abs(np.linalg.norm(q) - 1.0) < 1e-9
        expected = absolute_rotation(row[5:8], path.reference_quat_xyzw)
        np.testing.assert_allclose(quat_xyzw_to_matrix(q), expected, atol=1e-9)


def test_quaternion_signs_are_continuous() -> None:
    poses = np.zeros((50, 6))
    poses[:, 5] = np.linspace(0.0, 2 * np.pi - 0.1, 50)  # past the point where w changes sign
    q = absolute_quaternions(poses, [0.0, 0.0, 0.0, 1.0])
    assert q[0, 3] >= 0
    assert np.all(np.einsum("ij,ij->i", q[1:], q[:-1]) > 0)


def test_joints_of_a_contact_attempt(store: RunStore) -> None:
    doc = export_document(load_path(store, RUN, 1), "joints")
    assert [r[0] for r in doc["rows"]] == ["contact", "result"]
    contact, result = doc["rows"]
    assert contact[1:3] == ["contact", "reset"] and contact[4] == 5
    assert contact[3] > 0 and 0 < contact[5] < 1  # time_s and progress of the contact
    assert contact[6:] == [0.1, -0.2, 0.3, -0.4, 0.5, -0.6]
    assert result[3:6] == [None, None, None]
    assert doc["columns"][6:] == ["q1", "q2", "q3", "q4", "q5", "q6"]


def test_gave_up_run_final_path_is_resampled_and_has_no_joints(store: RunStore) -> None:
    path = load_path(store, "part_extraction-ffff0000")
    assert path.attempt is None and path.dense_source == "resampled"
    _valid(export_document(path, "dense"))
    with pytest.raises(ExportError, match="no joint positions for the final path"):
        export_document(path, "joints")


def test_csv_has_the_documented_header_and_rows(store: RunStore) -> None:
    doc = export_document(load_path(store, RUN), "dense")
    rows = list(csv.reader(io.StringIO(render(doc, "csv"))))
    assert rows[0] == doc["columns"]
    assert len(rows) == len(doc["rows"]) + 1
    assert [float(v) for v in rows[-1]] == doc["rows"][-1]  # repr: floats round-trip exactly


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["nope"], "no run 'nope'"),
        ([RUN, "--attempt", "7"], "has no attempt 7 (attempts 1..2)"),
        (["part_extraction"], "ambiguous"),
    ],
)
def test_errors_are_one_line_and_exit_2(
    store: RunStore, argv: list[str], needle: str, capsys: pytest.CaptureFixture[str]
) -> None:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    assert export_run(parser.parse_args([*argv, "--store", str(store.path)])) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1, err


def test_missing_store_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    assert export_run(parser.parse_args(["r", "--store", str(tmp_path / "none.sqlite3")])) == 2
    assert "no run store" in capsys.readouterr().err
