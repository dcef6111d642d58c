"""The correction loop of paper 4.3 (Fig. 3), transport-agnostic and resumable.

follow the path -> on contact: append c to C, correct (optimise, maybe insert) -> follow
again; stop when the goal is reached without contact, or after ``max_attempts`` follows (the
paper gives up after 20, Table 3).

All loop state is one explicit :class:`LoopState`, JSON-serialisable exactly (floats
round-trip through ``json``). ``on_event`` receives it after every step, so a service can
persist it and later pass it back as ``state=`` to resume; since a correction is a
deterministic function of (X, X_init, C, params), a resumed loop ends with the same X as an
uninterrupted one given the same contacts.

Conventions: attempts are numbered from 1 (the attempt number is passed to the follower);
``corrections`` is the number of optimisations performed, equal to the number of contacts
before success.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal, NamedTuple, Protocol

import numpy as np
from numpy.typing import NDArray

from touchpath.method.baseline import IK
from touchpath.method.bracket import without_moments
from touchpath.method.contact import Contact, contacts_from_json, contacts_to_json
from touchpath.method.correction import METHODS
from touchpath.method.errors import PlannerError
from touchpath.method.explore import STUCK_M, moved_near, repeats_earlier, should_reverse
from touchpath.method.guards import AvoidSet
from touchpath.method.optimizer import Optimizer
from touchpath.method.params import MethodParams
from touchpath.method.replan import (
    Notify,
    _insert_at_contact,
    _last_moved,
    _next_mode,
    _on_refused,
    _replan,
    bracketed_now,
    method_explores,
)
from touchpath.method.turn_sense import KEEP, HeldShape, apply_verdicts, turn_verdict

Array = NDArray[np.float64]
Status = Literal["running", "reached", "gave_up", "failed"]
Phase = Literal["follow", "correct"]

__all__ = [
    "MAX_REPLANS",
    "AttemptRecord",
    "FollowOutcome",
    "Infeasible",
    "LoopEvent",
    "LoopResult",
    "LoopState",
    "PathFollower",
    "run_correction_loop",
]


class Infeasible(NamedTuple):
    """An executor's refusal of a path before motion: the failing sample's ``pose`` (6,)
    (base frame, rotation relative to R_ref), its index, the check ``kind`` (``ik``,
    ``singularity``, ``joint_limit``, ``workspace``, ``speed``, ``invalid``) and the reason."""

    pose: Array
    sample: int
    kind: str
    reason: str


class FollowOutcome(NamedTuple):
    """Result of following one path: reached the goal, or stopped on ``contact``.

    ``distance_m``: length of the position path actually travelled (m). ``refused``: the
    executor rejected the path before moving, with what it said (the loop re-plans). None of
    the three means the executor faulted; the loop then stops as "failed".
    """

    reached: bool
    contact: Contact | None
    distance_m: float
    refused: Infeasible | None = None


class PathFollower(Protocol):
    """Anything that can execute control points X (N, 6) and say what happened.

    A follower may also offer ``check(X, attempt) -> Infeasible | None``, a dry run of the
    executor's pre-motion validation (the protocol's ``check``); the loop then checks every
    corrected path before following it.
    """

    def follow(self, X: Array, attempt: int) -> FollowOutcome: ...


Checker = Callable[[Array, int], "Infeasible | None"]

MAX_REPLANS = 5
"""Re-plans allowed per correction before the run ends as "failed" (re-plans are neither
attempts nor corrections)."""


@dataclass
class AttemptRecord:
    """One attempt: the follow, and the correction that came after it (if any)."""

    attempt: int
    reached: bool
    contact: bool
    distance_m: float
    n_ctrl: int
    cost_before: float | None = None
    cost_after: float | None = None
    nfev: int | None = None
    seconds: float | None = None
    inserted: bool = False
    insert_index: int | None = None
    e_max: float | None = None
    turn_share: float | None = None
    """Share of the optimiser's step the correction kept (docs/method.md §17; 1.0 whole)."""
    turned_start: bool = False
    """The correction's optimum came from the start turned about the newest contact's moment
    (docs/method.md §18)."""
    rejected: bool = False
    """The executor refused this path before moving (not counted as an attempt)."""
    replans: int = 0
    """Re-plans made for the correction after this follow."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping."""
        return dict(self.__dict__)


@dataclass
class LoopState:
    """Everything the loop needs to continue: control points, taught points (grown by
    insertion), contact history, the next attempt number, the per-attempt history, and what
    re-planning learnt (refused poses, each contact's rotation-exploration axis mode)."""

    X: Array
    X_init: Array
    contacts: list[Contact] = field(default_factory=list)
    attempt: int = 1
    history: list[AttemptRecord] = field(default_factory=list)
    status: Status = "running"
    phase: Phase = "follow"  # "correct": a contact is recorded but not yet corrected for
    method: str = "proposed"
    avoid: AvoidSet = field(default_factory=AvoidSet)
    axis_modes: list[int] = field(default_factory=list)
    turn_verdicts: list[int] = field(default_factory=list)
    """Per contact, the held object's shape's verdict on its turn (touchpath.method.turn_sense:
    0 keep, 1 reverse, -1 drop); 0 without a shape."""
    replans: int = 0
    reason: str = ""
    """Why the run failed, when it did."""
    X_moved: Array | None = None
    """The last path the arm actually moved along (a refused path falls back to it)."""
    X_init_moved: Array | None = None
    """X_init as it was when X_moved was followed (the two fall back together)."""

    def __post_init__(self) -> None:
        # One axis mode per contact (states built or stored before exploration have none).
        self.axis_modes += [0] * (len(self.contacts) - len(self.axis_modes))
        self.turn_verdicts += [KEEP] * (len(self.contacts) - len(self.turn_verdicts))

    @classmethod
    def start(cls, X_init: Array, method: str = "proposed") -> LoopState:
        """Fresh state following the taught path X_init (N, 6)."""
        X_init = np.array(X_init, dtype=float)
        if X_init.ndim != 2 or X_init.shape[1] != 6 or X_init.shape[0] < 2:
            raise PlannerError(f"X_init must be (N, 6) with N >= 2, got {X_init.shape}")
        if method not in METHODS:
            raise PlannerError(f"unknown method {method!r}; valid: {list(METHODS)}")
        return cls(X=X_init.copy(), X_init=X_init.copy(), method=method)

    def judged_contacts(self) -> list[Contact]:
        """The contacts with their turn verdicts applied: the moments the cost and the
        exploration rules see (touchpath.method.turn_sense.apply_verdicts)."""
        return apply_verdicts(self.contacts, self.turn_verdicts)

    @property
    def corrections(self) -> int:
        """Optimisations performed so far."""
        return sum(1 for r in self.history if r.nfev is not None)

    @property
    def moved_attempts(self) -> int:
        """Follows in which the arm moved (refused paths excluded)."""
        return sum(1 for r in self.history if not r.rejected)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping."""
        return {
            "X": self.X.tolist(),
            "X_init": self.X_init.tolist(),
            "contacts": contacts_to_json(self.contacts),
            "attempt": self.attempt,
            "history": [r.to_dict() for r in self.history],
            "status": self.status,
            "phase": self.phase,
            "method": self.method,
            "avoid": self.avoid.to_list(),
            "axis_modes": self.axis_modes + [0] * (len(self.contacts) - len(self.axis_modes)),
            "turn_verdicts": self.turn_verdicts
            + [KEEP] * (len(self.contacts) - len(self.turn_verdicts)),
            "replans": self.replans,
            "reason": self.reason,
            "X_moved": None if self.X_moved is None else self.X_moved.tolist(),
            "X_init_moved": None if self.X_init_moved is None else self.X_init_moved.tolist(),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> LoopState:
        """Inverse of :meth:`to_dict` (states stored before re-planning existed load too)."""
        moved, moved_init = data.get("X_moved"), data.get("X_init_moved")
        contacts = contacts_from_json(data["contacts"])
        modes = [int(m) for m in data.get("axis_modes", [])]
        return cls(
            X=np.array(data["X"], dtype=float),
            X_init=np.array(data["X_init"], dtype=float),
            contacts=contacts,
            attempt=int(data["attempt"]),
            history=[AttemptRecord(**r) for r in data["history"]],
            status=data["status"],
            phase=data["phase"],
            method=data["method"],
            avoid=AvoidSet.from_list(data.get("avoid")),
            axis_modes=modes,
            turn_verdicts=[int(v) for v in data.get("turn_verdicts", [])],
            replans=int(data.get("replans", 0)),
            reason=str(data.get("reason", "")),
            X_moved=None if moved is None else np.array(moved, dtype=float),
            X_init_moved=None if moved_init is None else np.array(moved_init, dtype=float),
        )

    def to_json(self) -> str:
        """Exact JSON text of the state."""
        return json.dumps(self.to_dict())

    @classmethod
    def from_json(cls, text: str) -> LoopState:
        """Inverse of :meth:`to_json`."""
        return cls.from_dict(json.loads(text))


class LoopEvent(NamedTuple):
    """Emitted after each step: kind is "followed", "replanned", "corrected" or "finished"
    (``detail``: a human line for "replanned")."""

    kind: str
    state: LoopState
    record: AttemptRecord | None
    detail: str = ""


class LoopResult(NamedTuple):
    """Final state, whether the goal was reached, optimisations performed, follows made."""

    state: LoopState
    reached: bool
    corrections: int
    attempts: int


def run_correction_loop(
    X_init: Array,
    params: MethodParams,
    follower: PathFollower,
    method: str = "proposed",
    ik: IK | None = None,
    max_attempts: int = 20,
    on_event: Callable[[LoopEvent], None] | None = None,
    state: LoopState | None = None,
    optimizer: Optimizer | None = None,
    max_replans: int = MAX_REPLANS,
    params_for: Callable[[list[Contact]], MethodParams] | None = None,
    checker: Checker | None = None,
    shape: HeldShape | None = None,
) -> LoopResult:
    """Run (or resume, from ``state``) the loop until reached, failed or out of attempts.

    ``X_init`` (N, 6): the taught control points, base frame. When resuming, ``X_init``
    and ``method`` are taken from ``state``. ``max_attempts``: the number of follows that
    moved the arm allowed in all; a contact on the last one is still corrected for, so that
    ``corrections`` always equals the number of contacts. When the follower offers
    ``check`` (or the executor refuses a path), corrected paths the executor cannot execute
    are re-planned, at most ``max_replans`` times per correction
    (:func:`touchpath.method.replan._replan`).
    ``params_for(contacts)``: parameters derived from the contact history (the ``auto``
    preset), else ``params`` throughout. ``checker``: the dry run to use instead of the
    follower's ``check`` (e.g. the arm's kinematics, then the executor's). ``shape``: the
    held object's shape (the ``auto`` preset with a held object): each contact's turn is
    judged by it (touchpath.method.turn_sense), the path keeps a departure floor near the
    start (touchpath.method.guards.departure_floor), measured on ``X_init`` as given (pass
    the task's taught points when resuming too), and opposed contacts make corridors
    (touchpath.method.corridor); None: none of these. Whatever the shape, contacts that
    bracket an attitude lose their moments in the cost (touchpath.method.bracket).
    """
    if max_attempts < 1:
        raise PlannerError(f"max_attempts must be >= 1, got {max_attempts}")
    st = state if state is not None else LoopState.start(X_init, method)
    taught = np.array(X_init, dtype=float)  # the departure floor's, not grown by insertion
    emit = on_event if on_event is not None else (lambda _e: None)
    if checker is None:
        checker = getattr(follower, "check", None)

    def replanned(rec: AttemptRecord, detail: str) -> None:
        emit(LoopEvent("replanned", st, rec, detail))

    def prm_of() -> MethodParams:
        return params_for(st.contacts) if params_for is not None else params

    while st.status == "running":
        if st.phase == "follow":
            if st.moved_attempts >= max_attempts:
                st.status = "gave_up"
                break
            rec = _follow(st, follower, max_replans, replanned, shape, prm_of)
            emit(LoopEvent("followed", st, rec))
            continue
        prm = prm_of()
        rep = _replan(st, prm, ik, optimizer, checker, max_replans, replanned, shape, taught)
        rec = _last_moved(st)
        if rep is None:
            st.status = "failed"
            emit(LoopEvent("corrected", st, rec))
            break
        rec.cost_before, rec.cost_after = rep.cost_before, rep.cost_after
        rec.nfev, rec.seconds = rep.nfev, rep.seconds
        if rep.inserted:  # else keep a point the repeat rule inserted (_insert_at_contact)
            rec.inserted, rec.insert_index = True, rep.insert_index
        rec.e_max, rec.turn_share = rep.e_max, rep.turn_share
        rec.turned_start = rep.turned_start
        st.X, st.X_init = rep.X, rep.X_init
        st.phase = "follow"
        st.attempt += 1
        emit(LoopEvent("corrected", st, rec))
    emit(LoopEvent("finished", st, st.history[-1] if st.history else None))
    return LoopResult(st, st.status == "reached", st.corrections, st.moved_attempts)


def _turning(st: LoopState, params: MethodParams) -> list[Contact]:
    """The judged contacts (measured axes) with the moments of those the cost sees in a
    bracket (docs/method.md section 16) set to zero: a turn the cost does not ask for says
    nothing about its sense."""
    return without_moments(st.judged_contacts(), bracketed_now(st, params))


def _follow(
    st: LoopState,
    follower: PathFollower,
    max_replans: int,
    replanned: Notify,
    shape: HeldShape | None,
    params_of: Callable[[], MethodParams],
) -> AttemptRecord:
    """Follow ``st.X`` once and record it: reached, faulted, refused (re-plan, _on_refused)
    or stopped on a contact (recorded, its rotation explored or a point inserted where it
    repeats the one before; the correction is next). ``params_of()``: the parameters for
    the contacts so far (the brackets of section 16 take their bounds from them)."""
    out = follower.follow(st.X.copy(), st.attempt)
    rec = AttemptRecord(
        attempt=st.attempt,
        reached=bool(out.reached),
        contact=out.contact is not None,
        distance_m=float(out.distance_m),
        n_ctrl=int(st.X.shape[0]),
        rejected=out.refused is not None,
    )
    st.history.append(rec)
    if out.refused is not None:
        _on_refused(st, out.refused, max_replans, replanned)
    elif out.reached:
        st.status = "reached"
    elif out.contact is None:
        st.status = "failed"
        st.reason = "the executor faulted"
    else:
        previous = st.X_moved
        st.X_moved, st.X_init_moved = st.X.copy(), st.X_init.copy()
        # Judged once, on the path that met the contact, so a resumed run judges alike.
        verdict = KEEP if shape is None else turn_verdict(st.X, out.contact, shape)
        # A new contact starts in its predecessor's axis mode only under the same verdict: a
        # mode learnt on a reversed (or dropped) axis means something else on another.
        same = bool(st.turn_verdicts) and st.turn_verdicts[-1] == verdict
        st.axis_modes.append(st.axis_modes[-1] if st.axis_modes and same else 0)
        st.contacts.append(out.contact)
        st.turn_verdicts.append(verdict)
        if method_explores(st) and should_reverse(_turning(st, params_of()), st.axis_modes):
            _next_mode(st, len(st.contacts) - 1, group=True)
        if (
            previous is not None
            and repeats_earlier(st.contacts)
            and moved_near(previous, st.X, out.contact.position) < STUCK_M
        ):
            _insert_at_contact(st, rec)
        st.phase = "correct"
    return rec
