"""The protocol installs alone: a fresh venv with the protocol and the bridge kit has no MuJoCo,
SciPy or numba.

About 5 s with a warm uv cache, so it stays in the default suite.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from tests.support.uv import uv_command

REPO = Path(__file__).resolve().parents[2]
# The workspace members a hardware-bridge author installs (the bridge needs the protocol, the
# protocol the NumPy-only geometry).
PROTOCOL_AND_BRIDGE = [str(REPO / "geometry"), str(REPO / "protocol"), str(REPO / "bridge")]

CHECK = """
import importlib.util, sys
import touchpath.protocol as protocol, touchpath.protocol.session, touchpath.protocol.liveliness
import touchpath.bridge, touchpath.bridge.node, touchpath.bridge.mock, touchpath.geometry
from touchpath.protocol.examples import example_messages
for m in example_messages().values():
    assert protocol.decode(protocol.encode(m)) == m
import importlib.metadata
for name in ("mujoco", "scipy", "numba"):
    if importlib.util.find_spec(name) is not None:
        sys.exit(f"{name} is importable in a protocol-only install")
    try:
        importlib.metadata.distribution(name)
    except importlib.metadata.PackageNotFoundError:
        continue
    sys.exit(f"{name} is installed by a protocol-only install")
print("ok")
"""


def test_base_install_imports_protocol_without_mujoco_scipy_or_numba(tmp_path: Path) -> None:
    """A fresh venv with the base install imports protocol and bridge, not mujoco/scipy/numba."""
    uv = uv_command()
    venv = tmp_path / "venv"
    env = {**os.environ, "UV_PYTHON_DOWNLOADS": "never", "VIRTUAL_ENV": str(venv)}
    env.pop("PYTHONPATH", None)
    subprocess.run([*uv, "venv", "--python", "3.11", str(venv)], check=True, env=env, timeout=120)
    subprocess.run(
        [*uv, "pip", "install", "--python", str(venv / "bin/python"), *PROTOCOL_AND_BRIDGE],
        check=True,
        env=env,
        timeout=600,
    )
    # Run from tmp_path so the checkout itself is not on sys.path.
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
