"""Re-planning in the correction loop (:mod:`touchpath.method.loop`, docs/method.md §9).

A corrected path the executor would refuse (its dry run ``check``) or did refuse (a
``rejected`` follow) is corrected again: :func:`_replan` learns each refusal's failing pose
(the avoided set of :mod:`touchpath.method.guards`), explores the latest contact's rotation
(:mod:`touchpath.method.explore`) and at last shortens the step; :func:`_on_refused` goes back
to the path that last moved. The rest are the follow step's rules of exploration and
insertion at a repeated contact. Each re-plan is reported through ``replanned(record,
detail)`` (the loop's "replanned" event).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from touchpath.method.baseline import IK
from touchpath.method.bracket import bracketed, without_moments
from touchpath.method.contact import Contact
from touchpath.method.correction import CorrectionReport, correct
from touchpath.method.corridor import corridors, paired
from touchpath.method.explore import (
    MAX_MODE,
    MIN_TURN_RAD,
    SIMILAR_COS,
    explored_contacts,
    insert_at_segment,
    rotation_change,
    segment_of,
)
from touchpath.method.guards import departure_floor
from touchpath.method.optimizer import Optimizer
from touchpath.method.params import MethodParams
from touchpath.method.turn_sense import DROP, HeldShape

if TYPE_CHECKING:
    from touchpath.method.loop import AttemptRecord, Checker, Infeasible, LoopState

Array = NDArray[np.float64]

Notify = Callable[["AttemptRecord", str], None]
"""``replanned(record, detail)``: one re-plan made, for the record of the follow it follows."""

__all__ = ["bracketed_now", "cost_contacts"]


def method_explores(st: LoopState) -> bool:
    """Rotation exploration applies to the proposed method (the baseline has no moment)."""
    return st.method == "proposed"


def _next_mode(st: LoopState, index: int, *, group: bool) -> bool:
    """Move contact ``index`` (and, with ``group``, the run of similar contacts before it) to
    the next axis mode; False when it has tried them all."""
    mode = st.axis_modes[index]
    if mode >= MAX_MODE:
        return False
    new = mode + 1
    st.axis_modes[index] = new
    if group:
        seen = st.judged_contacts()  # the moments the cost sees
        k = index - 1
        while k >= 0 and st.axis_modes[k] == mode and _similar(seen[k], seen[k + 1]):
            st.axis_modes[k] = new
            k -= 1
    return True


def _latest_dropped(st: LoopState) -> bool:
    """Whether the newest contact's turn was dropped (it has no axis left to explore)."""
    return len(st.turn_verdicts) == len(st.contacts) and st.turn_verdicts[-1] == DROP


def _latest_paired(st: LoopState, shape: HeldShape | None, params: MethodParams) -> bool:
    """Whether the newest contact is in an opposed pair (docs/method.md section 15): the
    cost sees no turn of it, so none is explored."""
    if shape is None or not st.contacts:
        return False
    pairs = paired(st.judged_contacts(), shape.size_m, 2.0 * params.gamma_p)
    return len(st.contacts) - 1 in pairs


def _bracket_bounds(params: MethodParams) -> tuple[float, float]:
    """(reach m, least turn rad) of a bracket (docs/method.md section 16): contacts at most
    2 b_p apart (h^p (18) is one half at b_p from a contact, 0.3 at 2 b_p with Table 1's a_p
    and b_p), each attitude more than b_psi along the other's turn (h^psi (17) is one half at
    b_psi: a smaller turn is none to the paper's cost)."""
    return 2.0 * params.b_p, params.b_psi


def bracketed_now(
    st: LoopState, params: MethodParams, seen: list[Contact] | None = None
) -> set[int]:
    """Indices of the contacts the cost sees in a bracket (docs/method.md section 16): judged
    on the moments as the cost would see them (turn verdicts applied, each on its
    exploration axis; ``seen``, when the caller has them already); none for the baseline,
    whose cost (29) has no moment."""
    if not method_explores(st) or len(st.contacts) < 2:
        return set()
    if seen is None:
        seen = explored_contacts(st.judged_contacts(), st.axis_modes)
    return bracketed(seen, *_bracket_bounds(params))


def cost_contacts(st: LoopState, params: MethodParams) -> list[Contact]:
    """The contacts as the cost sees them, moments included: turn verdicts applied
    (touchpath.method.turn_sense), each moment on its exploration axis
    (touchpath.method.explore), and the moments of contacts in a bracket set to zero
    (:func:`bracketed_now`). Corridors (section 15) come on top, in the correction."""
    # The verdict first: exploration then moves on from the axis the verdict left.
    seen = explored_contacts(st.judged_contacts(), st.axis_modes)
    return without_moments(seen, bracketed_now(st, params, seen))


def _latest_bracketed(st: LoopState, params: MethodParams) -> bool:
    """Whether the newest contact is in a bracket (docs/method.md section 16): the cost sees
    no turn of it, so none is explored."""
    return len(st.contacts) - 1 in bracketed_now(st, params)


def _similar(a: Contact, b: Contact) -> bool:
    na, nb = np.linalg.norm(a.moment), np.linalg.norm(b.moment)
    if na < 1e-9 or nb < 1e-9:
        return False
    return float(a.moment @ b.moment / (na * nb)) > SIMILAR_COS


def _insert_at_contact(st: LoopState, rec: AttemptRecord) -> None:
    """The newest contact repeats the one before and the last correction left the path where
    it was there (it lacks the freedom to move, e.g. next to the fixed start): give the path
    a control point on the segment that met it (its 6-D neighbour mean, joining X_init as
    4.5's insertion does) before correcting again."""
    seg = segment_of(st.X, st.contacts[-1].position)
    grown = insert_at_segment(st.X, st.X_init, seg)
    if grown is None:
        return
    st.X, st.X_init = grown
    rec.inserted, rec.insert_index = True, seg + 1


def _last_moved(st: LoopState) -> AttemptRecord:
    """The newest record of a follow that moved (its correction's figures go there), else
    the newest record."""
    for r in reversed(st.history):
        if not r.rejected:
            return r
    return st.history[-1]


def _on_refused(st: LoopState, refused: Infeasible, max_replans: int, replanned: Notify) -> None:
    """A path refused before motion: learn its failing pose and re-plan from the last path
    that moved (or end the run when this correction has used up its re-plans). Its
    trajectory id is spent: the correction that follows moves on to the next attempt."""
    rec = _last_moved(st)
    moved_before = not rec.rejected
    used = (rec.replans if moved_before else 0) + 1
    if used > max_replans or st.X_moved is None or not st.contacts:
        st.status = "failed"
        st.reason = f"executor refused the path ({refused.kind}): {refused.reason}"
        return
    st.avoid.add(refused.pose)
    st.replans += 1
    rec.replans = used
    st.X = st.X_moved.copy()
    if st.X_init_moved is not None:
        st.X_init = st.X_init_moved.copy()
    st.phase = "correct"
    replanned(
        rec,
        f"re-plan {used}/{max_replans}: executor refused attempt {st.attempt} before "
        f"moving ({refused.kind})",
    )


def _replan(
    st: LoopState,
    params: MethodParams,
    ik: IK | None,
    optimizer: Optimizer | None,
    checker: Checker | None,
    max_replans: int,
    replanned: Notify,
    shape: HeldShape | None = None,
    taught: Array | None = None,
) -> CorrectionReport | None:
    """Correct ``st.X`` against the contacts, then, while the executor would refuse the
    result, learn from the refusal and correct again (docs/method.md §9):

    1. every refusal adds its failing pose to the avoided set (touchpath.method.guards);
    2. when the refused correction had turned the object, the latest contact's rotation is
       explored (touchpath.method.explore: the other sense, then other axes);
    3. the last two re-plans, if still needed, shorten the step instead: the path moved only
       half, then a quarter of the way from the path that last moved to the optimum.

    Every contact's turn follows its verdict (touchpath.method.turn_sense; all KEEP without
    a shape), contacts that bracket an attitude lose their moments (touchpath.method.bracket,
    section 16; the proposed method only), and with the held object's ``shape`` the
    departure floor, measured on the ``taught`` points (else X_init), and the corridors
    between opposed contacts (touchpath.method.corridor) join the guards (docs/method.md
    sections 13-15).
    Returns the report of the accepted path, or None (``st.reason`` says why) when
    ``max_replans`` re-plans found nothing the executor accepts.
    """
    base = st.X.copy()
    rec = _last_moved(st)

    def run_correct(insertion: bool = True) -> CorrectionReport:
        contacts = cost_contacts(st, params)
        guards = st.avoid.array()
        if shape is not None:
            taught_path = taught if taught is not None else st.X_init
            floor = departure_floor(taught_path, st.contacts, shape.size_m)
            contacts, passage = corridors(contacts, shape.size_m, 2.0 * params.gamma_p)
            guards = np.vstack([guards, floor, passage])
        return correct(
            base, st.X_init, contacts, params, st.method, ik, optimizer,
            guards=guards, insertion=insertion,
        )  # fmt: skip

    def candidate(n: int) -> CorrectionReport:
        # A deterministic function of the state, so a resumed re-plan proposes the same path.
        if n <= max_replans - 2:
            return run_correct()
        full = run_correct(insertion=False)
        if full.X_opt.shape != base.shape:
            return full
        # Shorten the step from the path that moved towards the optimum (no insertion).
        share = 0.5 ** (n - (max_replans - 2))
        X_step = base + share * (full.X_opt - base)
        return replace(full, X=X_step, X_init=st.X_init.copy(), X_opt=X_step, inserted=False)

    n = rec.replans
    rep = candidate(n)
    if checker is None:
        return rep
    while True:
        bad = checker(rep.X, st.attempt + 1)
        if bad is None:
            return rep
        if n >= max_replans:
            st.reason = (
                f"no executable correction after {n} re-plans; last refusal "
                f"({bad.kind}) at sample {bad.sample}: {bad.reason}"
            )
            return None
        n += 1
        st.replans += 1
        rec.replans = n
        st.avoid.add(bad.pose)
        turned = rotation_change(base, rep.X_opt) >= MIN_TURN_RAD
        explored = (
            turned
            and method_explores(st)
            and bool(st.contacts)
            and not _latest_dropped(st)
            and not _latest_paired(st, shape, params)
            and not _latest_bracketed(st, params)
            and _next_mode(st, len(st.contacts) - 1, group=False)
        )
        replanned(
            rec,
            f"re-plan {n}/{max_replans}: executor would refuse ({bad.kind}) at sample "
            f"{bad.sample}" + (", trying another rotation" if explored else ""),
        )
        rep = candidate(n)
