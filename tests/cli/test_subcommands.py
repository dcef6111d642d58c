"""The subcommand table of `touchpath` (touchpath.cli.main): every row loads a module with the
interface, and a command whose package is missing says which member to install."""

from __future__ import annotations

import sys

import pytest

from touchpath.cli.main import (
    BENCHES,
    COMMANDS,
    MEMBERS,
    SubcommandModule,
    describe_input_error,
    load,
    main,
    member_of,
)

ROWS = [*COMMANDS.values(), *BENCHES.values()]


@pytest.mark.parametrize("sub", ROWS, ids=[s.module for s in ROWS])
def test_every_row_loads_a_module_with_add_arguments_and_run(sub) -> None:
    """Each row's module imports here (every member installed) and has the interface."""
    assert sub.member in MEMBERS.values()
    assert isinstance(load(sub), SubcommandModule)
    for package in sub.needs:
        assert member_of(package) is not None


def test_the_former_scripts_are_subcommands() -> None:
    """The entry points that lived outside the CLI are rows of the table (issue #14)."""
    assert COMMANDS["conformance"].module == "touchpath.bridge.conformance"
    assert COMMANDS["mock"].module == "touchpath.bridge.mock_server"
    assert BENCHES["scene"].module == "touchpath.bench.scene"
    assert BENCHES["record-data"].module == "touchpath.bench.record_data"


def _block(monkeypatch: pytest.MonkeyPatch, package: str) -> None:
    """Make ``package`` (and its modules) not importable, as if its member were absent."""
    for name in [n for n in sys.modules if n == package or n.startswith(package + ".")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, package, None)


def test_a_missing_member_is_named_with_its_install_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """`touchpath sim` without touchpath-simulator: one line, exit 2, the member to install."""
    _block(monkeypatch, "touchpath.simulator")
    assert main(["sim"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        "touchpath sim: not available in this install: install touchpath-simulator "
        "(in a checkout: pip install './simulator', or uv sync --all-packages)"
    )


def test_a_command_that_starts_a_missing_member_says_so(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """`touchpath up` starts the simulator: without it, refused before anything starts."""
    _block(monkeypatch, "touchpath.simulator")
    assert main(["up"]) == 2
    assert "install touchpath-simulator" in capsys.readouterr().err


def test_a_missing_extra_is_named(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """`touchpath report` without matplotlib names the planner's `report` extra."""
    monkeypatch.delitem(sys.modules, "touchpath.planner.report", raising=False)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    assert main(["report", "r1"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("touchpath report: needs the 'matplotlib' package: ")
    assert "touchpath-planner[report]" in err and "pip install './planner[report]'" in err


def test_a_missing_bench_member_is_named(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """`touchpath bench ...` without touchpath-bench asks for it."""
    _block(monkeypatch, "touchpath.bench")
    assert main(["bench", "scene", "wall"]) == 2
    assert "install touchpath-bench" in capsys.readouterr().err


def test_input_errors_without_the_planner_and_the_scenes(monkeypatch: pytest.MonkeyPatch) -> None:
    """In a CLI-only install the protocol's and the store's generic errors still count."""
    import sqlite3

    from touchpath.protocol.errors import ProtocolError

    for package in ("touchpath.planner", "touchpath.method", "touchpath.scenes"):
        _block(monkeypatch, package)
    assert describe_input_error(ProtocolError("bad\ncell")) == "bad; cell"
    assert describe_input_error(sqlite3.DatabaseError("boom")) == "run store: boom"
    assert describe_input_error(KeyError("x")) is None
