"""`touchpath export` and `touchpath play` on a finished paper-task run, real processes."""

from __future__ import annotations

import csv
import io
import json
import subprocess
from collections.abc import Iterator
from pathlib import Path

import jsonschema
import pytest

from touchpath.cli.services import touchpath_argv

from .cell import Cell, make_cell

pytestmark = [pytest.mark.integration, pytest.mark.timeout(300)]

ROOT = Path(__file__).resolve().parents[2]
VALIDATOR = jsonschema.Draft202012Validator(
    json.loads((ROOT / "docs" / "export.schema.json").read_text())
)
FIRST_CORRECTION_TARGET_S = 0.1


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Cell, dict]]:
    """A cell (simulator + freshly started planner) and the summary of one part-extraction
    run through `touchpath run`, as `make demo` does it."""
    cell = make_cell(tmp_path_factory.mktemp("export"), "part_extraction")
    try:
        cell.start_sim()
        cell.start_planner()
        cell.wait_up()
        client = cell.client("part_extraction", "--json")
        try:
            code, summary = client.finish(timeout_s=180)
        finally:
            client.kill()
        assert code == 0 and summary is not None, f"{client.seen}\n{cell.log_tail()}"
        yield cell, summary
    finally:
        cell.stop()


def _cli(cell: Cell, *args: str, session: bool = False) -> subprocess.CompletedProcess[str]:
    argv = touchpath_argv(*args, "--store", str(cell.store))
    if session:
        argv += ["--cell", cell.name, "--port", str(cell.port)]
    return subprocess.run(argv, capture_output=True, text=True, timeout=120, start_new_session=True)


def test_first_correction_of_a_fresh_planner_is_warm(finished: tuple[Cell, dict]) -> None:
    """The planner warmed its optimiser before it said it was ready: the first correction of
    its first run costs no compilation (7 s) or cache load (0.4 s)."""
    cell, summary = finished
    seconds = summary["iteration_seconds"]
    assert summary["corrections"] >= 1
    assert seconds[0] <= FIRST_CORRECTION_TARGET_S, (seconds, cell.log_tail())
    assert "optimiser ready" in (cell.logs / "planner.log").read_text()


@pytest.mark.parametrize("what", ["control-points", "dense", "joints"])
def test_export_each_view_as_json_and_csv(finished: tuple[Cell, dict], what: str) -> None:
    """Each view of the final path exports as schema-valid JSON and as the same table in CSV."""
    cell, summary = finished
    run_id = summary["run_id"]
    js = _cli(cell, "export", run_id, "--what", what, "--format", "json")
    assert js.returncode == 0, js.stderr
    doc = json.loads(js.stdout)
    errors = [f"{list(e.absolute_path)}: {e.message}" for e in VALIDATOR.iter_errors(doc)]
    assert not errors, errors
    assert doc["run_id"] == run_id and doc["path"] == "final" and doc["outcome"] == "reached"
    assert doc["attempt"] == summary["attempts"]
    out = cell.store.parent / f"{what}.csv"
    sv = _cli(cell, "export", run_id[:-2], "--what", what, "--format", "csv", "--out", str(out))
    assert sv.returncode == 0, sv.stderr
    rows = list(csv.reader(io.StringIO(out.read_text())))
    assert rows[0] == doc["columns"]
    assert len(rows) - 1 == len(doc["rows"])
    if what == "control-points":
        assert len(doc["rows"]) == summary["n_control_points"]
    if what == "joints":
        assert [r[0] for r in doc["rows"]] == ["result"]  # reached: the goal's joints


def test_export_unknown_run_or_attempt_exits_2(finished: tuple[Cell, dict]) -> None:
    cell, summary = finished
    for args in (["no-such-run"], [summary["run_id"], "--attempt", "99"]):
        proc = _cli(cell, "export", *args)
        assert proc.returncode == 2, proc
        assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("touchpath export: ")


def test_play_final_path_is_collision_free(finished: tuple[Cell, dict]) -> None:
    """The stored final path, replayed once on the executor, reaches its goal (exit 0)."""
    cell, summary = finished
    proc = _cli(cell, "play", summary["run_id"], "--json", session=True)
    assert proc.returncode == 0, f"{proc.stderr}\n{cell.log_tail()}"
    report = json.loads(proc.stdout.strip().splitlines()[-1])
    assert report["collision_free"] is True and report["outcome"] == "reached"
    assert report["distance_m"] == pytest.approx(summary["distances_m"][-1], abs=1e-3)


def test_play_taught_path_touches_and_exits_1(finished: tuple[Cell, dict]) -> None:
    """Attempt 1 (the taught path, which touched in the run) touches again when replayed."""
    cell, summary = finished
    proc = _cli(cell, "play", summary["run_id"], "--attempt", "1", "--json", session=True)
    assert proc.returncode == 1, f"{proc.stderr}\n{cell.log_tail()}"
    report = json.loads(proc.stdout.strip().splitlines()[-1])
    assert report["outcome"] == "contact" and report["contact"] is not None


def test_play_without_executor_exits_2(finished: tuple[Cell, dict]) -> None:
    """No executor on the cell: one line and exit 2 after --wait seconds."""
    cell, summary = finished
    argv = touchpath_argv(
        "play", summary["run_id"], "--store", str(cell.store), "--wait", "1",
        "--cell", cell.name + "x", "--port", str(cell.port),
    )  # fmt: skip
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "no executor on cell" in proc.stderr
