"""Tests of touchpath.simulator.render and `touchpath render`: PNG output, overlays, CLI errors."""

import json
import struct
import zlib

import numpy as np
import pytest

from touchpath.cli.main import main
from touchpath.scenes.task import load_task
from touchpath.simulator.render import render_image, render_scene, write_png
from touchpath.simulator.scene_dynamics import spline_poses

W, H = 160, 120


def _png_size(path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def _read_png(path) -> np.ndarray:
    # Our writer's layout: one IDAT, filter 0 on every row.
    data = path.read_bytes()
    w, h = struct.unpack(">II", data[16:24])
    start = data.index(b"IDAT") + 4
    length = struct.unpack(">I", data[start - 8 : start - 4])[0]
    raw = zlib.decompress(data[start : start + length])
    rows = np.frombuffer(raw, np.uint8).reshape(h, 1 + 3 * w)
    assert np.all(rows[:, 0] == 0)
    return rows[:, 1:].reshape(h, w, 3)


def test_write_png_round_trips(tmp_path):
    """write_png produces a valid PNG whose pixels decode back exactly."""
    img = np.random.default_rng(0).integers(0, 256, (7, 5, 3), dtype=np.uint8)
    write_png(tmp_path / "x.png", img)
    assert np.array_equal(_read_png(tmp_path / "x.png"), img)


def test_render_scene_writes_png_of_the_requested_size(tmp_path):
    """render_scene writes a non-empty PNG of width x height showing more than one colour."""
    out = render_scene("part_extraction", tmp_path / "s.png", width=W, height=H)
    assert _png_size(out) == (W, H)
    img = _read_png(out)
    assert img.std() > 5.0


def test_path_and_contact_overlays_change_the_picture():
    """Adding a path polyline, and then a contact arrow, changes the rendered pixels."""
    task = load_task("part_box_unloading")
    plain = render_image(task, width=W, height=H)
    poses = spline_poses(task.control_points, 100)
    with_path = render_image(task, path_poses=poses, width=W, height=H)
    contact = [{"position": poses[50, :3], "force": [0.0, 0.0, 20.0]}]
    with_contact = render_image(task, path_poses=poses, contacts=contact, width=W, height=H)
    assert np.abs(plain.astype(int) - with_path).sum() > 0
    assert np.abs(with_path.astype(int) - with_contact).sum() > 0


def test_render_without_the_arm_falls_back_to_object_and_obstacles():
    """with_arm=False renders the obstacles and the held object alone at the start pose."""
    img = render_image("yarn_cone_removal", width=W, height=H, with_arm=False)
    assert img.shape == (H, W, 3) and img.std() > 5.0


def test_cli_renders_with_a_path_json(tmp_path, capsys):
    """`touchpath render --path-json` overlays poses and contacts from a file and exits 0."""
    task = load_task("part_extraction")
    path_json = tmp_path / "p.json"
    path_json.write_text(
        json.dumps(
            {
                "control_points": task.clearing_control_points,
                "contacts": [{"pose": task.control_points[1], "wrench": [5, 0, 0, 0, 0, -1]}],
            }
        )
    )
    out = tmp_path / "cli.png"
    args = ["render", "--scene", "part_extraction", "--out", str(out), "--seed", "2"]
    args += ["--path-json", str(path_json), "--width", str(W), "--height", str(H), "--ghosts", "3"]
    assert main(args) == 0
    assert _png_size(out) == (W, H)
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--scene", "no_such_scene", "--out", "x.png"], "valid scene names"),
        (["--scene", "part_extraction"], "--out"),
        (["--scene", "part_extraction", "--viewer"], "needs a display"),
    ],
)
def test_cli_errors_are_clear(monkeypatch, capsys, extra, message):
    """Unknown scene, missing --out, and --viewer without a display exit 2 with a reason."""
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["render", *extra]) == 2
    assert message in capsys.readouterr().err


def test_cli_rejects_a_malformed_path_json(tmp_path, capsys):
    """A --path-json with poses of the wrong shape exits 2 naming the problem."""
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"poses": [[0, 0, 0]]}))
    code = main(
        [
            "render",
            "--scene",
            "part_extraction",
            "--out",
            str(tmp_path / "o.png"),
            "--path-json",
            str(bad),
        ]
    )
    assert code == 2
    assert "(M, 6)" in capsys.readouterr().err
