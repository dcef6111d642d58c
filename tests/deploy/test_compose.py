"""docker-compose.yml and the Dockerfile, checked as far as a machine without a Docker engine
allows: every service command is a real `touchpath` command line, configs parse, files exist."""

from __future__ import annotations

import argparse
import importlib
import re
from pathlib import Path

import pytest
import yaml
import zenoh

from touchpath.cli import COMMANDS

ROOT = Path(__file__).resolve().parents[2]


def _compose() -> dict:
    return yaml.safe_load((ROOT / "docker-compose.yml").read_text())


def _defaults(word: str) -> str:
    # Compose substitutes ${VAR:-default}; take the default, as a bare `docker compose up` would.
    return re.sub(r"\$\{[A-Z_]+:-([^}]*)\}", r"\1", word)


@pytest.mark.parametrize("service", ["simulator", "planner"])
def test_service_command_parses_as_a_touchpath_command(service: str) -> None:
    """Each node's command is a touchpath subcommand whose flags its own parser accepts."""
    spec = _compose()["services"][service]
    argv = [_defaults(w) for w in spec["command"]]
    sub = COMMANDS[argv[0]]
    module = importlib.import_module(sub.module)
    parser = argparse.ArgumentParser(prog=f"touchpath {argv[0]}")
    module.add_arguments(parser)
    args = parser.parse_args(argv[1:])
    assert args.cell == "cell1"


def test_nodes_reach_the_router_through_mounted_zenoh_configs() -> None:
    """Both nodes mount a client config that connects to the router service, which parses."""
    compose = _compose()
    assert "router" in compose["services"]
    for name in ("simulator", "planner"):
        spec = compose["services"][name]
        config_path = spec["environment"]["ZENOH_CONFIG"]
        mounts = {v.split(":")[1]: v.split(":")[0] for v in spec["volumes"]}
        local = ROOT / mounts[config_path]
        assert local.is_file()
        assert "tcp/router:7447" in local.read_text()
        zenoh.Config.from_file(str(local))  # raises on a malformed JSON5 file
    router = compose["services"]["router"]
    router_cfg = ROOT / router["volumes"][0].split(":")[0]
    zenoh.Config.from_file(str(router_cfg))


def test_dockerfile_copies_only_what_exists() -> None:
    """Every COPY source of the Dockerfile is in the repository."""
    for line in (ROOT / "Dockerfile").read_text().splitlines():
        if line.startswith("COPY "):
            for src in line.split()[1:-1]:
                assert (ROOT / src).exists(), src
