"""An in-process ExecutorLink over any bridge Executor, for job tests without Zenoh."""

from __future__ import annotations

from bridge.executor import Executor
from protocol.messages import Command, CommandReply, ExecutorInfo, Result, Trajectory


class InProcessLink:
    """Runs each trajectory synchronously on ``executor``; results cached by id as a node does."""

    def __init__(self, executor: Executor) -> None:
        self.executor = executor
        self.results: dict[str, Result] = {}
        self.sent: list[str] = []
        self.status = "present"

    def send_trajectory(self, trajectory: Trajectory) -> None:
        self.sent.append(trajectory.trajectory_id)
        if trajectory.trajectory_id not in self.results:
            self.results[trajectory.trajectory_id] = self.executor.execute(
                trajectory, lambda: False
            )

    def wait_result(self, trajectory_id: str, timeout_s: float) -> Result | None:
        return self.results.get(trajectory_id)

    def forget(self, trajectory_id: str) -> None:
        self.results.pop(trajectory_id, None)

    def executor_status(self) -> str:
        return self.status

    def command(self, command: Command, timeout_s: float) -> CommandReply | None:
        return self.executor.configure(command)

    def info(self, timeout_s: float) -> ExecutorInfo | None:
        return self.executor.info()
