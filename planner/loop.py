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

from planner.baseline import IK
from planner.contact import Contact, contacts_from_json, contacts_to_json
from planner.correction import METHODS, correct
from planner.errors import PlannerError
from planner.optimizer import Optimizer
from planner.params import MethodParams

Array = NDArray[np.float64]
Status = Literal["running", "reached", "gave_up", "failed"]
Phase = Literal["follow", "correct"]

__all__ = [
    "AttemptRecord",
    "FollowOutcome",
    "LoopEvent",
    "LoopResult",
    "LoopState",
    "PathFollower",
    "run_correction_loop",
]


class FollowOutcome(NamedTuple):
    """Result of following one path: reached the goal, or stopped on ``contact``.

    ``distance_m``: length of the position path actually travelled (m). Neither reached nor
    a contact means the executor refused or faulted; the loop then stops as "failed".
    """

    reached: bool
    contact: Contact | None
    distance_m: float


class PathFollower(Protocol):
    """Anything that can execute control points X (N, 6) and say what happened."""

    def follow(self, X: Array, attempt: int) -> FollowOutcome: ...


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

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping."""
        return dict(self.__dict__)


@dataclass
class LoopState:
    """Everything the loop needs to continue: control points, taught points (grown by
    insertion), contact history, the next attempt number, the per-attempt history."""

    X: Array
    X_init: Array
    contacts: list[Contact] = field(default_factory=list)
    attempt: int = 1
    history: list[AttemptRecord] = field(default_factory=list)
    status: Status = "running"
    phase: Phase = "follow"  # "correct": a contact is recorded but not yet corrected for
    method: str = "proposed"

    @classmethod
    def start(cls, X_init: Array, method: str = "proposed") -> LoopState:
        """Fresh state following the taught path X_init (N, 6)."""
        X_init = np.array(X_init, dtype=float)
        if X_init.ndim != 2 or X_init.shape[1] != 6 or X_init.shape[0] < 2:
            raise PlannerError(f"X_init must be (N, 6) with N >= 2, got {X_init.shape}")
        if method not in METHODS:
            raise PlannerError(f"unknown method {method!r}; valid: {list(METHODS)}")
        return cls(X=X_init.copy(), X_init=X_init.copy(), method=method)

    @property
    def corrections(self) -> int:
        """Optimisations performed so far."""
        return sum(1 for r in self.history if r.nfev is not None)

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
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> LoopState:
        """Inverse of :meth:`to_dict`."""
        return cls(
            X=np.array(data["X"], dtype=float),
            X_init=np.array(data["X_init"], dtype=float),
            contacts=contacts_from_json(data["contacts"]),
            attempt=int(data["attempt"]),
            history=[AttemptRecord(**r) for r in data["history"]],
            status=data["status"],
            phase=data["phase"],
            method=data["method"],
        )

    def to_json(self) -> str:
        """Exact JSON text of the state."""
        return json.dumps(self.to_dict())

    @classmethod
    def from_json(cls, text: str) -> LoopState:
        """Inverse of :meth:`to_json`."""
        return cls.from_dict(json.loads(text))


class LoopEvent(NamedTuple):
    """Emitted after each step: kind is "followed", "corrected" or "finished"."""

    kind: str
    state: LoopState
    record: AttemptRecord | None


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
) -> LoopResult:
    """Run (or resume, from ``state``) the loop until reached, failed or out of attempts.

    ``X_init`` (N, 6): the taught control points, base frame. When resuming, ``X_init``
    and ``method`` are taken from ``state``. ``max_attempts``: the number of follows allowed
    in all; a contact on the last one is still corrected for, so that ``corrections`` always
    equals the number of contacts.
    """
    if max_attempts < 1:
        raise PlannerError(f"max_attempts must be >= 1, got {max_attempts}")
    st = state if state is not None else LoopState.start(X_init, method)
    emit = on_event if on_event is not None else (lambda _e: None)
    while st.status == "running":
        if st.phase == "follow":
            if st.attempt > max_attempts:
                st.status = "gave_up"
                break
            out = follower.follow(st.X.copy(), st.attempt)
            rec = AttemptRecord(
                attempt=st.attempt,
                reached=bool(out.reached),
                contact=out.contact is not None,
                distance_m=float(out.distance_m),
                n_ctrl=int(st.X.shape[0]),
            )
            st.history.append(rec)
            if out.reached:
                st.status = "reached"
            elif out.contact is None:
                st.status = "failed"
            else:
                st.contacts.append(out.contact)
                st.phase = "correct"
            emit(LoopEvent("followed", st, rec))
            continue
        # phase == "correct": the last record is the follow that produced the contact.
        rep = correct(st.X, st.X_init, st.contacts, params, st.method, ik, optimizer)
        rec = st.history[-1]
        rec.cost_before, rec.cost_after = rep.cost_before, rep.cost_after
        rec.nfev, rec.seconds = rep.nfev, rep.seconds
        rec.inserted, rec.insert_index, rec.e_max = rep.inserted, rep.insert_index, rep.e_max
        st.X, st.X_init = rep.X, rep.X_init
        st.phase = "follow"
        st.attempt += 1
        emit(LoopEvent("corrected", st, rec))
    emit(LoopEvent("finished", st, st.history[-1] if st.history else None))
    return LoopResult(st, st.status == "reached", st.corrections, len(st.history))
