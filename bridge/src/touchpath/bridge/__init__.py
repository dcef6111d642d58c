"""Hardware-bridge kit: the Executor interface, the node that serves any executor over the
protocol, a kinematic mock, a client, a hardware template and a conformance check.

Start from ``bridge/template.py``; the contract is docs/protocol.md.
"""

from bridge.client import ExecutorClient
from bridge.executor import Executor
from bridge.mock import Box, KinematicMockExecutor
from bridge.node import ExecutorNode

__all__ = ["Box", "Executor", "ExecutorClient", "ExecutorNode", "KinematicMockExecutor"]
