"""The `touchpath` console command: one entry point, subcommands loaded on demand.

Each subcommand lives in the package that owns it and exposes two functions,
``add_arguments(parser)`` and ``run(args) -> int``. Modules are imported only when their
subcommand runs, so a protocol-only install (no SciPy, no MuJoCo) still starts the CLI and
reports which extra a missing subcommand needs.

Bad input ends a command with **one line on stderr and exit code 2**, never a traceback: the
parser prints ``touchpath CMD: argument ...`` for a malformed flag (the numeric validators
below are shared by every subcommand; every ``type=float`` flag also refuses NaN and ±Inf),
and :func:`main` turns the project's input errors (an unusable task file, run store, cell name
or Zenoh setting, a file that cannot be read or written) raised by a subcommand into
``touchpath CMD: <reason>``. Anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import math
import re
import sqlite3
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, NoReturn

EXIT_BAD_INPUT = 2


@dataclass(frozen=True)
class Subcommand:
    """Where a subcommand's code lives and which install extra it needs."""

    module: str
    help: str
    extra: str


COMMANDS: dict[str, Subcommand] = {
    "sim": Subcommand(
        "touchpath.simulator.server", "serve the MuJoCo simulator as an executor", "sim"
    ),
    "render": Subcommand(
        "touchpath.simulator.render_cli", "render a scene offscreen to PNG", "sim"
    ),
    "planner": Subcommand(
        "touchpath.planner.service", "run the planner service for a cell", "planner"
    ),
    "run": Subcommand("touchpath.planner.client", "submit a correction job and follow it", ""),
    "runs": Subcommand("touchpath.planner.runs_cli", "list runs in the run store", ""),
    "report": Subcommand("touchpath.planner.report", "write plots for a stored run", "report"),
    "export": Subcommand(
        "touchpath.planner.export", "export a stored run's path (JSON or CSV)", "planner"
    ),
    "play": Subcommand(
        "touchpath.planner.play", "replay a stored run's path once, uncorrected", "planner"
    ),
    "conformance": Subcommand(
        "touchpath.bridge.conformance", "check a live executor's protocol rules", ""
    ),
    "certs": Subcommand(
        "touchpath.cli.certs", "make a cell's CA and role certificates (--secure)", "secure"
    ),
    "up": Subcommand("touchpath.cli.up", "start the simulator and the planner (make up)", "all"),
    "demo": Subcommand("touchpath.cli.demo", "correct the three paper tasks end to end", "all"),
}

BENCHES: dict[str, Subcommand] = {
    "optimizer": Subcommand(
        "touchpath.bench.optimizer", "optimiser speed against a direct reference", "planner"
    ),
    "sim": Subcommand("touchpath.bench.simulator", "simulator real-time factor", "sim"),
    "bus": Subcommand("touchpath.bench.protocol", "contact-event latency over loopback", ""),
    "paper": Subcommand("touchpath.bench.paper", "reproduce the paper's tables", "all"),
    "generalize": Subcommand("touchpath.bench.generalize", "the method on our own scenes", "all"),
    "contacts": Subcommand(
        "touchpath.bench.contacts", "optimisation time against contact count", "planner"
    ),
}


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
group
"zenoh"), which declare a bare ``type=int``."""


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
    # Imported here: every one of these is cheap, but `touchpath --help` needs none of them.
    import zenoh

    from touchpath.method.errors import PlannerError
    from touchpath.planner.store import StoreError
    from touchpath.protocol.errors import ProtocolError
    from touchpath.scenes.task import TaskError

    return (StoreError, TaskError, PlannerError, ProtocolError, sqlite3.DatabaseError, zenoh.ZError)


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


def _load(sub: Subcommand) -> object | None:
    try:
        return importlib.import_module(sub.module)
    except ModuleNotFoundError as exc:
        missing = exc.name or "?"
        if missing == sub.module or sub.module.startswith(missing + "."):
            return None
        hint = f" (install touchpath[{sub.extra}])" if sub.extra else ""
        raise SystemExit(f"touchpath: this subcommand needs the '{missing}' package{hint}") from exc


def _usage() -> str:
    lines = ["usage: touchpath COMMAND [options]", "", "commands:"]
    lines += [f"  {name:<18}{sub.help}" for name, sub in COMMANDS.items()]
    lines += [f"  bench {name:<12}{sub.help}" for name, sub in BENCHES.items()]
    lines += ["", "Run 'touchpath COMMAND --help' for a command's options."]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv``, load the chosen subcommand's module and run it; returns the exit code."""
    words = list(sys.argv[1:] if argv is None else argv)
    if not words or words[0] in ("-h", "--help"):
        print(_usage())
        return 0 if words else 2
    name, rest = words[0], words[1:]
    table = COMMANDS
    if name == "bench":
        if not rest or rest[0] not in BENCHES:
            print(_usage(), file=sys.stderr)
            return 2
        name, rest, table = f"bench {rest[0]}", rest[1:], BENCHES
        sub = table[name.split()[1]]
    elif name in table:
        sub = table[name]
    else:
        print(f"touchpath: unknown command {name!r}\n\n{_usage()}", file=sys.stderr)
        return 2
    module = _load(sub)
    if module is None:
        print(f"touchpath: '{name}' is not available in this build", file=sys.stderr)
        return 2
    parser = OneLineParser(prog=f"touchpath {name}", description=sub.help)
    module.add_arguments(parser)  # type: ignore[attr-defined]
    tighten(parser)
    args = parser.parse_args(rest)
    try:
        result: int = module.run(args)  # type: ignore[attr-defined]
    except Exception as exc:
        reason = describe_input_error(exc)
        if reason is None:
            raise  # a bug: keep the traceback
        print(f"touchpath {name}: {reason}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return result


if __name__ == "__main__":
    raise SystemExit(main())
