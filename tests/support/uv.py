"""The uv command for tests that install members into a fresh venv."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest


def uv_command() -> list[str]:
    """uv as an argv prefix; fails the test when there is none."""
    # `make setup` guarantees uv, on PATH, in ~/.local/bin or as the interpreter's module.
    found = shutil.which("uv") or str(Path.home() / ".local/bin/uv")
    if Path(found).exists() or shutil.which(found) is not None:
        return [found]
    for python in ("python3.11", "python3"):
        exe = shutil.which(python)
        if (
            exe
            and subprocess.run([exe, "-m", "uv", "--version"], capture_output=True).returncode == 0
        ):
            return [exe, "-m", "uv"]
    pytest.fail("uv not found: run `make setup` first")
