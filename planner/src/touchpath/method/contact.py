"""Contact information c_i = (x^c, F^c) of (2)-(4), plus the joint angles the baseline needs."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from touchpath.method.errors import PlannerError

__all__ = ["Contact", "contacts_from_json", "contacts_to_json"]

Array = NDArray[np.float64]


def _vector(value: Any, name: str, length: int | None) -> Array:
    a = np.array(value, dtype=float).reshape(-1)
    if length is not None and a.shape != (length,):
        raise PlannerError(f"{name} must have {length} components, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise PlannerError(f"{name} must be finite, got {a}")
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Contact:
    """One contact event.

    ``pose`` (6,): TCP pose x^c = [p^c, r^c] at contact, base frame, r^c relative to R_ref.
    ``wrench`` (6,): F^c = [f^c, n^c], N and N·m, exerted by the environment on the held
    object, base frame, moment about the TCP (the obstacle lies towards -f^c).
    ``joint_positions`` (n,) rad or None: the arm's joints at contact (baseline (29)).
    """

    pose: Array
    wrench: Array
    joint_positions: Array | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "pose", _vector(self.pose, "pose", 6))
        object.__setattr__(self, "wrench", _vector(self.wrench, "wrench", 6))
        if self.joint_positions is not None:
            q = _vector(self.joint_positions, "joint_positions", None)
            object.__setattr__(self, "joint_positions", q)

    @property
    def position(self) -> Array:
        """p^c (3,), m."""
        return self.pose[:3]

    @property
    def rotvec(self) -> Array:
        """r^c (3,), rad."""
        return self.pose[3:]

    @property
    def force(self) -> Array:
        """f^c (3,), N."""
        return self.wrench[:3]

    @property
    def moment(self) -> Array:
        """n^c (3,), N·m about the TCP."""
        return self.wrench[3:]

    def with_moment(self, moment: Array) -> Contact:
        """The same contact (pose, force, joints) with moment ``moment`` (3,), N·m about the
        TCP: how the cost is shown a moment other than the measured one."""
        return Contact(self.pose, np.concatenate([self.force, moment]), self.joint_positions)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping; floats round-trip exactly through ``json``."""
        q = None if self.joint_positions is None else self.joint_positions.tolist()
        return {"pose": self.pose.tolist(), "wrench": self.wrench.tolist(), "joint_positions": q}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Contact:
        """Inverse of :meth:`to_dict`."""
        return cls(data["pose"], data["wrench"], data.get("joint_positions"))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Contact):
            return NotImplemented
        same_q = (self.joint_positions is None and other.joint_positions is None) or (
            self.joint_positions is not None
            and other.joint_positions is not None
            and np.array_equal(self.joint_positions, other.joint_positions)
        )
        return (
            np.array_equal(self.pose, other.pose)
            and np.array_equal(self.wrench, other.wrench)
            and same_q
        )

    __hash__ = None  # type: ignore[assignment]


def without_short_levers(contacts: Sequence[Contact], min_lever_m: float) -> list[Contact]:
    """The contacts as the cost sees them when moments of short lever arm are left out: a
    contact whose moment's lever arm |n^c| / |f^c| (m) is below ``min_lever_m`` keeps its
    force and loses its moment (so it gives no orientation term, docs/method.md section 11).
    The force then passes within ``min_lever_m`` of the TCP: a turn by psi moves the touching
    point by only about lever * psi while it sweeps the far end of the object by its size
    times psi, so turning cannot free it and is likely to strike something new. Contacts
    without a force keep their moment; ``min_lever_m <= 0`` returns them all unchanged."""
    if min_lever_m <= 0:
        return list(contacts)
    out = []
    for c in contacts:
        f = float(np.linalg.norm(c.force))
        if f > 1e-9 and float(np.linalg.norm(c.moment)) < min_lever_m * f:
            c = c.with_moment(np.zeros(3))
        out.append(c)
    return out


def contacts_to_json(contacts: Sequence[Contact]) -> list[dict[str, Any]]:
    """A contact history as a JSON-ready list."""
    return [c.to_dict() for c in contacts]


def contacts_from_json(data: Sequence[Mapping[str, Any]]) -> list[Contact]:
    """Inverse of :func:`contacts_to_json`."""
    return [Contact.from_dict(d) for d in data]
