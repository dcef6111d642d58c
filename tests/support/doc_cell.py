"""A cell of real processes for the doc executor: ``tests/support/doc_executor.py`` as the
executor, the real planner service, and `touchpath run` against a hardware-style task file
(only the fields a planner needs; no scene, no held object)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from touchpath.cli.demo import wait_for_cell
from touchpath.cli.services import Service, start, stop_all, touchpath_argv

DOC_EXECUTOR = Path(__file__).resolve().parent / "doc_executor.py"


def blade_points(length_m: float, spacing_m: float = 0.005) -> list[list[float]]:
    """A thin blade along the TCP's y axis (4 mm along x, 10 mm along z), as points, m."""
    n = round(length_m / spacing_m) + 1
    ys = [-length_m / 2 + i * length_m / (n - 1) for i in range(n)]
    return [[x, y, z] for y in ys for x in (-0.002, 0.002) for z in (-0.005, 0.005)]


def box_points(size_m: Sequence[float], spacing_m: float) -> list[list[float]]:
    """Points on the surface of a TCP-centred box of edge lengths ``size_m``, about
    ``spacing_m`` apart, m."""
    axes = [
        [
            -s / 2 + i * s / max(1, round(s / spacing_m))
            for i in range(max(1, round(s / spacing_m)) + 1)
        ]
        for s in size_m
    ]
    return [
        [x, y, z]
        for x in axes[0]
        for y in axes[1]
        for z in axes[2]
        if any(math.isclose(abs(v), s / 2) for v, s in zip((x, y, z), size_m, strict=True))
    ]


@dataclass
class DocCell:
    """The processes of one test cell and where their logs go."""

    name: str
    port: int
    folder: Path
    services: list[Service] = field(default_factory=list)

    def log_tail(self, n: int = 40) -> str:
        out = []
        for f in sorted(self.folder.glob("*.log")):
            lines = f.read_text(errors="replace").splitlines()[-n:]
            out.append(f"--- {f.name}\n" + "\n".join(lines))
        return "\n".join(out)

    def run(self, task: Path, *args: str, timeout_s: float = 300.0) -> tuple[int, dict[str, Any]]:
        """`touchpath run TASK --json`: exit code and summary."""
        argv = touchpath_argv(
            "run", str(task), "--json", "--cell", self.name, "--port", str(self.port), *args
        )
        proc = subprocess.run(argv, capture_output=True, text=True, timeout=timeout_s)
        js = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
        summary = json.loads(js[-1]) if js else {}
        (self.folder / "client.log").write_text(proc.stderr)
        return proc.returncode, summary


def write_task(
    folder: Path,
    name: str,
    control_points: Sequence[Sequence[float]],
    reference_quat_xyzw: Sequence[float],
    **extra: Any,
) -> Path:
    """A task file with only the required fields (conventions.md "Task files")."""
    folder.mkdir(parents=True, exist_ok=True)
    task = {
        "name": name,
        "reference_quat_xyzw": list(reference_quat_xyzw),
        "control_points": [list(p) for p in control_points],
        "contact_force_threshold_n": 2.0,
        "tcp_speed_m_s": 0.2,
        "max_attempts": 20,
        **extra,
    }
    path = folder / f"{name}.json"
    path.write_text(json.dumps(task, indent=1))
    return path


@contextmanager
def doc_cell(
    folder: Path,
    port: int,
    scene: dict[str, Any],
    executor_flags: Sequence[str] = (),
    planner: bool = True,
) -> Iterator[DocCell]:
    """Start the doc executor on ``scene`` (and the planner service), wait until both are
    alive, yield the cell, stop every process at the end."""
    folder.mkdir(parents=True, exist_ok=True)
    cell = DocCell(name=f"doc{port}", port=port, folder=folder)
    scene_file = folder / "scene.json"
    scene_file.write_text(json.dumps(scene))
    common = ["--cell", cell.name, "--port", str(port)]
    try:
        cell.services.append(
            start(
                "executor",
                [
                    sys.executable,
                    str(DOC_EXECUTOR),
                    "--scene",
                    str(scene_file),
                    *common,
                    *executor_flags,
                ],
                folder / "executor.log",
            )
        )
        roles: tuple[str, ...] = ("executor",)
        if planner:
            argv = touchpath_argv("planner", *common, "--store", str(folder / "store.sqlite3"))
            cell.services.append(start("planner", argv, folder / "planner.log"))
            roles = ("executor", "planner")
        missing = wait_for_cell(cell.name, port, 60.0, roles)
        assert not missing, f"{missing} did not come up:\n{cell.log_tail()}"
        time.sleep(0.2)  # the executor hears the planner's heartbeat before the first path
        yield cell
    finally:
        stop_all(cell.services)
