"""The `touchpath` console command: one entry point, subcommands loaded on demand.

Each subcommand lives in the package that owns it and exposes two functions,
``add_arguments(parser)`` and ``run(args) -> int``. Modules are imported only when their
subcommand runs, so a protocol-only install (no SciPy, no MuJoCo) still starts the CLI and
reports which extra a missing subcommand needs.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class Subcommand:
    """Where a subcommand's code lives and which install extra it needs."""

    module: str
    help: str
    extra: str


COMMANDS: dict[str, Subcommand] = {
    "sim": Subcommand("simulator.server", "serve the MuJoCo simulator as an executor", "sim"),
    "render": Subcommand("simulator.render_cli", "render a scene offscreen to PNG", "sim"),
    "planner": Subcommand("planner.service", "run the planner service for a cell", "planner"),
    "run": Subcommand("planner.client", "submit a correction job and follow it", ""),
    "runs": Subcommand("planner.runs_cli", "list runs in the run store", ""),
    "report": Subcommand("planner.report", "write plots for a stored run", "report"),
    "export": Subcommand("planner.export", "export a stored run's path (JSON or CSV)", "planner"),
    "play": Subcommand("planner.play", "replay a stored run's path once, uncorrected", "planner"),
    "up": Subcommand("touchpath.up", "start the simulator and the planner (make up)", "all"),
    "demo": Subcommand("touchpath.demo", "correct the three paper tasks end to end", "all"),
}

BENCHES: dict[str, Subcommand] = {
    "optimizer": Subcommand(
        "planner.bench", "optimiser speed against a direct reference", "planner"
    ),
    "sim": Subcommand("simulator.bench", "simulator real-time factor", "sim"),
    "bus": Subcommand("protocol.bench", "contact-event latency over loopback", ""),
    "paper": Subcommand("planner.bench_paper", "reproduce the paper's tables", "all"),
    "contacts": Subcommand(
        "planner.bench_contacts", "optimisation time against contact count", "planner"
    ),
}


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
    parser = argparse.ArgumentParser(prog=f"touchpath {name}", description=sub.help)
    module.add_arguments(parser)  # type: ignore[attr-defined]
    args = parser.parse_args(rest)
    result: int = module.run(args)  # type: ignore[attr-defined]
    return result


if __name__ == "__main__":
    raise SystemExit(main())
