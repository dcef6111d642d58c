"""The ``auto`` preset: method parameters for a cell nobody tuned (ours, docs/method.md §10).

Table 1 gives three hand-picked sets, one per paper task. The widths in them are lengths of
the cell: how far across the force a contact's cost reaches (sigma_p), how far along it the
path must move to clear it (gamma_p, beta_p), how near the contact h^p counts as "in the
vicinity" (b_p), which control points a contact concerns (d_r). For a new task they follow
from one length, the held object's diameter D = 2 L (L its bounding radius about the TCP, m):

    sigma_p = clip(0.35 D, 0.03, 0.15)     gamma_p = beta_p = clip(0.5 D, 0.05, 0.10)
    b_p     = clip(0.4 D, 0.04, 0.10)      d_r     = clip(D, 0.05, 0.30)
    min_lever_m = 0.25 L

so a contact's cost is about as wide as the object that touched (a wide cost on a small part sends
the path far away; the paper's part box used 0.5 m), the path clears a contact by about half the
object, and a contact concerns the control points within one object length. (The first rule used the
radius L in place of D: measured on the generalization scenes it made steps too short to reach past
an edge; docs/method.md section 10.) The weights are Table 1(c)'s (part extraction: orientation on,
moderate shape terms) with the orientation weight of W at Table 1(b)'s 0.5, between the two tasks
that turn the object. A contact whose force passes within L / 4 of the TCP gives no orientation term
(``min_lever_m``, docs/method.md section 11): turning about it cannot free the object. This needs L
from the held object: L estimated from the lever arms themselves, or the default size, keeps every
moment.

With the held object's own size, each correction takes a fraction of these lengths (D times
:func:`step_scale`): a quarter at first, doubled by every contact that pushes back the way its
predecessor did, up to the full widths (docs/method.md section 12).

L comes from the task's ``held_object`` when it is given; a hardware cell may give none,
and then L is estimated from the contacts themselves: the median lever arm |n| / |f| of the
contacts with a force (the moment about the TCP is r x f, so |n| / |f| is the distance from
the TCP to the force's line of action, at most the object's reach), and the widths follow
from that L itself (D = L): on the doc executor's gap case the diameter rule, applied to this
estimate, fails where the estimate as it is passes. Before any contact, and without either,
L = 0.10 m (also used as it is).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np

from touchpath.method.contact import Contact
from touchpath.method.errors import PlannerError
from touchpath.method.params import MethodParams

__all__ = [
    "DEFAULT_SIZE_M",
    "FIRST_STEP_FRACTION",
    "SAME_FORCE_COS",
    "STEP_GROWTH",
    "auto_params",
    "geom_extent_m",
    "size_from_contacts",
    "step_scale",
]

DEFAULT_SIZE_M = 0.10
FORCE_EPS_N = 1e-6


def geom_extent_m(geom_type: str, size: Sequence[float], pos: Sequence[float]) -> float:
    """Bounding radius about the TCP (m) of one held primitive (MuJoCo sizes: box half-sizes,
    cylinder/capsule radius and half-length, sphere radius) at offset ``pos`` (m)."""
    s = np.asarray(size, dtype=float)
    if geom_type == "box":
        r = float(np.linalg.norm(s))
    elif geom_type == "cylinder":
        r = float(np.hypot(s[0], s[1]))
    elif geom_type == "capsule":
        r = float(s[1] + s[0])  # the tip of a cap is the farthest point
    else:
        r = float(s[0])
    return float(np.linalg.norm(np.asarray(pos, dtype=float))) + r


def size_from_contacts(contacts: Sequence[Contact]) -> float | None:
    """Median lever arm |n| / |f| (m) of the contacts with a force, or None without any."""
    arms = [
        float(np.linalg.norm(c.moment) / np.linalg.norm(c.force))
        for c in contacts
        if np.linalg.norm(c.force) > FORCE_EPS_N
    ]
    return float(np.median(arms)) if arms else None


MIN_LEVER_FRACTION = 0.25
"""A moment whose lever arm is below this fraction of L gives no orientation term
(MethodParams.min_lever_m, docs/method.md section 11)."""


FIRST_STEP_FRACTION = 0.25
"""The first corrections' widths, as a fraction of the full ones (docs/method.md section 12)."""
STEP_GROWTH = 2.0
"""Each repeated contact multiplies the widths by this, up to the full ones."""
SAME_FORCE_COS = 0.8
"""A contact "repeats" its predecessor when their forces point within about 37 degrees."""


def step_scale(contacts: Sequence[Contact]) -> float:
    """The fraction (0, 1] of the full widths that the contact history asks for (ours,
    docs/method.md section 12): FIRST_STEP_FRACTION, times STEP_GROWTH for every contact
    whose force points the way its predecessor's did (cosine > SAME_FORCE_COS; base frame),
    at most 1.

    The full widths reach past an edge the size of the held object, and a gap the object
    must fit with a few centimetres to spare is much narrower: the first step is short, and
    every time the cell pushes back the same way again the step doubles."""
    repeats = 0
    for prev, new in itertools.pairwise(contacts):
        fp, fn = float(np.linalg.norm(prev.force)), float(np.linalg.norm(new.force))
        if (
            fp > FORCE_EPS_N
            and fn > FORCE_EPS_N
            and float(prev.force @ new.force) > (SAME_FORCE_COS * fp * fn)
        ):
            repeats += 1
    return float(min(1.0, FIRST_STEP_FRACTION * STEP_GROWTH**repeats))


def auto_params(
    size_m: float | None, *, measured: bool = True, scale: float = 1.0, **overrides: Any
) -> MethodParams:
    """The ``auto`` parameters for a held object of bounding radius ``size_m`` (m; None:
    DEFAULT_SIZE_M), with field overrides applied (module docstring). ``measured``: the size is the
    object's own (the task's held object); False when it was estimated from the contacts' lever
    arms, which then keeps every moment (``min_lever_m`` = 0), as does an unknown size.
    ``scale`` in (0, 1]: the fraction of the widths' length D that this correction uses (the
    held object's step schedule, :func:`step_scale`); the clips still apply."""
    if not (np.isfinite(scale) and 0.0 < scale <= 1.0):
        raise PlannerError(f"scale must be in (0, 1], got {scale}")
    known = size_m is not None and bool(np.isfinite(size_m)) and size_m > 0
    L = float(size_m) if known and size_m is not None else DEFAULT_SIZE_M
    own = known and measured  # the held object's own size, not an estimate or a guess
    # Widths from the held object's diameter; an estimate from lever arms (or the default
    # size) is used as it is (docs/method.md section 10).
    D = (2.0 * L if own else L) * scale
    clear = float(np.clip(0.5 * D, 0.05, 0.10))
    base = MethodParams(
        alpha=(1, 10, 10, 5),
        beta_p=clear,
        gamma_p=clear,
        sigma_p=float(np.clip(0.35 * D, 0.03, 0.15)),
        a_v=5.0,
        b_v=np.pi / 12,
        a_psi=20.0,
        b_psi=0.1,
        a_p=10.0,
        b_p=float(np.clip(0.4 * D, 0.04, 0.10)),
        w1_p=1.0,
        w1_o=1.0,
        w_p=20.0,
        w_o=0.5,
        d_r=float(np.clip(D, 0.05, 0.30)),
        d_g=0.01,
        # The rule needs a size that is not itself made of lever arms (contacts) or a guess.
        min_lever_m=MIN_LEVER_FRACTION * L if own else 0.0,
        # Sections 17 and 18 (the turn limit, the start turned about the moment) are for
        # Table 1's presets: on the auto scenes each lost runs.
        limit_turn_step=False,
        moment_start=False,
    )
    return base.replace(**overrides) if overrides else base
