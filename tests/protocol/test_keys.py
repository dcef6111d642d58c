"""Key expressions: layout under touchpath/<cell>/ and name validation."""

from __future__ import annotations

import pytest

from touchpath.protocol import ProtocolError, keys


def test_keys_live_under_the_cell_namespace() -> None:
    """Every key starts with touchpath/<cell>/ and has the documented suffix."""
    assert keys.trajectory("c1") == "touchpath/c1/executor/trajectory"
    assert keys.result("c1") == "touchpath/c1/executor/result"
    assert keys.state("c1") == "touchpath/c1/executor/state"
    assert keys.command("c1") == "touchpath/c1/executor/command"
    assert keys.info("c1") == "touchpath/c1/executor/info"
    assert keys.planner_job("c1") == "touchpath/c1/planner/job"
    assert keys.planner_events("c1", "r7") == "touchpath/c1/planner/events/r7"
    assert keys.planner_events_all("c1") == "touchpath/c1/planner/events/*"
    assert keys.heartbeat("c1", "planner") == "touchpath/c1/heartbeat/planner"
    assert keys.alive("c1", "executor") == "touchpath/c1/alive/executor"
    assert keys.alive_all("c1") == "touchpath/c1/alive/*"


@pytest.mark.parametrize("bad", ["", "a/b", "a*", "$x", "a?b", "a#", "a b", "a\tb", "a\n"])
def test_invalid_cell_names_are_refused(bad: str) -> None:
    """Cell names with separators, wildcards or whitespace raise ProtocolError."""
    with pytest.raises(ProtocolError, match="cell"):
        keys.trajectory(bad)


def test_invalid_role_and_run_id_are_refused() -> None:
    """Roles and run ids are validated like cell names, and the error says which."""
    with pytest.raises(ProtocolError, match="role"):
        keys.alive("c1", "*")
    with pytest.raises(ProtocolError, match="run_id"):
        keys.planner_events("c1", "a/b")
