"""An ExecutorLink to an executor in the same process (no Zenoh): for tools, tests and
scene work, where the simulator runs inside the planner's process.

Each trajectory runs synchronously when sent; results are kept by trajectory id, as the
executor node does, so the same job code (``touchpath.planner.job``) runs unchanged.
"""

from __future__ import annotations

from touchpath.bridge.executor import Executor
from touchpath.protocol.messages import (
    CheckReply,
    Command,
    CommandReply,
    ExecutorInfo,
    Result,
    Trajectory,
)


class LocalLink:
    """``touchpath.planner.remote.ExecutorLink`` over an in-process
    :class:`touchpath.bridge.executor.Executor`."""

    def __init__(self, executor: Executor) -> None:
        self.executor = executor
        self.results: dict[str, Result] = {}
        self.sent: list[str] = []
        """Trajectory ids in the order they were sent (tests check what was re-sent)."""
        self.status = "present"
        """What ``executor_status`` answers; tests set it to simulate a lost executor."""

    def send_trajectory(self, trajectory: Trajectory) -> None:
        """Execute ``trajectory`` now, unless its result is already known."""
        self.sent.append(trajectory.trajectory_id)
        if trajectory.trajectory_id not in self.results:
            result = self.executor.execute(trajectory, lambda: False)
            self.results[trajectory.trajectory_id] = result

    def wait_result(self, trajectory_id: str, timeout_s: float) -> Result | None:
        """The result if the trajectory ran (it runs when sent), else None."""
        return self.results.get(trajectory_id)

    def forget(self, trajectory_id: str) -> None:
        """Drop a result before a re-send."""
        self.results.pop(trajectory_id, None)

    def executor_status(self) -> str:
        """``present`` unless a test says otherwise."""
        return self.status

    def command(self, command: Command, timeout_s: float) -> CommandReply | None:
        """Do what ExecutorNode does with a command: ``home`` and ``stop`` call the executor's
        own methods, the rest goes to ``configure``."""
        if command.action == "home":
            self.executor.home()
            return CommandReply(command_id=command.command_id, ok=True)
        if command.action == "stop":
            self.executor.stop()
            return CommandReply(command_id=command.command_id, ok=True)
        return self.executor.configure(command)

    def check(self, trajectory: Trajectory, timeout_s: float) -> CheckReply | None:
        """The executor's dry run (None when it offers none)."""
        return self.executor.check(trajectory)

    def info(self, timeout_s: float) -> ExecutorInfo | None:
        """The executor's info."""
        return self.executor.info()
