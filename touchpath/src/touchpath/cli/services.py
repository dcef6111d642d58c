"""Starting and stopping the two services (simulator server, planner service) as processes.

Each service runs in a process group of its own, so stopping it reaches every child, and a
Ctrl-C in the terminal goes to the supervisor, which stops the services in order (planner
first, so no new trajectory is sent, then the executor) and waits for them.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO


@dataclass
class Service:
    """A running service process and where its log goes."""

    name: str
    argv: list[str]
    proc: subprocess.Popen[bytes]
    log_path: Path | None = None
    _log: IO[bytes] | None = field(default=None, repr=False)

    @property
    def alive(self) -> bool:
        """The process has not exited."""
        return self.proc.poll() is None


PEER_WAIT_S = 10.0
"""``touchpath run --wait`` for the jobs the demo and the benches start on a cell they have
just seen come up (wait_for_cell): a fresh client on a loaded two-core machine took more than
the interactive 1.8 s to link to peers that were running (3 of 90 jobs of one benchmark)."""


def touchpath_argv(*args: str) -> list[str]:
    """argv running the `touchpath` CLI with this interpreter (no PATH lookup)."""
    return [sys.executable, "-m", "touchpath.cli", *args]


def start(name: str, argv: Sequence[str], log_path: Path | None = None) -> Service:
    """Start ``argv`` in its own process group; output to ``log_path`` or inherited."""
    log = None
    if log_path is not None:
        log_path.parent.mkdir(parents=True, exist_ok=True)
        log = open(log_path, "ab")  # noqa: SIM115 - closed in stop()
    proc = subprocess.Popen(
        list(argv),
        stdout=log,
        stderr=subprocess.STDOUT if log is not None else None,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
    )
    return Service(name, list(argv), proc, log_path, log)


def stop(service: Service, timeout_s: float = 10.0) -> int | None:
    """SIGTERM the service's process group, SIGKILL it after ``timeout_s``; its exit code."""
    if service.alive:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(service.proc.pid, signal.SIGTERM)
        try:
            service.proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            print(f"{service.name} did not stop in {timeout_s:.0f} s: killing it", file=sys.stderr)
            with contextlib.suppress(ProcessLookupError):
                os.killpg(service.proc.pid, signal.SIGKILL)
            service.proc.wait(5.0)
    if service._log is not None:
        service._log.close()
    return service.proc.returncode


def start_cell(
    *,
    scene: str,
    cell: str,
    port: int,
    store: Path | None = None,
    log_dir: Path | None = None,
    extra_sim: Sequence[str] = (),
    secure: Path | None = None,
) -> list[Service]:
    """Start the simulator server (the cell's hub on ``port``) and the planner service;
    with ``secure`` (a `touchpath certs` folder) both use mutual TLS and access control."""
    common = ["--cell", cell, "--port", str(port)]
    if secure is not None:
        common += ["--secure", str(secure)]
    sim = start(
        "simulator",
        touchpath_argv("sim", "--scene", scene, *common, *extra_sim),
        None if log_dir is None else log_dir / "simulator.log",
    )
    planner_args = ["planner", *common]
    if store is not None:
        planner_args += ["--store", str(store)]
    planner = start(
        "planner",
        touchpath_argv(*planner_args),
        None if log_dir is None else log_dir / "planner.log",
    )
    return [sim, planner]


def stop_all(services: Sequence[Service]) -> None:
    """Stop the services, the last started first."""
    for service in reversed(services):
        stop(service)


def supervise(services: Sequence[Service], stop_flag: threading.Event) -> int:
    """Wait until ``stop_flag`` is set or a service exits; then stop all. Exit code."""
    try:
        while not stop_flag.wait(0.2):
            for s in services:
                if not s.alive:
                    print(f"{s.name} exited with code {s.proc.returncode}", file=sys.stderr)
                    return s.proc.returncode or 1
    finally:
        stop_all(services)
    return 0
