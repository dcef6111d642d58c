"""docker-compose.yml and the Dockerfile, checked as far as a machine without a Docker engine
allows: every service command is a real `touchpath` command line, configs parse, files exist."""

from __future__ import annotations

import argparse
import importlib
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest
import yaml
import zenoh

from touchpath.cli.main import COMMANDS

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


def _cert_mounts(spec: dict[str, Any]) -> set[str]:
    return {
        v.rsplit(":", 2)[1].removeprefix("/etc/touchpath/certs/")
        for v in spec["volumes"]
        if v.rsplit(":", 2)[1].startswith("/etc/touchpath/certs")
    }


def test_each_service_gets_the_ca_and_its_own_key_alone() -> None:
    """The router, the simulator (executor) and the planner each mount ca.pem and their own
    role's certificate and key, file by file: no service holds another role's key."""
    services = _compose()["services"]
    for name, role in (("router", "router"), ("simulator", "executor"), ("planner", "planner")):
        assert _cert_mounts(services[name]) == {"ca.pem", f"{role}.pem", f"{role}.key"}, name


def test_nodes_reach_the_router_through_mounted_zenoh_configs() -> None:
    """Both nodes mount a client config that connects to the router service over mutual TLS
    (the secure profile, by default) with the cell's certificates mounted; configs parse."""
    compose = _compose()
    assert "router" in compose["services"]
    for name in ("simulator", "planner"):
        spec = compose["services"][name]
        config_path = spec["environment"]["ZENOH_CONFIG"]
        mounts = {v.rsplit(":", 2)[1]: _defaults(v.rsplit(":", 2)[0]) for v in spec["volumes"]}
        local = ROOT / mounts[config_path]
        assert local.is_file()
        assert "tls/router:7447" in local.read_text() and "enable_mtls" in local.read_text()
        assert "/etc/touchpath/certs/ca.pem" in mounts
        zenoh.Config.from_file(str(local))  # raises on a malformed JSON5 file
    router = compose["services"]["router"]
    router_cfg = ROOT / router["volumes"][0].split(":")[0]
    assert router_cfg.parent.name == "secure" and "access_control" in router_cfg.read_text()
    assert "router.key" in _cert_mounts(router)
    zenoh.Config.from_file(str(router_cfg))


def test_dockerfile_copies_only_what_exists() -> None:
    """Every COPY source of the Dockerfile is in the repository."""
    for line in (ROOT / "Dockerfile").read_text().splitlines():
        if line.startswith("COPY "):
            for src in line.split()[1:-1]:
                assert (ROOT / src).exists(), src


def test_no_top_level_name_so_compose_v1_accepts_the_file() -> None:
    """Debian's docker-compose 1.29 refuses a top-level `name:` (Compose v2 only); the project
    name is given with `-p` instead (see the file's header)."""
    assert "name" not in _compose()
    assert set(_compose()) <= {"services", "volumes", "networks", "x-node"}


def _compose_clients() -> list[list[str]]:
    found = []
    if shutil.which("docker-compose"):
        found.append(["docker-compose"])
    if shutil.which("docker"):
        probe = subprocess.run(["docker", "compose", "version"], capture_output=True, timeout=30)
        if probe.returncode == 0:
            found.append(["docker", "compose"])
    return found


def test_every_installed_compose_accepts_the_file() -> None:
    """`config -q` of each Compose client found (v1 and/or v2; no engine needed) passes."""
    clients = _compose_clients()
    if not clients:
        pytest.skip("neither docker-compose (v1) nor `docker compose` (v2) is installed")
    for client in clients:
        proc = subprocess.run(
            [*client, "-p", "touchpath", "-f", str(ROOT / "docker-compose.yml"), "config", "-q"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert proc.returncode == 0, (client, proc.stderr)


def test_dockerignore_keeps_every_copied_source() -> None:
    """No COPY source of the Dockerfile is excluded from the build context by .dockerignore."""
    ignored = {
        ln.strip().rstrip("/")
        for ln in (ROOT / ".dockerignore").read_text().splitlines()
        if ln.strip() and not ln.startswith("#")
    }
    for line in (ROOT / "Dockerfile").read_text().splitlines():
        if line.startswith("COPY "):
            for src in line.split()[1:-1]:
                assert src.rstrip("/") not in ignored, src
