"""The executor's safety envelope: limits set where the arm is, never widened by a message.

A trajectory carries its own ``contact_force_threshold_n`` and ``max_tcp_speed_m_s``; a
planner (or anyone who can publish on the bus) chooses them. The envelope is configured on the
executor (flags of every executor server, or a JSON file) and
:class:`~touchpath.bridge.node.ExecutorNode`
applies it to every trajectory **before the backend sees it**, so every backend gets it:

* a trajectory longer than ``max_duration_s``, with more than ``max_samples`` samples, with
  a segment faster than ``max_tcp_speed_m_s`` or one that turns the tool faster than
  ``max_tcp_angular_speed_rad_s`` is rejected at once, before any planning or IK
  (Result ``rejected``; a dry-run ``check`` fails with ``reason_kind`` ``invalid`` or
  ``speed``);
* an accepted trajectory reaches the backend with ``contact_force_threshold_n =
  min(its own, max_contact_force_n)`` and ``max_tcp_speed_m_s = min(its own,
  max_tcp_speed_m_s)``: a message may lower a limit, never raise it.

The checks look at the message only (O(samples), no allocation beyond one array of the
segment speeds), so an absurd trajectory costs nothing to refuse.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from touchpath.bridge.checks import Failure, segment_speeds, segment_turn_rates, worst_over
from touchpath.protocol.messages import Trajectory

__all__ = ["DEFAULT_ENVELOPE", "Envelope", "EnvelopeError", "add_envelope_arguments"]


class EnvelopeError(ValueError):
    """An envelope value or file that cannot be used (the message says which)."""


@dataclass(frozen=True)
class Envelope:
    """Executor-side limits (SI units). Every value is finite and > 0.

    ``max_contact_force_n``: the highest contact-force threshold a trajectory may ask for, N
    (the executor uses ``min(trajectory's, this)``). ``max_duration_s``: the longest
    trajectory, s. ``max_samples``: the most samples in one trajectory. ``max_tcp_speed_m_s``:
    the fastest TCP segment speed, m/s. ``max_tcp_angular_speed_rad_s``: the fastest turn of
    the tool between two samples, rad/s (the MuJoCo executor's own limit is the same 2 rad/s).
    """

    max_contact_force_n: float = 50.0
    max_duration_s: float = 120.0
    max_samples: int = 10_000
    max_tcp_speed_m_s: float = 1.0
    max_tcp_angular_speed_rad_s: float = 2.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise EnvelopeError(f"envelope {f.name}: must be a number, got {value!r}")
            if not math.isfinite(value) or value <= 0:
                raise EnvelopeError(f"envelope {f.name}: must be finite and > 0, got {value!r}")
        if self.max_samples < 2 or int(self.max_samples) != self.max_samples:
            raise EnvelopeError(
                f"envelope max_samples: must be an integer >= 2, got {self.max_samples!r}"
            )

    # --- checks ---

    def violation(self, traj: Trajectory) -> Failure | None:
        """The first way ``traj`` leaves the envelope (sample, kind, reason), or None.

        Order: frame, sample count, duration (all ``invalid``), TCP segment speed
        (``speed``).
        """
        n = len(traj.poses)
        if traj.frame != "base":
            # Version 1 has one frame; a pose in another would be followed as if in base.
            return Failure(0, "invalid", f"frame must be 'base', got {traj.frame!r}")
        if n > self.max_samples:
            return Failure(
                self.max_samples,
                "invalid",
                f"outside the executor's envelope: {n} samples, more than the "
                f"{self.max_samples} allowed",
            )
        duration = float(traj.times[-1])
        if duration > self.max_duration_s:
            return Failure(
                n - 1,
                "invalid",
                f"outside the executor's envelope: lasts {duration:.6g} s, longer than the "
                f"{self.max_duration_s:g} s allowed",
            )
        rates = (
            (segment_speeds, self.max_tcp_speed_m_s, "moves at", "m/s"),
            (segment_turn_rates, self.max_tcp_angular_speed_rad_s, "turns the tool at", "rad/s"),
        )
        for per_segment, limit, verb, unit in rates:
            values = per_segment(traj)  # computed only when the checks before it passed
            worst = worst_over(values, limit)
            if worst is not None:
                return Failure(
                    worst,
                    "speed",
                    f"outside the executor's envelope: segment {worst} {verb} "
                    f"{values[worst]:.3f} {unit}, over the {limit:g} {unit} allowed",
                )
        return None

    def apply(self, traj: Trajectory) -> Trajectory:
        """``traj`` with its force threshold and speed limit lowered to the envelope's."""
        threshold = min(float(traj.contact_force_threshold_n), self.max_contact_force_n)
        speed = min(float(traj.max_tcp_speed_m_s), self.max_tcp_speed_m_s)
        if threshold == traj.contact_force_threshold_n and speed == traj.max_tcp_speed_m_s:
            return traj
        return traj.model_copy(
            update={"contact_force_threshold_n": threshold, "max_tcp_speed_m_s": speed}
        )

    # --- configuration ---

    def to_dict(self) -> dict[str, float]:
        """The values by name (the JSON file's format)."""
        return {k: float(v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, values: dict[str, Any], base: Envelope | None = None) -> Envelope:
        """``base`` (default: the defaults) with ``values`` replaced; unknown names refused."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise EnvelopeError(f"envelope: unknown field(s) {unknown}; known: {sorted(known)}")
        merged = {**asdict(base or cls()), **values}
        if "max_samples" in values and isinstance(values["max_samples"], float):
            if not values["max_samples"].is_integer():
                raise EnvelopeError("envelope max_samples: must be an integer")
            merged["max_samples"] = int(values["max_samples"])
        return cls(**merged)

    @classmethod
    def from_file(cls, path: str | Path) -> Envelope:
        """Read a JSON object of envelope values (missing ones keep their defaults)."""
        try:
            data = json.loads(Path(path).read_text())
        except OSError as exc:
            raise EnvelopeError(f"envelope file {path}: {exc.strerror or exc}") from None
        except ValueError as exc:
            raise EnvelopeError(f"envelope file {path}: not JSON: {exc}") from None
        if not isinstance(data, dict):
            raise EnvelopeError(f"envelope file {path}: must hold a JSON object")
        return cls.from_dict(data)

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> Envelope:
        """The envelope of :func:`add_envelope_arguments` flags: the file (if any), then each
        flag given on top of it."""
        base = cls.from_file(args.envelope) if getattr(args, "envelope", None) else cls()
        given = {
            name: getattr(args, name)
            for name in (
                "max_contact_force_n",
                "max_duration_s",
                "max_samples",
                "max_tcp_speed_m_s",
                "max_tcp_angular_speed_rad_s",
            )
            if getattr(args, name, None) is not None
        }
        return cls.from_dict(given, base)

    def describe(self) -> str:
        """One line for logs."""
        return (
            f"force threshold <= {self.max_contact_force_n:g} N, duration <= "
            f"{self.max_duration_s:g} s, <= {self.max_samples} samples, TCP speed <= "
            f"{self.max_tcp_speed_m_s:g} m/s, tool turn <= {self.max_tcp_angular_speed_rad_s:g} "
            "rad/s"
        )


DEFAULT_ENVELOPE = Envelope()


def add_envelope_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of every executor server: ``--envelope FILE`` and one flag per limit."""
    d = DEFAULT_ENVELOPE
    group = parser.add_argument_group(
        "safety envelope (the executor's; a message may only lower it)"
    )
    group.add_argument(
        "--envelope", metavar="FILE", default=None, help="JSON file of the limits below"
    )
    group.add_argument(
        "--max-force",
        dest="max_contact_force_n",
        type=float,
        default=None,
        metavar="N",
        help=f"highest contact-force threshold accepted, N (default {d.max_contact_force_n:g})",
    )
    group.add_argument(
        "--max-duration",
        dest="max_duration_s",
        type=float,
        default=None,
        metavar="S",
        help=f"longest trajectory accepted, s (default {d.max_duration_s:g})",
    )
    group.add_argument(
        "--max-samples",
        dest="max_samples",
        type=int,
        default=None,
        metavar="N",
        help=f"most samples in one trajectory (default {d.max_samples})",
    )
    group.add_argument(
        "--max-tcp-speed",
        dest="max_tcp_speed_m_s",
        type=float,
        default=None,
        metavar="M_S",
        help=f"fastest TCP speed accepted, m/s (default {d.max_tcp_speed_m_s:g})",
    )
    group.add_argument(
        "--max-tcp-angular-speed",
        dest="max_tcp_angular_speed_rad_s",
        type=float,
        default=None,
        metavar="RAD_S",
        help="fastest turn of the tool between two samples, rad/s "
        f"(default {d.max_tcp_angular_speed_rad_s:g})",
    )
