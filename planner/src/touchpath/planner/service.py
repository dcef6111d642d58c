"""`touchpath planner`: the planner service of one cell.

It takes jobs on ``planner/job`` (a query answered at once with a run id), runs them one at a
time on a worker thread against whichever executor serves the cell, and publishes progress on
``planner/events/<run_id>``. Everything it learns goes to the run store before it acts on it.
It announces itself (liveliness ``alive/planner`` and a heartbeat the executor's watchdog
listens to) and watches the executor's presence and heartbeat.

A failing job fails that job, never the service: whatever one run raises (a store gone
read-only or corrupt, an overflow from absurd numbers, a bug) marks that run ``error`` with
the reason in the store (while the store still works), publishes an ``error`` event its client
hears at once, and the worker takes the next job. A job request that fails is refused with
the reason. At most ``MAX_QUEUED_JOBS`` jobs wait; beyond that a request is refused with
"planner busy".

Its Zenoh session follows docs/protocol.md section 1: loopback defaults, any start order.
"""

from __future__ import annotations

import argparse
import logging
import queue
import sqlite3
import threading
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import zenoh

from touchpath.cli.main import one_line
from touchpath.planner.job import JobContext, job_noise, run_job, validate_request
from touchpath.planner.remote import ExecutorLink
from touchpath.planner.run_client import check_task_values
from touchpath.planner.store import RunStore, StoreError, default_store_path
from touchpath.planner.warmup import warm_up
from touchpath.planner.zlink import ZenohExecutorLink
from touchpath.protocol import keys
from touchpath.protocol.liveliness import Presence
from touchpath.protocol.messages import JobEvent, JobReply, JobRequest
from touchpath.protocol.node_loop import Inbox, Sequencer, reliable_put, reply
from touchpath.protocol.session import (
    add_session_arguments,
    config_from_args,
    install_stop_handlers,
    open_session,
    secure_expects_peer,
    secure_problem,
)

log = logging.getLogger("touchpath.planner")

MAX_QUEUED_JOBS = 16
"""Jobs that may wait for the worker (the running one not counted); more are refused."""
MAX_REASON_CHARS = 1000
"""A refusal or error reason is cut to this length (JobReply.reason allows 4096)."""
LOG_LEVELS = ("DEBUG", "INFO", "WARNING", "ERROR", "CRITICAL")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath planner`."""
    parser.add_argument(
        "--store", type=Path, default=None, help="run store file (default $TOUCHPATH_STORE)"
    )
    parser.add_argument("--log-level", type=str.upper, choices=LOG_LEVELS, default="INFO")
    add_session_arguments(parser)


def _reason(exc: BaseException) -> str:
    """One line saying what went wrong, short enough for a JobReply or JobEvent."""
    text = one_line(str(exc))
    if not isinstance(exc, StoreError | ValueError):
        text = f"{type(exc).__name__}: {text}"
    return text[:MAX_REASON_CHARS]


@dataclass(frozen=True)
class QueuedJob:
    """A job accepted and recorded, waiting for the worker."""

    run_id: str
    request: JobRequest


class PlannerNode:
    """The planner service's node: job queries in, runs on a worker, events out."""

    def __init__(
        self,
        session: zenoh.Session,
        cell: str,
        store_path: Path,
        stop: threading.Event,
        *,
        link: ExecutorLink | None = None,
        max_queued: int = MAX_QUEUED_JOBS,
    ) -> None:
        self.session = session
        self.cell = cell
        self.store_path = store_path
        self.stop = stop
        self.sequencer = Sequencer("planner")
        self.store = RunStore(store_path)  # the node thread's connection
        self.jobs: queue.Queue[QueuedJob] = queue.Queue(maxsize=max_queued)
        self.busy_run: str | None = None
        self.inbox = Inbox()
        self._zlink: ZenohExecutorLink | None = None  # the link this node made (and closes)
        if link is None:
            link = self._zlink = ZenohExecutorLink(session, cell, sender="planner")
        self.link: ExecutorLink = link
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
                # An empty payload decodes to no message: answer it (docs/protocol.md section
                # 2) rather than leave the client waiting out its timeout.
                log.warning("refusing a job query without a JobRequest payload")
                try:
                    event.query.reply_err(b"job query needs a JobRequest payload (got none)")
                    event.query.drop()
                except Exception:
                    log.exception("could not answer a job query without payload")
                continue
            try:
                answer = self._accept(event.msg)
            except Exception as exc:  # e.g. the store failed under us: refuse, keep serving
                log.exception("job request failed")
                answer = JobReply(accepted=False, reason=f"planner error: {_reason(exc)}")
            try:
                reply(event.query, answer, self.sequencer)
            except Exception:  # the client may be gone; the next request still gets served
                log.exception("could not answer a job request")

    def _accept(self, request: JobRequest) -> JobReply:
        if self.jobs.full():
            queued = self.jobs.qsize()
            return JobReply(accepted=False, reason=f"planner busy: {queued} jobs queued")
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
                check_task_values(validate_request(original), original.task)  # edited since?
                self.jobs.put_nowait(QueuedJob(row.run_id, original))
                return JobReply(accepted=True, run_id=row.run_id)
            task = validate_request(request)
            check_task_values(task, request.task)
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
            return JobReply(accepted=False, reason=_reason(exc))
        self.jobs.put_nowait(QueuedJob(run_id, request))  # only this thread puts: not full
        return JobReply(accepted=True, run_id=run_id)

    # -- worker thread -------------------------------------------------------------------

    def publish(self, event: JobEvent) -> None:
        """Publish a run's progress event (and keep it in the store's journal)."""
        event = self.sequencer.stamp(event)  # type: ignore[assignment]
        reliable_put(self.session, keys.planner_events(self.cell, event.run_id), event)

    def _work(self) -> None:
        store: RunStore | None = None  # sqlite connections belong to one thread
        try:
            while not self.stop.is_set():
                try:
                    job = self.jobs.get(timeout=0.1)
                except queue.Empty:
                    continue
                self.busy_run = job.run_id
                try:
                    if store is None:
                        store = RunStore(self.store_path)
                    ctx = JobContext(
                        run_id=job.run_id,
                        request=job.request,
                        store=store,
                        link=self.link,
                        publish=self.publish,
                        stop=self.stop,
                    )
                    run_job(ctx)
                except Exception as exc:  # the service outlives one bad run; the run says why
                    log.exception("run %s crashed", job.run_id)
                    self._fail(store, job, exc)
                    if store is not None and isinstance(exc, sqlite3.Error | StoreError):
                        _close_quietly(store)  # the next job opens a fresh connection
                        store = None
                finally:
                    self.busy_run = None
        finally:
            if store is not None:
                store.close()

    def _fail(self, store: RunStore | None, job: QueuedJob, exc: BaseException) -> None:
        """Tell ``job``'s client that its run failed and mark it ``error`` in the store."""
        reason = f"planner error: {_reason(exc)}"
        summary: dict[str, Any] = {
            "run_id": job.run_id,
            "task": job.request.task,
            "method": job.request.method,
            "seed": job.request.seed,
            "success": False,
            "status": "error",
            "error": reason,
        }
        event = JobEvent(run_id=job.run_id, event="error", message=reason, summary=summary)
        try:
            self.publish(event)  # first: the client must hear it even if the store is broken
        except Exception:
            log.exception("run %s: could not publish its error event", job.run_id)
        if store is None:
            return
        try:
            store.set_status(job.run_id, "error", summary)
            store.append_event(job.run_id, event.model_dump(mode="json"))
        except Exception:
            log.exception("run %s: could not record its error in the run store", job.run_id)

    def close(self) -> None:
        """Undeclare everything; the worker's run stays resumable from the store."""
        self.stop.set()
        if self.worker.ident is not None:  # started by serve()
            self.worker.join(timeout=5.0)
        self._queryable.undeclare()
        self.presence.close()
        if self._zlink is not None:
            self._zlink.close()
        self.store.close()


def _close_quietly(store: RunStore) -> None:
    """Close a connection that failed (errors ignored: it is being dropped)."""
    try:
        store.close()
    except sqlite3.Error:
        log.exception("closing the worker's run store connection failed")


def run(args: argparse.Namespace) -> int:
    """Run the planner service until SIGINT/SIGTERM."""
    logging.basicConfig(level=args.log_level, format="%(asctime)s planner %(message)s")
    stop = install_stop_handlers()
    store_path = args.store or default_store_path()
    RunStore(store_path).close()  # an unusable store stops us here, before any work
    # Before the token and the job queryable exist: a planner that is seen corrects at speed.
    warm = warm_up()
    log.info(
        "optimiser ready in %.3f s (%d compiled, %d from the cache; warm correction %.4f s)",
        warm.seconds,
        warm.compiled,
        warm.loaded,
        warm.warm_seconds,
    )
    expect_peer = secure_expects_peer(args)
    with open_session(config_from_args(args, hub=False)) as session:
        problem = secure_problem(session, args, expect_peer)
        if problem is not None:  # --secure, the hub is another node's, and it refused us
            log.error("%s", problem)
            return 2
        node = PlannerNode(session, args.cell, store_path, stop)
        try:
            node.serve()
        finally:
            node.close()
    log.info("planner stopped")
    return 0
