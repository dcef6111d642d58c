"""The `touchpath` console command: one entry point, subcommands loaded on demand.

Every subcommand is one row of a typed table, :data:`COMMANDS` (and :data:`BENCHES` for
``touchpath bench NAME``): a :class:`Subcommand` naming the module that implements it. Such a
module lives in the package that owns the command and has the interface
:class:`SubcommandModule`, ``add_arguments(parser)`` and ``run(args) -> int``. It is imported
(:mod:`importlib`) only when its subcommand runs, so a CLI-only install (touchpath-cli and
touchpath-protocol: no SciPy, no MuJoCo) still starts, lists every command, and says which
workspace member to install for a command whose package is missing.

Bad input ends a command with **one line on stderr and exit code 2**, never a traceback: the
parser prints ``touchpath CMD: argument ...`` for a malformed flag (the numeric validators
below are shared by every subcommand; every ``type=float`` flag also refuses NaN and ±Inf),
and :func:`main` turns the project's input errors (an unusable task file, run store, cell name
or Zenoh setting, a file that cannot be read or written) raised by a subcommand into
``touchpath CMD: <reason>``. A missing package is also one line, exit 2, with what to
install. Anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import importlib.util
import math
import re
import sqlite3
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, NoReturn, Protocol, runtime_checkable

EXIT_BAD_INPUT = 2


@runtime_checkable
class SubcommandModule(Protocol):
    """The interface of a subcommand's module (the module itself, not a class)."""

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Declare the subcommand's flags on ``parser``."""

    def run(self, args: argparse.Namespace) -> int:
        """Run the subcommand with the parsed ``args``; returns the exit code."""


#: The workspace member (top-level folder) that ships each of our packages, ``touchpath.<key>``.
#: Its distribution is ``touchpath-<folder>``, but ``touchpath-cli`` for the folder ``touchpath``.
MEMBERS: Mapping[str, str] = MappingProxyType(
    {
        "protocol": "protocol",
        "bridge": "bridge",
        "scenes": "scenes",
        "method": "planner",
        "planner": "planner",
        "simulator": "simulator",
        "cli": "touchpath",
        "bench": "bench",
    }
)


def member_of(module: str) -> str | None:
    """The member folder that ships ``module`` (``touchpath.x.y``), or None if not ours."""
    parts = module.split(".")
    if len(parts) < 2 or parts[0] != "touchpath":
        return None
    return MEMBERS.get(parts[1])


def install_hint(folder: str, extra: str = "") -> str:
    """What to install for the member ``folder`` (with ``extra``), in words, on one line."""
    dist = "touchpath-cli" if folder == "touchpath" else f"touchpath-{folder}"
    extras = f"[{extra}]" if extra else ""
    return (
        f"install {dist}{extras} (in a checkout: pip install './{folder}{extras}', "
        "or uv sync --all-packages)"
    )


@dataclass(frozen=True)
class Subcommand:
    """One subcommand: its name, the module that implements it and what it needs installed.

    ``module`` is in the member that owns the command (:func:`member_of`), which is what a
    missing ``module`` asks to install; ``extra`` is an extra of that member the command also
    needs (its third-party packages); ``needs`` are further packages of ours the command runs
    in processes of its own (``touchpath up`` starts the simulator and the planner), checked
    before it starts.
    """

    name: str
    module: str
    help: str
    extra: str = ""
    needs: tuple[str, ...] = ()

    @property
    def member(self) -> str:
        """The member folder that ships :attr:`module`."""
        folder = member_of(self.module)
        if folder is None:
            raise ValueError(f"{self.module!r} is not a touchpath.* module")
        return folder


def _table(*rows: Subcommand) -> Mapping[str, Subcommand]:
    table = {row.name: row for row in rows}
    if len(table) != len(rows):
        raise ValueError("two subcommands share a name")
    return MappingProxyType(table)


_CELL = ("touchpath.simulator", "touchpath.planner")

COMMANDS: Mapping[str, Subcommand] = _table(
    Subcommand("sim", "touchpath.simulator.server", "serve the MuJoCo simulator as an executor"),
    Subcommand("render", "touchpath.simulator.render_cli", "render a scene offscreen to PNG"),
    Subcommand("planner", "touchpath.planner.service", "run the planner service for a cell"),
    Subcommand("run", "touchpath.planner.run_client", "submit a correction job and follow it"),
    Subcommand("runs", "touchpath.planner.runs_cli", "list runs in the run store"),
    Subcommand(
        "report", "touchpath.planner.report", "write plots for a stored run", extra="report"
    ),
    Subcommand("export", "touchpath.planner.export", "export a stored run's path (JSON or CSV)"),
    Subcommand("play", "touchpath.planner.play", "replay a stored run's path once, uncorrected"),
    Subcommand(
        "conformance", "touchpath.bridge.conformance", "check a live executor's protocol rules"
    ),
    Subcommand(
        "mock", "touchpath.bridge.mock_server", "serve the kinematic mock executor (no MuJoCo)"
    ),
    Subcommand("command", "touchpath.bridge.command_cli", "send home or stop to the executor"),
    Subcommand(
        "certs",
        "touchpath.cli.certs",
        "make a cell's CA and role certificates (--secure)",
        extra="secure",
    ),
    Subcommand(
        "up", "touchpath.cli.up", "start the simulator and the planner (make up)", needs=_CELL
    ),
    Subcommand(
        "demo", "touchpath.cli.demo", "correct the three paper tasks end to end", needs=_CELL
    ),
)
"""Every ``touchpath NAME`` subcommand, by name."""

BENCHES: Mapping[str, Subcommand] = _table(
    Subcommand(
        "optimizer", "touchpath.bench.optimizer", "optimiser speed against a direct reference"
    ),
    Subcommand("sim", "touchpath.bench.simulator", "simulator real-time factor"),
    Subcommand("bus", "touchpath.bench.protocol", "contact-event latency over loopback"),
    Subcommand("paper", "touchpath.bench.paper", "reproduce the paper's tables"),
    Subcommand("generalize", "touchpath.bench.generalize", "the method on our own scenes"),
    Subcommand("contacts", "touchpath.bench.contacts", "optimisation time against contact count"),
    Subcommand(
        "scene", "touchpath.bench.scene", "one job in-process on a scene, each attempt printed"
    ),
    Subcommand(
        "record-data",
        "touchpath.bench.record_data",
        "record bench_data/ on the kinematic test executor",
    ),
)
"""Every ``touchpath bench NAME`` subcommand, by name."""


# -- argument validators (argparse ``type=``) --------------------------------------------------


def finite_float(text: str) -> float:
    """A finite number (NaN and ±Inf refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def non_negative_float(text: str) -> float:
    """A finite number >= 0."""
    value = finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0."""
    value = finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None


def non_negative_int(text: str) -> int:
    """An integer >= 0."""
    value = _integer(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def positive_int(text: str) -> int:
    """An integer >= 1."""
    value = _integer(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text}")
    return value


def port_number(text: str) -> int:
    """A TCP port, 1..65535."""
    value = _integer(text)
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"must be a port number 1..65535, got {text}")
    return value


_SESSION_FLAG_TYPES: dict[str, Callable[[str], Any]] = {"--port": port_number}
"""Validators for the Zenoh session flags (``touchpath.protocol.session.add_session_arguments``,
group "zenoh"), which declare a bare ``type=int``."""


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line, ``PROG: message (see --help)``, exit 2."""

    def error(self, message: str) -> NoReturn:
        """Print the one-line error and exit with code 2."""
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: {one_line(message)} (see --help)\n")


def tighten(parser: argparse.ArgumentParser) -> None:
    """Make every float flag refuse NaN/Inf, and the session flags check their values."""
    for action in parser._actions:
        if action.type is float:
            action.type = finite_float
    for group in parser._action_groups:
        if group.title != "zenoh":
            continue
        for action in group._group_actions:
            for option in action.option_strings:
                if option in _SESSION_FLAG_TYPES and action.type is int:
                    action.type = _SESSION_FLAG_TYPES[option]


# -- input errors at the command boundary ----------------------------------------------------


def one_line(text: str) -> str:
    """``text`` on one line: its lines stripped and joined with "; "."""
    parts = [ln.strip() for ln in str(text).splitlines() if ln.strip()]
    return "; ".join(parts) or "(no reason given)"


def _input_errors() -> tuple[type[BaseException], ...]:
    """The error types that mean bad input, of the packages installed here.

    Imported here, not at the top: `touchpath --help` needs none of them. The planner's and the
    scenes' errors count only where their member is installed (a command cannot raise the
    error of a package it could not import).
    """
    import zenoh

    from touchpath.protocol.errors import ProtocolError

    errors: list[type[BaseException]] = [ProtocolError, sqlite3.DatabaseError, zenoh.ZError]
    with contextlib.suppress(ModuleNotFoundError):
        from touchpath.planner.store import StoreError

        errors.append(StoreError)
    with contextlib.suppress(ModuleNotFoundError):
        from touchpath.method.errors import PlannerError

        errors.append(PlannerError)
    with contextlib.suppress(ModuleNotFoundError):
        from touchpath.scenes.task import TaskError

        errors.append(TaskError)
    return tuple(errors)


def describe_input_error(exc: BaseException) -> str | None:
    """The one-line reason for an input error a command raised, or None if it is a bug.

    OSError counts only when it names a file (a task, a store, an output folder).
    """
    if isinstance(exc, OSError):
        if exc.filename is None:
            return None
        return f"{exc.filename}: {exc.strerror or exc}"
    if not isinstance(exc, _input_errors()):
        return None
    text = one_line(str(exc))
    if isinstance(exc, sqlite3.DatabaseError):
        return f"run store: {text}"
    if type(exc).__name__ == "ZError":
        # Zenoh's messages end in the Rust source location: of no use to the user.
        return "zenoh: " + re.sub(r" at /\S+\.rs:\d+\.?", "", text)
    return text


class UnavailableError(Exception):
    """A subcommand cannot run in this install: a package it needs is missing."""


def missing_package(sub: Subcommand, missing: str) -> str:
    """Why ``sub`` cannot run when the module ``missing`` is not installed, and what to do."""
    folder = member_of(missing)
    if folder is not None:
        return f"not available in this install: {install_hint(folder)}"
    return f"needs the {missing!r} package: {install_hint(sub.member, sub.extra)}"


def _installed(package: str) -> bool:
    try:
        return importlib.util.find_spec(package) is not None
    except (ImportError, ValueError):  # ValueError: in sys.modules as None (import blocked)
        return False


def load(sub: Subcommand) -> SubcommandModule:
    """Import ``sub``'s module; :class:`UnavailableError` if it or a package it needs is absent."""
    for package in sub.needs:
        if not _installed(package):
            raise UnavailableError(missing_package(sub, package))
    try:
        module = importlib.import_module(sub.module)
    except ModuleNotFoundError as exc:
        raise UnavailableError(missing_package(sub, exc.name or "?")) from exc
    if not isinstance(module, SubcommandModule):
        raise TypeError(f"{sub.module} has no add_arguments(parser) and run(args)")
    return module


def _usage() -> str:
    lines = ["usage: touchpath COMMAND [options]", "", "commands:"]
    lines += [f"  {sub.name:<20}{sub.help}" for sub in COMMANDS.values()]
    lines += [f"  bench {sub.name:<14}{sub.help}" for sub in BENCHES.values()]
    lines += ["", "Run 'touchpath COMMAND --help' for a command's options."]
    return "\n".join(lines)


def _find(words: list[str]) -> tuple[str, Subcommand, list[str]] | None:
    """The command's full name, its row and its arguments; None (usage printed) if unknown."""
    name, rest = words[0], words[1:]
    if name == "bench":
        if not rest or rest[0] not in BENCHES:
            print(_usage(), file=sys.stderr)
            return None
        return f"bench {rest[0]}", BENCHES[rest[0]], rest[1:]
    if name not in COMMANDS:
        print(f"touchpath: unknown command {name!r}\n\n{_usage()}", file=sys.stderr)
        return None
    return name, COMMANDS[name], rest


def main(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv``, load the chosen subcommand's module and run it; returns the exit code."""
    words = list(sys.argv[1:] if argv is None else argv)
    if not words or words[0] in ("-h", "--help"):
        print(_usage())
        return 0 if words else 2
    found = _find(words)
    if found is None:
        return 2
    name, sub, rest = found
    try:
        module = load(sub)
        parser = OneLineParser(prog=f"touchpath {name}", description=sub.help)
        module.add_arguments(parser)
        tighten(parser)
        args = parser.parse_args(rest)
        return module.run(args)
    except UnavailableError as exc:
        print(f"touchpath {name}: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ModuleNotFoundError as exc:  # imported inside the command: the same as a missing module
        print(f"touchpath {name}: {missing_package(sub, exc.name or '?')}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:
        reason = describe_input_error(exc)
        if reason is None:
            raise  # a bug: keep the traceback
        print(f"touchpath {name}: {reason}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    raise SystemExit(main())
