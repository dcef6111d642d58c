"""The one interface every executor backend implements (MuJoCo simulator, real arm, mock).

:class:`touchpath.bridge.node.ExecutorNode` serves any :class:`Executor` over the protocol, so a
backend never touches Zenoh: it validates, moves, senses and reports. Threading contract:
``execute`` and ``home`` run on the node's worker thread, one at a time; ``stop`` and
``state`` may be called from any thread at any moment and must be safe and quick.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable

from touchpath.protocol.messages import (
    CheckReply,
    Command,
    CommandReply,
    ExecutorInfo,
    ExecutorState,
    Result,
    Trajectory,
)


class Executor(ABC):
    """A robot arm (real or simulated) that follows sampled TCP paths and reports contact.

    State machine reported by :meth:`state` (see docs/protocol.md)::

        idle --execute--> executing --goal--> idle
                          executing --contact--> homing --> idle
                          executing --stop()--> stopped --home()--> homing --> idle
                          any --hardware error--> fault --home()/reset--> idle
    """

    @abstractmethod
    def info(self) -> ExecutorInfo:
        """Static description: robot, dof, joint limits (rad), speed limit (m/s), DH, features."""

    @abstractmethod
    def configure(self, cmd: Command) -> CommandReply:
        """Apply a configuration command (``reset_scene`` with scene/seed/noise_sigma).

        Return ``ok=False`` with a reason for an action or option the backend does not
        support; never raise for a bad request.
        """

    @abstractmethod
    def execute(self, traj: Trajectory, should_stop: Callable[[], bool]) -> Result:
        """Follow ``traj`` and return how it ended; blocks until the arm is still again.

        1. Validate first (workspace, reachability, joint limits, speed against both
           ``traj.max_tcp_speed_m_s`` and the robot's own limit). If invalid, return outcome
           ``rejected`` with a reason and **do not move**.
        2. Follow the samples at their ``times``. Poll ``should_stop()`` at least every 10 ms of
           motion; when it turns True, halt and return outcome ``fault`` (the node fills in the
           reason) with ``homing="none"``.
        3. When ``|f| > traj.contact_force_threshold_n``: halt, record a
           :class:`~touchpath.protocol.messages.ContactReport` (pose, wrench in base frame at the
           TCP exerted by the environment on the object, joint positions, progress), return to
           the start pose (retrace the executed part backwards, or reset a simulation) and
           return outcome ``contact`` saying how it homed.
        4. At the last sample: return outcome ``reached`` (no homing).

        The returned Result's header is filled in by the node; its ids must match ``traj``.
        """

    def check(self, traj: Trajectory) -> CheckReply | None:
        """Dry run: every validation :meth:`execute` makes before motion, **without moving**.

        Return :meth:`CheckReply.passed` or :meth:`CheckReply.failed` with the first failing
        sample, or None when the backend offers no dry run (the default). A backend that
        implements it lists ``check`` in ``info().features``. Called on the node's check
        thread, possibly while :meth:`execute` runs: it must not touch the motion state.
        """
        return None

    @abstractmethod
    def home(self) -> None:
        """Return to the start pose of the last trajectory by a known-free motion; blocks.

        Clears ``stopped`` and ``fault`` modes when it succeeds (mode ``idle`` afterwards).
        """

    @abstractmethod
    def stop(self) -> None:
        """Halt any motion as soon as possible. Thread-safe, non-blocking, idempotent."""

    @abstractmethod
    def state(self) -> ExecutorState:
        """Current mode, joint positions (rad), TCP pose and wrench (base frame). Thread-safe."""
