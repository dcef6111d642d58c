"""The `touchpath` command installs alone (touchpath-cli and touchpath-protocol, a fresh venv):
it lists every command and names the member a command needs instead of failing on import.

About 5 s with a warm uv cache, as tests/protocol/test_install.py.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from tests.support.uv import uv_command

REPO = Path(__file__).resolve().parents[2]

CHECK = """
from touchpath.cli.main import describe_input_error
from touchpath.protocol.errors import ProtocolError
assert describe_input_error(ProtocolError("bad")) == "bad"
assert describe_input_error(KeyError("x")) is None
print("ok")
"""


def test_cli_only_install_names_the_member_each_command_needs(tmp_path: Path) -> None:
    """`touchpath --help` works; `sim`, `up`, `run`, `mock` and `bench scene` exit 2 naming
    touchpath-simulator, touchpath-planner, touchpath-bridge and touchpath-bench."""
    uv = uv_command()
    venv = tmp_path / "venv"
    env = {**os.environ, "UV_PYTHON_DOWNLOADS": "never", "VIRTUAL_ENV": str(venv)}
    env.pop("PYTHONPATH", None)
    env.pop("ZENOH_CONFIG", None)
    subprocess.run([*uv, "venv", "--python", "3.11", str(venv)], check=True, env=env, timeout=120)
    members = [str(REPO / "geometry"), str(REPO / "protocol"), str(REPO / "touchpath")]
    subprocess.run(
        [*uv, "pip", "install", "--python", str(venv / "bin/python"), *members],
        check=True,
        env=env,
        timeout=600,
    )

    def touchpath(*argv: str) -> subprocess.CompletedProcess[str]:
        # From tmp_path, so the checkout itself is not on sys.path.
        return subprocess.run(
            [str(venv / "bin/touchpath"), *argv],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
        )

    listed = touchpath("--help")
    assert listed.returncode == 0, listed.stderr
    assert "bench record-data" in listed.stdout and "mock" in listed.stdout
    cases = {
        ("sim",): "touchpath-simulator",
        ("up",): "touchpath-simulator",
        ("run", "wall"): "touchpath-planner",
        ("mock",): "touchpath-bridge",
        ("bench", "scene", "wall"): "touchpath-bench",
    }
    for argv, member in cases.items():
        done = touchpath(*argv)
        lines = done.stderr.splitlines()
        assert done.returncode == 2, (argv, done.stderr)
        assert len(lines) == 1 and "Traceback" not in done.stderr, (argv, done.stderr)
        command = " ".join(argv[:2]) if argv[0] == "bench" else argv[0]
        assert lines[0].startswith(f"touchpath {command}: "), lines[0]
        assert f"install {member} " in lines[0], (argv, lines[0])
    out = subprocess.run(
        [str(venv / "bin/python"), "-c", CHECK],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr + out.stdout
    assert out.stdout.strip() == "ok"
