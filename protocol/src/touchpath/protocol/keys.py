"""Zenoh key expressions of the protocol, one namespace per robot cell: ``touchpath/<cell>/...``.

Several cells share one bus by using distinct cell names. Every function validates the names
it is given, so a typo cannot turn into a wildcard that matches another cell.
"""

from __future__ import annotations

import re

from touchpath.protocol.errors import ProtocolError

ROOT = "touchpath"
DEFAULT_CELL = "cell1"

# Key-expression metacharacters and separators: '/' splits chunks, '*' and '$*' are wildcards,
# '?' and '#' start selector parameters/fragments; whitespace breaks log lines and shells.
_FORBIDDEN = re.compile(r"[/*$?#\s]")


def validate_name(name: str, what: str = "cell") -> str:
    """Return ``name`` if it is a valid single key chunk, else raise ProtocolError naming it."""
    if not isinstance(name, str) or not name:
        raise ProtocolError(f"{what} name must be a non-empty string, got {name!r}")
    bad = _FORBIDDEN.search(name)
    if bad:
        raise ProtocolError(
            f"{what} name {name!r} contains {bad.group()!r}; "
            "names may not contain '/', '*', '$', '?', '#' or whitespace"
        )
    return name


def prefix(cell: str) -> str:
    """``touchpath/<cell>``: the namespace of one cell."""
    return f"{ROOT}/{validate_name(cell)}"


def trajectory(cell: str) -> str:
    """Planner -> executor Trajectory (pub/sub, reliable)."""
    return f"{prefix(cell)}/executor/trajectory"


def result(cell: str) -> str:
    """Executor -> planner Result (pub/sub, reliable)."""
    return f"{prefix(cell)}/executor/result"


def state(cell: str) -> str:
    """Executor -> any ExecutorState (pub/sub, ~50 Hz, latest-only)."""
    return f"{prefix(cell)}/executor/state"


def command(cell: str) -> str:
    """Executor queryable: Command -> CommandReply."""
    return f"{prefix(cell)}/executor/command"


def check(cell: str) -> str:
    """Executor queryable: Trajectory -> CheckReply (dry run, never moves)."""
    return f"{prefix(cell)}/executor/check"


def info(cell: str) -> str:
    """Executor queryable: (empty query) -> ExecutorInfo."""
    return f"{prefix(cell)}/executor/info"


def planner_job(cell: str) -> str:
    """Planner queryable: JobRequest -> JobReply."""
    return f"{prefix(cell)}/planner/job"


def planner_events(cell: str, run_id: str) -> str:
    """Planner -> any JobEvent of one run (pub/sub, reliable)."""
    return f"{prefix(cell)}/planner/events/{validate_name(run_id, 'run_id')}"


def planner_events_all(cell: str) -> str:
    """Subscription expression matching the JobEvents of every run of the cell."""
    return f"{prefix(cell)}/planner/events/*"


def heartbeat(cell: str, role: str) -> str:
    """Heartbeat of the node with the given role (``executor``, ``planner``, ...)."""
    return f"{prefix(cell)}/heartbeat/{validate_name(role, 'role')}"


def alive(cell: str, role: str) -> str:
    """Liveliness token of the node with the given role."""
    return f"{prefix(cell)}/alive/{validate_name(role, 'role')}"


def alive_all(cell: str) -> str:
    """Liveliness subscription expression matching every node of the cell."""
    return f"{prefix(cell)}/alive/*"


def last_chunk(key: str) -> str:
    """The last ``/``-separated chunk of a key (the role of alive/heartbeat keys)."""
    return key.rsplit("/", 1)[-1]
