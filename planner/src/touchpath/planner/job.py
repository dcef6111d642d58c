"""One planner job: load the task, run (or resume) the correction loop against the cell's
executor, persist every step, publish progress, and write the run's summary.

Ordering, so that a planner killed at any instant loses nothing: the trajectory is stored before it
is sent, the result before the loop sees it (``touchpath.planner.remote``), and the loop state after
every step (here). A resumed run starts from the newest stored state; an attempt whose result is
already stored is replayed, not re-executed.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from touchpath.method.auto_params import (
    auto_params,
    geom_extent_m,
    size_from_contacts,
    step_scale,
)
from touchpath.method.contact import Contact
from touchpath.method.dh_ik import DHArm, PathIK
from touchpath.method.errors import PlannerError
from touchpath.method.kinematic_check import KinematicCheck
from touchpath.method.loop import Checker, Infeasible, LoopEvent, LoopState, run_correction_loop
from touchpath.method.optimizer import make_optimizer
from touchpath.method.params import AUTO, MethodParams, preset
from touchpath.method.spline import path_length
from touchpath.method.turn_sense import HeldShape, shape_of
from touchpath.method.workspace import PLANNING_MARGIN_M, Workspace, WorkspaceGuard
from touchpath.planner.remote import (
    ExecutorLink,
    ExecutorRefusedError,
    RemoteFollower,
    RunStoppedError,
    SceneSetup,
)
from touchpath.planner.store import RunStore
from touchpath.protocol.messages import JobEvent, JobRequest
from touchpath.scenes.task import TaskError, TaskSpec, load_task

log = logging.getLogger(__name__)

Publish = Callable[[JobEvent], None]


@dataclass
class JobContext:
    """Everything a job needs from the service: its run, store, link and event sink."""

    run_id: str
    request: JobRequest
    store: RunStore
    link: ExecutorLink
    publish: Publish
    stop: threading.Event


def validate_request(request: JobRequest) -> TaskSpec:
    """Check a job before accepting it: the task loads and its parameters are valid."""
    try:
        task = load_task(request.task)
    except TaskError as exc:
        raise ValueError(str(exc)) from exc
    task_params(task)
    return task


def task_params(task: TaskSpec) -> MethodParams:
    """The task's preset with its overrides applied; ``auto`` sized by its held object, at the
    full widths (validation and the optimiser's choice; an ``auto`` task's corrections take
    their parameters from :func:`contact_params`)."""
    try:
        if task.params == AUTO:
            return auto_params(held_size_m(task), **dict(task.param_overrides))
        return preset(task.params, **dict(task.param_overrides))
    except (PlannerError, TypeError) as exc:
        raise ValueError(f"task {task.name}: bad parameters: {exc}") from exc


def held_size_m(task: TaskSpec) -> float | None:
    """Bounding radius (m) of the task's held object about the TCP, None if it gives none."""
    geoms = task.held_object or []
    if not geoms:
        return None
    return max(geom_extent_m(g.type, g.size, g.pos) for g in geoms)


def contact_params(task: TaskSpec) -> Callable[[list[Contact]], MethodParams] | None:
    """For an ``auto`` task, the parameters of each correction from the contact history
    (touchpath.method.auto_params): with a held object, its size and the step schedule
    (step_scale); without one, the contacts' lever arms. None for a named preset."""
    if task.params != AUTO:
        return None
    overrides = dict(task.param_overrides)
    held = held_size_m(task)
    if held is None:

        def from_levers(contacts: list[Contact]) -> MethodParams:
            return auto_params(size_from_contacts(contacts), measured=False, **overrides)

        return from_levers

    def stepped(contacts: list[Contact]) -> MethodParams:
        return auto_params(held, scale=step_scale(contacts), **overrides)

    return stepped


def held_shape(task: TaskSpec) -> HeldShape | None:
    """The held object's shape for an ``auto`` task that gives one (its turns are judged by
    it, its path keeps a departure floor and corridors between opposed contacts,
    docs/method.md sections 13-15); None otherwise, and for Table 1's presets (the paper's
    cost)."""
    if task.params != AUTO or not task.held_object:
        return None
    return shape_of(
        [(g.type, g.size, g.pos, g.quat_xyzw) for g in task.held_object], task.reference_quat_xyzw
    )


def job_noise(request: JobRequest, task: TaskSpec) -> float:
    """The run's wrench noise sigma (N, N·m): the request's, or the task's Table 3 level."""
    return float(request.noise_sigma if request.noise_sigma is not None else task.noise_sigma)


def summarise(task: TaskSpec, request: JobRequest, run_id: str, state: LoopState) -> dict[str, Any]:
    """The run summary printed by `touchpath run --json` (Table 2's columns per run)."""
    seconds = [float(r.seconds) for r in state.history if r.seconds is not None]
    X_taught = np.asarray(task.control_points, dtype=float)
    return {
        "task": task.name,
        "method": request.method,
        "seed": request.seed,
        "noise": job_noise(request, task),
        "success": state.status == "reached",
        "status": state.status,
        "corrections": state.corrections,
        "attempts": state.moved_attempts,
        "replans": state.replans,
        "refused": sum(1 for r in state.history if r.rejected),
        "iteration_seconds": seconds,
        "total_planning_seconds": float(sum(seconds)),
        "path_length_m": path_length(state.X),
        "initial_path_length_m": path_length(X_taught),
        "n_control_points": int(state.X.shape[0]),
        "distances_m": [float(r.distance_m) for r in state.history],
        "run_id": run_id,
        **({"reason": state.reason} if state.reason else {}),
    }


class _Progress:
    """Turns loop events into stored states and published JobEvents."""

    def __init__(self, ctx: JobContext) -> None:
        self.ctx = ctx
        self.step = 0
        self.n_contacts = 0  # last known, for events that carry no loop state

    def event(
        self, kind: str, *, state: LoopState | None = None, message: str = "", **kw: Any
    ) -> None:
        if state is not None:
            self.n_contacts = len(state.contacts)
        n = self.n_contacts
        attempt = state.history[-1].attempt if state is not None and state.history else 0
        ev = JobEvent(
            run_id=self.ctx.run_id,
            event=kind,  # type: ignore[arg-type]
            attempt=kw.pop("attempt", attempt),
            n_contacts=n,
            message=message,
            **kw,
        )
        self.ctx.store.append_event(self.ctx.run_id, ev.model_dump(mode="json"))
        self.ctx.publish(ev)

    def notify(self, kind: str, message: str, attempt: int = 0) -> None:
        self.event(kind, message=message, attempt=attempt)

    def on_loop(self, ev: LoopEvent) -> None:
        self.step += 1
        self.ctx.store.save_state(self.ctx.run_id, self.step, ev.state.to_dict())
        rec = ev.record
        if rec is None or ev.kind == "finished":
            return
        if ev.kind == "followed":
            if rec.contact:
                c: Contact = ev.state.contacts[-1]
                f = np.linalg.norm(c.force)
                self.event(
                    "contact",
                    state=ev.state,
                    distance_m=rec.distance_m,
                    message=f"|f| {f:.2f} N at {np.round(c.position, 3).tolist()}",
                )
            elif rec.reached:
                pass  # the final "reached" event carries the summary
        elif ev.kind == "replanned":
            self.event("replanned", state=ev.state, message=ev.detail)
        elif ev.kind == "corrected" and rec.nfev is not None:
            self.event(
                "corrected",
                state=ev.state,
                cost_before=rec.cost_before,
                cost_after=rec.cost_after,
                optimisation_s=rec.seconds,
                message=(
                    f"nfev {rec.nfev}"
                    + (", control point inserted" if rec.inserted else "")
                    + (
                        ", optimum from the start turned about the moment"
                        if rec.turned_start
                        else ""
                    )
                    + (
                        f", step cut to {100 * rec.turn_share:.0f} % by the turn limit"
                        if rec.turn_share is not None and rec.turn_share < 1.0
                        else ""
                    )
                ),
            )


def run_job(ctx: JobContext) -> dict[str, Any] | None:
    """Run or resume the job in ``ctx`` to its end; returns the summary (None if stopped)."""
    progress = _Progress(ctx)
    request = ctx.request
    try:
        task = validate_request(request)
        params = task_params(task)
        stored = ctx.store.latest_state(ctx.run_id)
        state = LoopState.from_dict(stored) if stored is not None else None
        if state is not None:
            progress.step = len(ctx.store.states(ctx.run_id))
            progress.n_contacts = len(state.contacts)
            progress.notify(
                "info", f"resuming at attempt {state.attempt}, {len(state.contacts)} contacts"
            )
        else:
            progress.notify("accepted", f"task {task.name}, method {request.method}")
        noise = job_noise(request, task)
        follower = RemoteFollower(
            link=ctx.link,
            store=ctx.store,
            run_id=ctx.run_id,
            reference_quat_xyzw=list(task.reference_quat_xyzw),
            tcp_speed_m_s=task.tcp_speed_m_s,
            contact_force_threshold_n=task.contact_force_threshold_n,
            scene=SceneSetup(request.task, request.seed, noise),
            notify=progress.notify,
            stop=ctx.stop,
        )
        follower.wait_for_executor()
        ik = _baseline_ik(ctx, task) if request.method == "baseline" else None
        checker = _checker(ctx, task, follower)
        guard = _workspace_guard(ctx, params, request.method)
        result = run_correction_loop(
            np.asarray(task.control_points, dtype=float),
            params,
            follower,
            method=request.method,
            ik=ik,
            max_attempts=request.max_attempts,
            on_event=progress.on_loop,
            state=state,
            optimizer=guard,
            params_for=contact_params(task),
            checker=checker,
            shape=held_shape(task),
        )
    except RunStoppedError as exc:
        ctx.store.set_status(ctx.run_id, "interrupted")
        log.info("run %s interrupted: %s", ctx.run_id, exc)
        return None
    except (ExecutorRefusedError, PlannerError, ValueError) as exc:
        failed = _error_summary(ctx, request, str(exc))
        ctx.store.set_status(ctx.run_id, "error", failed)
        progress.event("error", message=str(exc), summary=failed)
        return None
    summary = summarise(task, request, ctx.run_id, result.state)
    status = "reached" if result.reached else "failed"
    ctx.store.set_status(ctx.run_id, status, summary)
    message = (
        f"collision-free after {summary['corrections']} corrections"
        if result.reached
        else f"gave up after {summary['attempts']} attempts ({result.state.status})"
        + (f": {result.state.reason}" if result.state.reason else "")
    )
    progress.event(
        "reached" if result.reached else "failed",
        state=result.state,
        message=message,
        summary=summary,
    )
    return summary


def _error_summary(ctx: JobContext, request: JobRequest, error: str) -> dict[str, Any]:
    """The run summary of a run that ended in an error, with what it did until then."""
    stored = ctx.store.latest_state(ctx.run_id)
    try:
        task = load_task(request.task)
    except TaskError:
        return {"run_id": ctx.run_id, "task": request.task, "success": False, "error": error}
    state = (
        LoopState.from_dict(stored)
        if stored is not None
        else LoopState.start(np.asarray(task.control_points, dtype=float), request.method)
    )
    summary = summarise(task, request, ctx.run_id, state)
    summary.update(success=False, status="error", error=error)
    return summary


def _workspace_guard(ctx: JobContext, params: MethodParams, method: str) -> WorkspaceGuard | None:
    """Keep corrected paths inside the executor's published workspace
    (touchpath.method.workspace)."""
    info = ctx.link.info(timeout_s=5.0)
    if info is None or info.workspace is None:
        return None
    w = info.workspace
    center = (float(w.center[0]), float(w.center[1]), float(w.center[2]))
    ws = Workspace(center, w.radius_m, w.z_min_m, margin_m=PLANNING_MARGIN_M)
    return WorkspaceGuard(ws, inner=make_optimizer(params, method))  # the baseline's: Python


def _checker(ctx: JobContext, task: TaskSpec, follower: RemoteFollower) -> Checker | None:
    """The dry run before each corrected path: the executor's own ``check`` when it offers
    one (it knows its limits best); else the arm's DH kinematics when the executor shares
    them (touchpath.method.kinematic_check); else none (a refusal after sending still re-plans)."""
    info = ctx.link.info(timeout_s=5.0)
    if info is None:
        return None
    if "check" in info.features:
        return follower.check
    if not info.dh:
        return None
    kin = KinematicCheck(np.asarray(info.dh), np.asarray(info.joint_limits),
                         task.reference_quat_xyzw)  # fmt: skip

    def check(X: np.ndarray, attempt: int) -> Infeasible | None:
        if kin.q_start is None:
            kin.set_branch(X[0], _start_joints(ctx))
        return kin(X, attempt)

    return check


def _start_joints(ctx: JobContext) -> list[np.ndarray]:
    """Joints the executor reported at the start pose: after a contact it homes there."""
    out = []
    for res in ctx.store.results(ctx.run_id):
        if res.get("outcome") == "contact" and res.get("homing") in ("retrace", "reset"):
            out.append(np.asarray(res["final_joint_positions"], dtype=float))
    return out


def _baseline_ik(ctx: JobContext, task: TaskSpec) -> Callable[[np.ndarray], np.ndarray]:
    """IK for the baseline's joint-space cost, from the DH table the executor publishes."""
    info = ctx.link.info(timeout_s=5.0)
    if info is None or not info.dh:
        raise ValueError("the baseline needs the executor's DH table (ExecutorInfo.dh), none given")
    arm = DHArm(np.asarray(info.dh, dtype=float), np.asarray(task.reference_quat_xyzw))
    holder: dict[str, PathIK] = {}

    def ik(poses: np.ndarray) -> np.ndarray:
        # Seeded from the first contact's measured joints: the executor's own configuration
        # branch, so joint distances to the contacts are meaningful.
        if "ik" not in holder:
            seed = _first_contact_joints(ctx)
            holder["ik"] = PathIK(arm, seed)
        return holder["ik"](poses)

    return ik


def _first_contact_joints(ctx: JobContext) -> np.ndarray:
    for res in ctx.store.results(ctx.run_id):
        contact = res.get("contact")
        if contact:
            return np.asarray(contact["joint_positions"], dtype=float)
    raise ValueError("baseline IK needs a contact's joint positions; none recorded yet")
