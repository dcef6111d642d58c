"""The planner service survives its jobs: a crashing job fails that run, never the service.

The service runs in this process (``PlannerNode`` on a real Zenoh session, loopback) with a
fake link to a kinematic mock executor; the clients are real `touchpath run` processes.
Every wait is on a message, an exit or a log line, with a timeout.
"""

from __future__ import annotations

import json
import queue
import sqlite3
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.integration import cell
from touchpath.bridge.mock import KinematicMockExecutor
from touchpath.cli.services import touchpath_argv
from touchpath.planner.local_link import LocalLink
from touchpath.planner.service import MAX_QUEUED_JOBS, PlannerNode, QueuedJob
from touchpath.planner.store import RunStore
from touchpath.protocol import keys
from touchpath.protocol.codec import decode
from touchpath.protocol.liveliness import Presence
from touchpath.protocol.messages import JobEvent, JobRequest, Trajectory
from touchpath.protocol.session import free_loopback_port, make_config, open_session

from .test_job import WALL_TASK, _wall

pytestmark = pytest.mark.timeout(120)


class Client(cell.Client):
    """A `touchpath run` process whose every stderr line is in ``seen`` once it exits."""

    def finish(self, timeout_s: float) -> tuple[int, dict | None]:
        """Wait for exit and for the last stderr line; (exit code, JSON summary or None)."""
        # Not communicate(): it reads stderr too, taking lines from under the reader thread.
        code = self.proc.wait(timeout_s)
        assert self.proc.stdout is not None
        out = self.proc.stdout.read()  # small: the JSON summary or the table
        self._reader.join(timeout=10)
        while not self.lines.empty():
            self.seen.append(self.lines.get()[1])
        js = [ln for ln in out.splitlines() if ln.startswith("{")]
        return code, (json.loads(js[-1]) if js else None)


class CrashingLink(LocalLink):
    """A LocalLink whose next ``send_trajectory`` raises ``crash`` (once), noting when."""

    def __init__(self, executor: KinematicMockExecutor) -> None:
        super().__init__(executor)
        self.crash: Exception | None = None
        self.crashed_at: float | None = None

    def send_trajectory(self, trajectory: Trajectory) -> None:
        """Raise the armed exception once, else execute as LocalLink does."""
        if self.crash is not None:
            exc, self.crash = self.crash, None
            self.crashed_at = time.monotonic()
            raise exc
        super().send_trajectory(trajectory)


@dataclass
class Service:
    """An in-process planner service with its cell, port, store, link and event log."""

    cell: str
    port: int
    store: Path
    node: PlannerNode
    link: CrashingLink
    events: queue.Queue[JobEvent]
    task_file: Path

    def run_store(self) -> RunStore:
        """A connection of the calling thread to the service's run store."""
        return RunStore(self.store)

    def wait_event(self, run_id: str, kinds: tuple[str, ...], timeout_s: float) -> JobEvent:
        """The next event of ``run_id`` whose kind is in ``kinds``, within ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError(f"no {kinds} event for {run_id} in {timeout_s} s")
            try:
                ev = self.events.get(timeout=left)
            except queue.Empty:
                continue
            if ev.run_id == run_id and ev.event in kinds:
                return ev

    def client(self, *args: str) -> Client:
        """A real `touchpath run ...` process against this service."""
        argv = touchpath_argv("run", *args, "--cell", self.cell, "--port", str(self.port))
        return Client(argv)


def _task_file(folder: Path, **changes: object) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "task.json").write_text(json.dumps({**WALL_TASK, **changes}))
    (folder / "scene.xml").write_text("<mujoco/>")  # the mock executor does not read it
    return folder / "task.json"


@pytest.fixture
def service(tmp_path: Path) -> Iterator[Service]:
    """A planner service (worker and job queryable running) and an executor's presence."""
    port = free_loopback_port()
    name = f"svc{port}"
    events: queue.Queue[JobEvent] = queue.Queue()
    with open_session(make_config(port=port)) as session:
        link = CrashingLink(KinematicMockExecutor(boxes=[_wall()]))
        stop = threading.Event()
        made: queue.Queue[PlannerNode] = queue.Queue()

        def serve() -> None:
            # The node's store connection belongs to the thread that serves, as in `run`.
            node = PlannerNode(session, name, tmp_path / "store.sqlite3", stop, link=link)
            made.put(node)
            try:
                node.serve()
            finally:
                node.close()

        sub = session.declare_subscriber(
            keys.planner_events_all(name),
            lambda s: events.put(decode(s.payload.to_bytes(), JobEvent)),
        )
        executor = Presence(session, name, "executor")  # the client looks for one
        server = threading.Thread(target=serve, name="planner-node", daemon=True)
        server.start()
        try:
            node = made.get(timeout=30)
            yield Service(name, port, node.store_path, node, link, events, _task_file(tmp_path))
        finally:
            stop.set()
            server.join(timeout=10)
            executor.close()
            sub.undeclare()


def test_crashing_job_fails_its_run_and_the_next_job_succeeds(service: Service) -> None:
    """A job that raises mid-run is marked error with the reason; its waiting client hears
    it within 2 s and exits 1 with the reason; the next job on the same service succeeds."""
    service.link.crash = OverflowError("cannot convert float infinity to integer")
    doomed = service.client(str(service.task_file), "--json")
    try:
        heard = doomed.wait_line("[error]", timeout_s=60)
        code, summary = doomed.finish(timeout_s=30)
    finally:
        doomed.kill()
    assert service.link.crashed_at is not None
    latency = heard - service.link.crashed_at
    print(f"job crash -> client heard it: {latency * 1000:.1f} ms")
    assert latency < 2.0, latency
    assert code == 1, doomed.seen
    assert summary is not None and summary["success"] is False
    assert "OverflowError: cannot convert float infinity" in summary["error"]
    assert any("OverflowError" in line for line in doomed.seen)

    after = service.client(str(service.task_file), "--json")
    try:
        code, ok = after.finish(timeout_s=90)
    finally:
        after.kill()
    assert code == 0, after.seen
    assert ok is not None and ok["success"] is True

    with RunStore(service.store, readonly=True) as store:
        rows = {r.run_id: r for r in store.list_runs()}
        failed = rows[summary["run_id"]]
        assert failed.status == "error"
        assert failed.summary is not None and "OverflowError" in failed.summary["error"]
        assert store.events(failed.run_id)[-1]["event"] == "error"
        assert rows[ok["run_id"]].status == "reached"


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_a_1e300_coordinate_fails_its_run_not_the_worker(service: Service) -> None:
    """A job whose task overflows the planner (1e300, let past the request checks, as a
    resumed run of an edited task file would be) ends in error; the worker takes the next."""
    points = [list(p) for p in WALL_TASK["control_points"]]  # type: ignore[union-attr]
    points[1][0] = 1e300
    huge = _task_file(service.task_file.parent / "huge", control_points=points)
    bad = JobRequest(task=str(huge))
    good = JobRequest(task=str(service.task_file))
    node = service.node
    with service.run_store() as store:
        for run_id, request in (("huge-1", bad), ("good-1", good)):
            store.create_run(
                run_id, cell=service.cell, task=request.task, method="proposed", seed=0,
                noise_sigma=0.0, max_attempts=20, job=request.model_dump(mode="json"),
            )  # fmt: skip
            node.jobs.put(QueuedJob(run_id, request))
    error = service.wait_event("huge-1", ("error", "reached", "failed"), timeout_s=60)
    assert error.event == "error" and "OverflowError" in error.message, error
    reached = service.wait_event("good-1", ("error", "reached", "failed"), timeout_s=60)
    assert reached.event == "reached", reached
    assert node.worker.is_alive()
    with RunStore(service.store, readonly=True) as store:
        assert store.get_run("huge-1").status == "error"
        assert store.get_run("good-1").status == "reached"


def test_job_queue_is_bounded(tmp_path: Path) -> None:
    """With MAX_QUEUED_JOBS jobs waiting, the next request is refused as 'planner busy'."""
    port = free_loopback_port()
    task = str(_task_file(tmp_path))
    with open_session(make_config(port=port)) as session:
        stop = threading.Event()
        link = LocalLink(KinematicMockExecutor())
        node = PlannerNode(session, f"q{port}", tmp_path / "s.sqlite3", stop, link=link)
        try:
            # The worker is not started: every accepted job stays queued.
            replies = [node._accept(JobRequest(task=task)) for _ in range(MAX_QUEUED_JOBS)]
            assert all(r.accepted for r in replies), [r.reason for r in replies]
            refused = node._accept(JobRequest(task=task))
            assert not refused.accepted
            assert refused.reason == f"planner busy: {MAX_QUEUED_JOBS} jobs queued"
            assert node.jobs.qsize() == MAX_QUEUED_JOBS
            assert len(node.store.list_runs()) == MAX_QUEUED_JOBS  # no run made for it
        finally:
            node.close()


def test_failing_job_request_is_refused_and_the_node_keeps_serving(service: Service) -> None:
    """A job request whose handling raises (the store failing under the node) gets a refusal
    with the reason, and the next request is served."""
    node = service.node
    original = node.store.create_run

    def broken(*args: object, **kwargs: object) -> None:
        node.store.create_run = original  # type: ignore[method-assign]
        raise sqlite3.OperationalError("disk I/O error")

    node.store.create_run = broken  # type: ignore[method-assign]
    refused = service.client(str(service.task_file))
    try:
        code, _ = refused.finish(timeout_s=60)
    finally:
        refused.kill()
    assert code == 2, refused.seen
    assert any("planner error: OperationalError: disk I/O error" in s for s in refused.seen)
    served = service.client(str(service.task_file), "--json")
    try:
        code, summary = served.finish(timeout_s=90)
    finally:
        served.kill()
    assert code == 0 and summary is not None and summary["success"], served.seen
