"""`touchpath planner`: the planner service of one cell.

It takes jobs on ``planner/job`` (a query answered at once with a run id), runs them one at a
time on a worker thread against whichever executor serves the cell, and publishes progress on
``planner/events/<run_id>``. Everything it learns goes to the run store before it acts on it.
It announces itself (liveliness ``alive/planner`` and a heartbeat the executor's watchdog
listens to) and watches the executor's presence and heartbeat.

Its Zenoh session follows docs/protocol.md section 1: loopback defaults, any start order.
"""

from __future__ import annotations

import argparse
import logging
import queue
import threading
import uuid
from dataclasses import dataclass
from pathlib import Path

import zenoh

from planner.job import JobContext, job_noise, run_job, validate_request
from planner.store import RunStore, StoreError, default_store_path
from planner.warmup import warm_up
from planner.zlink import ZenohExecutorLink
from protocol import keys
from protocol.liveliness import Presence
from protocol.messages import JobEvent, JobReply, JobRequest
from protocol.node import Inbox, Sequencer, reliable_put, reply
from protocol.session import (
    add_session_arguments,
    config_from_args,
    install_stop_handlers,
    open_session,
)

log = logging.getLogger("touchpath.planner")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath planner`."""
    parser.add_argument(
        "--store", type=Path, default=None, help="run store file (default $TOUCHPATH_STORE)"
    )
    parser.add_argument("--log-level", default="INFO")
    add_session_arguments(parser)


@dataclass(frozen=True)
class QueuedJob:
    """A job accepted and recorded, waiting for the worker."""

    run_id: str
    request: JobRequest


class PlannerNode:
    """The planner service's node: job queries in, runs on a worker, events out."""

    def __init__(
        self, session: zenoh.Session, cell: str, store_path: Path, stop: threading.Event
    ) -> None:
        self.session = session
        self.cell = cell
        self.store_path = store_path
        self.stop = stop
        self.sequencer = Sequencer("planner")
        self.store = RunStore(store_path)  # the node thread's connection
        self.jobs: queue.Queue[QueuedJob] = queue.Queue()
        self.busy_run: str | None = None
        self.inbox = Inbox()
        self.link = ZenohExecutorLink(session, cell, sender="planner")
        self._queryable = session.declare_queryable(
            keys.planner_job(cell), self.inbox.queryable("job", JobRequest)
        )
        self.presence = Presence(session, cell, "planner")
        self.worker = threading.Thread(target=self._work, name="planner-worker", daemon=True)

    # -- node thread ---------------------------------------------------------------------

    def serve(self) -> None:
        """Answer job queries until ``stop`` is set."""
        self.worker.start()
        log.info("planner on cell %s, store %s", self.cell, self.store_path)
        while not self.stop.is_set():
            event = self.inbox.get(timeout=0.1)
            if event is None or event.query is None:
                continue
            if not isinstance(event.msg, JobRequest):
                continue
            answer = self._accept(event.msg)
            reply(event.query, answer, self.sequencer)

    def _accept(self, request: JobRequest) -> JobReply:
        try:
            if request.resume_run_id:
                row = self.store.get_run(request.resume_run_id)
                if row.status != "running" and row.status != "interrupted":
                    return JobReply(accepted=False, reason=f"run {row.run_id} is {row.status}")
                if self.busy_run == row.run_id or any(
                    j.run_id == row.run_id for j in list(self.jobs.queue)
                ):
                    return JobReply(accepted=False, reason=f"run {row.run_id} is already active")
                original = JobRequest.model_validate(row.job)
                self.jobs.put(QueuedJob(row.run_id, original))
                return JobReply(accepted=True, run_id=row.run_id)
            task = validate_request(request)
            run_id = f"{task.name}-{uuid.uuid4().hex[:8]}"
            self.store.create_run(
                run_id,
                cell=self.cell,
                task=request.task,
                method=request.method,
                seed=request.seed,
                noise_sigma=job_noise(request, task),
                max_attempts=request.max_attempts,
                job=request.model_dump(mode="json"),
            )
        except (StoreError, ValueError) as exc:
            return JobReply(accepted=False, reason=str(exc))
        self.jobs.put(QueuedJob(run_id, request))
        return JobReply(accepted=True, run_id=run_id)

    # -- worker thread -------------------------------------------------------------------

    def publish(self, event: JobEvent) -> None:
        """Publish a run's progress event (and keep it in the store's journal)."""
        event = self.sequencer.stamp(event)  # type: ignore[assignment]
        reliable_put(self.session, keys.planner_events(self.cell, event.run_id), event)

    def _work(self) -> None:
        store = RunStore(self.store_path)  # sqlite connections belong to one thread
        try:
            while not self.stop.is_set():
                try:
                    job = self.jobs.get(timeout=0.1)
                except queue.Empty:
                    continue
                self.busy_run = job.run_id
                ctx = JobContext(
                    run_id=job.run_id,
                    request=job.request,
                    store=store,
                    link=self.link,
                    publish=self.publish,
                    stop=self.stop,
                )
                try:
                    run_job(ctx)
                except Exception:  # the service outlives one bad run; the run says why
                    log.exception("run %s crashed", job.run_id)
                finally:
                    self.busy_run = None
        finally:
            store.close()

    def close(self) -> None:
        """Undeclare everything; the worker's run stays resumable from the store."""
        self.stop.set()
        self.worker.join(timeout=5.0)
        self._queryable.undeclare()
        self.presence.close()
        self.link.close()
        self.store.close()


def run(args: argparse.Namespace) -> int:
    """Run the planner service until SIGINT/SIGTERM."""
    logging.basicConfig(level=args.log_level, format="%(asctime)s planner %(message)s")
    stop = install_stop_handlers()
    store_path = args.store or default_store_path()
    # Before the token and the job queryable exist: a planner that is seen corrects at speed.
    warm = warm_up()
    log.info(
        "optimiser ready in %.3f s (%d compiled, %d from the cache; warm correction %.4f s)",
        warm.seconds,
        warm.compiled,
        warm.loaded,
        warm.warm_seconds,
    )
    with open_session(config_from_args(args, hub=False)) as session:
        node = PlannerNode(session, args.cell, store_path, stop)
        try:
            node.serve()
        finally:
            node.close()
    log.info("planner stopped")
    return 0
