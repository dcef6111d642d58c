"""Hardware-bridge kit: the Executor interface, the node that serves any executor over the
protocol, a kinematic mock, a client, a hardware template and a conformance check.

Start from ``touchpath.bridge.template``; the contract is docs/protocol.md.
"""

from touchpath.bridge.executor import Executor
from touchpath.bridge.executor_client import ExecutorClient
from touchpath.bridge.mock import Box, KinematicMockExecutor
from touchpath.bridge.node import ExecutorNode

__all__ = ["Box", "Executor", "ExecutorClient", "ExecutorNode", "KinematicMockExecutor"]
