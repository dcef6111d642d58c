"""Fixtures for bridge tests: free loopback ports and an in-process node + client pair."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack
from pathlib import Path

import pytest

from touchpath.bridge.executor import Executor
from touchpath.bridge.executor_client import ExecutorClient
from touchpath.bridge.node import ExecutorNode
from touchpath.protocol.session import make_config, open_session

REPO = Path(__file__).resolve().parents[2]
CELL = "test"


Served = tuple[ExecutorNode, ExecutorClient]


@pytest.fixture
def serve(port: int) -> Iterator[Callable[..., Served]]:
    """``serve(executor, **node_options)``: an ExecutorNode on a hub session and a connected
    client announcing the planner role; both closed at the end of the test."""
    with ExitStack() as stack:

        def start(executor: Executor, heartbeat: bool = True, **options: object) -> Served:
            node_session = stack.enter_context(open_session(make_config(hub=True, port=port)))
            client_session = stack.enter_context(open_session(make_config(hub=False, port=port)))
            node = ExecutorNode(executor, CELL, node_session, **options)  # type: ignore[arg-type]
            stack.callback(node.close)
            node.start()
            client = ExecutorClient(client_session, CELL, heartbeat=heartbeat)
            stack.callback(client.close)
            assert client.wait_executor(10.0), "executor never came up"
            if heartbeat:
                # The node only moves once it has heard the planner.
                assert node.planner.wait_alive(10.0)
            return node, client

        yield start


@pytest.fixture
def spawn(
    process_group: Callable[[Sequence[str]], subprocess.Popen[str]],
) -> Callable[..., subprocess.Popen[str]]:
    """Start ``python -m <module> args...`` in a new session; kill its group at the end."""

    def start(*args: str) -> subprocess.Popen[str]:
        return process_group([sys.executable, *args])

    return start
