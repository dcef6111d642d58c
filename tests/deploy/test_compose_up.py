"""docker-compose.yml run for real: build, up, one job through the router from the host, down.

Needs a Docker engine and the two base images (`python:3.11-slim-bookworm`,
`eclipse/zenoh:1.10.2`), present or pullable; skipped with the reason otherwise (CI may have
no engine; `bash ../shared/tools/docker-standins.sh` gives one with local stand-ins for the
images). Runs with each Compose found: v2 (`docker compose`) and v1 (`docker-compose`, as
Debian's 1.29). The project gets a name of its own and the router a free host port, and the
project is always brought down (volumes too), so a failed run leaves nothing behind. The
figures (build, up and ready times, the job's result, the container planner's warm-up and
first correction) are printed and attached to the test report as properties.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import time
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from touchpath.cli.certs import make_certs
from touchpath.cli.services import touchpath_argv
from touchpath.protocol.liveliness import PeerWatcher
from touchpath.protocol.secure import secure_config
from touchpath.protocol.session import free_loopback_port, open_session

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.timeout(1800)]

ROOT = Path(__file__).resolve().parents[2]
BASE_IMAGES = ("python:3.11-slim-bookworm", "eclipse/zenoh:1.10.2")
CELL = "cell1"  # the compose file's default ${CELL}
FIRST_CORRECTION_TARGET_S = 0.1


def _run(argv: list[str], timeout: float, env: dict[str, str] | None = None) -> tuple[int, str]:
    """(exit code, stdout + stderr) of ``argv``; a missing program or a timeout is code -1."""
    try:
        proc = subprocess.run(
            argv,
            cwd=ROOT,
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
            start_new_session=True,
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return -1, str(exc)
    return proc.returncode, proc.stdout + proc.stderr


def _composes() -> list[Any]:
    found = []
    if shutil.which("docker") and _run(["docker", "compose", "version"], 30)[0] == 0:
        found.append(pytest.param(["docker", "compose"], id="compose-v2"))
    if shutil.which("docker-compose"):
        found.append(pytest.param(["docker-compose"], id="docker-compose-v1"))
    return found or [pytest.param(None, id="no-compose")]


def _engine_or_skip() -> None:
    if shutil.which("docker") is None:
        pytest.skip("no docker client on this machine")
    code, out = _run(["docker", "info", "--format", "{{.ServerVersion}}"], 30)
    if code != 0:
        pytest.skip(f"no Docker engine reachable: {out.strip().splitlines()[-1:]}")
    for image in BASE_IMAGES:
        if _run(["docker", "image", "inspect", image], 30)[0] == 0:
            continue
        code, out = _run(["docker", "pull", image], 600)
        if code != 0:
            pytest.skip(
                f"base image {image} is not on the engine and cannot be pulled "
                "(bash ../shared/tools/docker-standins.sh makes local stand-ins)"
            )


def _wait_for_cell(port: int, certs: Path, timeout_s: float) -> list[str]:
    """Wait (on liveliness, through the router, as the cell's monitor) for the planner and the
    executor; the roles missing."""
    config = secure_config(certs, "monitor", CELL, port, connect=[f"tls/127.0.0.1:{port}"])
    with open_session(config) as session:
        watchers = [PeerWatcher(session, CELL, role) for role in ("planner", "executor")]
        try:
            deadline = time.monotonic() + timeout_s
            return [
                w.role for w in watchers if not w.wait_alive(max(0.0, deadline - time.monotonic()))
            ]
        finally:
            for w in watchers:
                w.close()


@pytest.mark.parametrize("compose", _composes())
def test_compose_runs_a_job_through_the_router(
    compose: list[str] | None, record_property: Callable[[str, object], None], tmp_path: Path
) -> None:
    """Build, up (secure: certificates made here, mounted), `touchpath run part_extraction
    --secure CERTS --connect tls/<router> --json` succeeds, down."""
    if compose is None:
        pytest.skip("neither `docker compose` (v2) nor `docker-compose` (v1) is installed")
    _engine_or_skip()
    project = f"touchpath-test-{uuid.uuid4().hex[:8]}"
    port = free_loopback_port()
    certs = tmp_path / "certs"
    make_certs(certs, CELL)
    env = {**os.environ, "ROUTER_PORT": str(port), "TOUCHPATH_CERTS": str(certs)}
    env.pop("ZENOH_CONFIG", None)
    cmd = [*compose, "-p", project, "-f", str(ROOT / "docker-compose.yml")]
    figures: dict[str, object] = {"compose": " ".join(compose), "router_port": port}
    try:
        t0 = time.monotonic()
        code, out = _run([*cmd, "build"], 1200, env)
        figures["build_s"] = round(time.monotonic() - t0, 1)
        assert code == 0, out[-3000:]

        t0 = time.monotonic()
        code, out = _run([*cmd, "up", "-d"], 300, env)
        figures["up_s"] = round(time.monotonic() - t0, 1)
        assert code == 0, out[-3000:]
        missing = _wait_for_cell(port, certs, 120)
        figures["ready_s"] = round(time.monotonic() - t0, 1)
        assert not missing, f"{missing} not up:\n{_run([*cmd, 'logs'], 60, env)[1][-4000:]}"

        t0 = time.monotonic()
        client = touchpath_argv(
            "run", "part_extraction", "--secure", str(certs),
            "--connect", f"tls/127.0.0.1:{port}", "--json",
        )  # fmt: skip
        client_env = {k: v for k, v in env.items() if k != "ZENOH_CONFIG"}
        proc = subprocess.run(
            client, capture_output=True, text=True, timeout=300, env=client_env,
            start_new_session=True,
        )  # fmt: skip
        figures["job_s"] = round(time.monotonic() - t0, 1)
        logs = _run([*cmd, "logs", "planner"], 60, env)[1]
        assert proc.returncode == 0, f"{proc.stderr[-3000:]}\n{logs[-3000:]}"
        summary = json.loads(proc.stdout.strip().splitlines()[-1])
        figures.update(
            success=summary["success"],
            corrections=summary["corrections"],
            attempts=summary["attempts"],
            iteration_seconds=[round(s, 4) for s in summary["iteration_seconds"]],
        )
        warm = re.search(r"optimiser ready in ([0-9.]+) s \((\d+) compiled, (\d+) from", logs)
        assert warm is not None, logs[-3000:]
        figures["warm_up_s"] = float(warm.group(1))
        figures["warm_up_compiled"] = int(warm.group(2))
        assert summary["success"] is True
        assert summary["corrections"] >= 1
        # The image was warmed at build time on this machine: the planner loads, not compiles.
        assert int(warm.group(2)) == 0, warm.group(0)
        assert summary["iteration_seconds"][0] <= FIRST_CORRECTION_TARGET_S, figures
    finally:
        t0 = time.monotonic()
        code, out = _run([*cmd, "down", "-v", "--timeout", "10"], 180, env)
        figures["down_s"] = round(time.monotonic() - t0, 1)
        print(f"\ncompose figures: {json.dumps(figures)}")
        for key, value in figures.items():
            record_property(key, value)
    assert code == 0, out[-3000:]
