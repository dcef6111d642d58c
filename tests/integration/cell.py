"""Helpers for integration tests: a real cell (simulator + planner processes) and a client
whose progress lines are read as they come, with timestamps."""

from __future__ import annotations

import contextlib
import json
import os
import queue
import signal
import subprocess
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from touchpath.cli.demo import wait_for_cell
from touchpath.cli.services import Service, start, stop_all, touchpath_argv
from touchpath.protocol.session import free_loopback_port


@dataclass
class Cell:
    """A running cell: its services, hub port, store and log folder."""

    name: str
    port: int
    store: Path
    logs: Path
    scene: str
    sim_args: list[str]
    services: dict[str, Service] = field(default_factory=dict)

    def start_sim(self) -> Service:
        """(Re)start the simulator server."""
        argv = touchpath_argv(
            "sim", "--scene", self.scene, "--cell", self.name, "--port", str(self.port),
            *self.sim_args,
        )  # fmt: skip
        self.services["simulator"] = start("simulator", argv, self.logs / "simulator.log")
        return self.services["simulator"]

    def start_planner(self) -> Service:
        """(Re)start the planner service."""
        argv = touchpath_argv(
            "planner", "--cell", self.name, "--port", str(self.port), "--store", str(self.store)
        )
        self.services["planner"] = start("planner", argv, self.logs / "planner.log")
        return self.services["planner"]

    def wait_up(
        self, timeout_s: float = 60.0, roles: tuple[str, ...] = ("executor", "planner")
    ) -> None:
        """Block until the roles are alive (liveliness + heartbeat)."""
        missing = wait_for_cell(self.name, self.port, timeout_s, roles)
        assert not missing, f"{missing} did not come up:\n{self.log_tail()}"

    def log_tail(self, n: int = 30) -> str:
        """The last lines of each service log, for assertion messages."""
        out = []
        for f in sorted(self.logs.glob("*.log")):
            lines = f.read_text(errors="replace").splitlines()[-n:]
            out.append(f"--- {f.name}\n" + "\n".join(lines))
        return "\n".join(out)

    def client(self, *args: str) -> Client:
        """Start `touchpath run ...` against this cell."""
        argv = touchpath_argv("run", *args, "--cell", self.name, "--port", str(self.port))
        return Client(argv)

    def stop(self) -> None:
        """Stop every service (process groups)."""
        stop_all(list(self.services.values()))


def make_cell(tmp_path: Path, scene: str, sim_args: list[str] | None = None) -> Cell:
    """A cell on a free loopback port with its store and logs under ``tmp_path``."""
    return Cell(
        name="it" + str(free_loopback_port()),
        port=free_loopback_port(),
        store=tmp_path / "store.sqlite3",
        logs=tmp_path / "logs",
        scene=scene,
        sim_args=sim_args or [],
    )


class Client:
    """A `touchpath run` process; stderr progress lines queued with arrival times."""

    def __init__(self, argv: list[str]) -> None:
        self.proc = subprocess.Popen(
            argv,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            stdin=subprocess.DEVNULL,
            text=True,
            start_new_session=True,
        )
        self.lines: queue.Queue[tuple[float, str]] = queue.Queue()
        self.seen: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        assert self.proc.stderr is not None
        # finish()'s communicate() reads the same pipe and closes it: the loop ends there.
        with contextlib.suppress(ValueError, OSError):
            for line in self.proc.stderr:
                self.lines.put((time.monotonic(), line.rstrip("\n")))

    def wait_line(self, needle: str, timeout_s: float) -> float:
        """Wait for a progress line containing ``needle``; returns its arrival time."""
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError(f"no line with {needle!r} in {timeout_s} s; saw {self.seen}")
            try:
                at, line = self.lines.get(timeout=left)
            except queue.Empty:
                continue
            self.seen.append(line)
            if needle in line:
                return at

    def finish(self, timeout_s: float) -> tuple[int, dict | None]:
        """Wait for exit; returns (exit code, the JSON summary if one was printed)."""
        out, err = self.proc.communicate(timeout=timeout_s)
        # The stderr reader may still be queueing the last lines when the process has exited,
        # and communicate() reads the same pipe: keep what either of them got.
        self._reader.join(timeout=10.0)
        while not self.lines.empty():
            self.seen.append(self.lines.get()[1])
        self.seen.extend(line for line in (err or "").splitlines() if line)
        js = [ln for ln in out.splitlines() if ln.startswith("{")]
        return self.proc.returncode, (json.loads(js[-1]) if js else None)

    def kill(self) -> None:
        """Kill the client's process group if it still runs."""
        if self.proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait(5.0)
