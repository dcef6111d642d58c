"""Followers and checkers for the re-planning tests (tests/method/test_replan*.py): a
kinematic executor behind a dry run that refuses a forbidden ball, or refuses everything,
or rejects before motion."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from touchpath.bench.kinematic_executor import KinematicExecutor
from touchpath.bench.kinematic_scenes import wall_scene
from touchpath.method.contact import Contact
from touchpath.method.correction import correct
from touchpath.method.loop import (
    FollowOutcome,
    Infeasible,
)
from touchpath.method.params import preset
from touchpath.method.spline import sample_for_execution

Array = NDArray[np.float64]
PE = preset("part_extraction")
NEW_KEYS = ("avoid", "axis_modes", "replans", "reason", "X_moved")


class _StopError(Exception):
    """Raised from on_event to interrupt a loop."""


def _samples(ex: KinematicExecutor, X: Array) -> Array:
    """The poses the executor would follow along X (as the kinematic executor samples)."""
    poses, _ = sample_for_execution(X, ex.step_m, ex.speed_m_s)
    return poses


def _first_contact(ex: KinematicExecutor, X0: Array) -> Contact:
    c = ex.follow(X0, 1).contact
    assert c is not None
    ex.followed.clear()
    return c


def _ball_on_first_correction(radius: float = 0.03) -> tuple[Array, float]:
    """A forbidden ball (centre, radius m) around the top of the wall scene's first
    (unguarded) correction, which lifts the path over the wall."""
    X0, ex = wall_scene()
    rep = correct(X0, X0, [_first_contact(ex, X0)], PE)
    poses = _samples(ex, rep.X)
    return poses[int(np.argmax(poses[:, 2])), :3].copy(), radius


class CheckingFollower:
    """The kinematic executor with a dry run that refuses any path whose samples enter a
    forbidden ball (as a singular region in joint space would); records every call."""

    def __init__(self, ex: KinematicExecutor, centre: Array, radius: float) -> None:
        self.ex, self.centre, self.radius = ex, centre, radius
        self.followed: list[Array] = []
        self.checked: list[Array] = []

    def refusal(self, X: Array) -> Infeasible | None:
        """What the dry run says of X: the first sample inside the ball, or None."""
        poses = _samples(self.ex, X)
        inside = np.linalg.norm(poses[:, :3] - self.centre, axis=1) < self.radius
        if not inside.any():
            return None
        k = int(np.argmax(inside))
        return Infeasible(poses[k].copy(), k, "singularity", f"wrist singular at sample {k}")

    def check(self, X: Array, attempt: int) -> Infeasible | None:
        self.checked.append(np.array(X))
        return self.refusal(X)

    def follow(self, X: Array, attempt: int) -> FollowOutcome:
        self.followed.append(np.array(X))
        return self.ex.follow(X, attempt)


class RefuseAllChecks:
    """A dry run that refuses every path it is asked about (at its middle sample)."""

    def __init__(self, ex: KinematicExecutor, kind: str = "joint_limit") -> None:
        self.ex, self.kind = ex, kind
        self.followed: list[Array] = []
        self.checked: list[Array] = []

    def check(self, X: Array, attempt: int) -> Infeasible | None:
        self.checked.append(np.array(X))
        poses = _samples(self.ex, X)
        k = len(poses) // 2
        return Infeasible(poses[k].copy(), k, self.kind, "joint 5 at its limit")

    def follow(self, X: Array, attempt: int) -> FollowOutcome:
        self.followed.append(np.array(X))
        return self.ex.follow(X, attempt)


class RejectingFollower:
    """A follower without a dry run whose executor rejects some attempts before moving
    (``refused``), and otherwise moves; stops the test after ``limit`` follows."""

    def __init__(self, ex: KinematicExecutor, reject: Any, limit: int = 40) -> None:
        self.ex, self.reject, self.limit = ex, reject, limit
        self.calls: list[tuple[int, Array, Infeasible | None]] = []

    def follow(self, X: Array, attempt: int) -> FollowOutcome:
        if len(self.calls) >= self.limit:
            raise RuntimeError(f"{self.limit} follows: the loop does not stop re-planning")
        if self.reject(attempt):
            poses = _samples(self.ex, X)
            k = len(poses) // 2
            bad = Infeasible(poses[k].copy(), k, "ik", "unreachable at the middle")
            self.calls.append((attempt, np.array(X), bad))
            return FollowOutcome(False, None, 0.0, bad)
        self.calls.append((attempt, np.array(X), None))
        return self.ex.follow(X, attempt)
