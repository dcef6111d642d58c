"""``touchpath render``: draw a scene offscreen to PNG, or open it in MuJoCo's viewer.

Examples::

    touchpath render --scene part_extraction --out scene.png
    touchpath render --scene yarn_cone_removal --out run.png --path-json path.json --seed 3
    touchpath render --scene part_box_unloading --out f.png --taught --clearing --moved
    touchpath render --scene part_extraction --viewer

``--path-json`` reads a JSON file holding either a list of poses ``[[x, y, z, rx, ry, rz],
...]`` or an object with ``poses`` (or ``control_points``, sampled as the planner's spline)
and optionally ``contacts``: ``[{"position": [x, y, z], "force": [fx, fy, fz]}, ...]``
(``pose``/``wrench`` accepted too). Frames and units as in docs/conventions.md.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["add_arguments", "run"]

TAUGHT_RGBA = (1.0, 0.45, 0.0, 1.0)
CLEARING_RGBA = (0.1, 0.7, 0.2, 1.0)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``touchpath render``."""
    parser.add_argument("--scene", required=True, help="scene name or path to a task.json")
    parser.add_argument("--out", type=Path, help="PNG to write (required unless --viewer)")
    parser.add_argument("--seed", type=int, default=0, help="trial seed (obstacle jitter)")
    parser.add_argument(
        "--path-json",
        type=Path,
        help="JSON to overlay: a list of poses [x,y,z,rx,ry,rz], or an object with 'poses' or "
        "'control_points' and optional 'contacts' [{'position': [..], 'force': [..]}]",
    )
    parser.add_argument("--taught", action="store_true", help="overlay the taught path")
    parser.add_argument("--clearing", action="store_true", help="overlay the clearing path")
    parser.add_argument(
        "--ghosts", type=int, default=0, help="draw the held object at N poses along the path"
    )
    parser.add_argument("--moved", action="store_true", help="draw the cart at its travel end")
    parser.add_argument("--no-arm", action="store_true", help="obstacles and object only")
    parser.add_argument("--width", type=int, default=640, help="image width, px")
    parser.add_argument("--height", type=int, default=480, help="image height, px")
    parser.add_argument("--viewer", action="store_true", help="open the interactive viewer")


def _read_path_json(path: Path) -> tuple[np.ndarray | None, list[Any]]:
    from touchpath.simulator.scene_dynamics import spline_poses

    raw = json.loads(path.read_text())
    if isinstance(raw, list):
        return np.asarray(raw, dtype=float), []
    if not isinstance(raw, dict):
        raise ValueError(f"{path}: expected a list of poses or an object")
    poses = None
    if "poses" in raw:
        poses = np.asarray(raw["poses"], dtype=float)
    elif "control_points" in raw:
        poses = spline_poses(raw["control_points"], 200)
    if poses is not None and (poses.ndim != 2 or poses.shape[1] != 6):
        raise ValueError(f"{path}: poses must be (M, 6), got shape {poses.shape}")
    return poses, list(raw.get("contacts", []))


def _has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _viewer(task: Any, seed: int, moved: bool) -> int:
    if not _has_display():
        print(
            "touchpath render: --viewer needs a display (no DISPLAY or WAYLAND_DISPLAY set); "
            "use --out FILE.png to render offscreen instead",
            file=sys.stderr,
        )
        return 2
    import mujoco.viewer

    from touchpath.simulator.render import scene_model

    model, data = scene_model(task, seed, moved=moved)
    try:
        mujoco.viewer.launch(model, data)
    except Exception as exc:  # the viewer's GL set-up errors are not typed
        backend = os.environ.get("MUJOCO_GL", "(unset)")
        print(f"touchpath render: viewer failed (MUJOCO_GL={backend}): {exc}", file=sys.stderr)
        return 1
    return 0


def run(args: argparse.Namespace) -> int:
    """Render or view; returns 0 on success, 2 on a usage or input error."""
    from touchpath.scenes.task import TaskError, load_task

    try:
        task = load_task(args.scene)
    except TaskError as exc:
        print(f"touchpath render: {exc}", file=sys.stderr)
        return 2
    if args.viewer:
        return _viewer(task, args.seed, args.moved)
    if args.out is None:
        print("touchpath render: --out FILE.png is required (or --viewer)", file=sys.stderr)
        return 2

    from touchpath.simulator.render import render_scene
    from touchpath.simulator.scene_dynamics import spline_poses

    poses: np.ndarray | None = None
    contacts: list[Any] = []
    if args.path_json is not None:
        try:
            poses, contacts = _read_path_json(args.path_json)
        except (OSError, ValueError) as exc:
            print(f"touchpath render: cannot read --path-json: {exc}", file=sys.stderr)
            return 2
    extra = []
    if args.taught:
        extra.append((spline_poses(task.control_points, 200), TAUGHT_RGBA))
    if args.clearing and task.clearing_control_points:
        extra.append((spline_poses(task.clearing_control_points, 200), CLEARING_RGBA))
    ghosts = None
    if args.ghosts > 0:
        source = poses if poses is not None else (extra[-1][0] if extra else None)
        if source is not None:
            ghosts = source[np.linspace(0, len(source) - 1, args.ghosts).round().astype(int)]
    try:
        out = render_scene(
            task,
            args.out,
            path_poses=poses,
            contacts=contacts,
            seed=args.seed,
            width=args.width,
            height=args.height,
            extra_paths=extra,
            ghost_poses=ghosts,
            with_arm=not args.no_arm,
            moved=args.moved,
        )
    except ValueError as exc:
        print(f"touchpath render: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {out} ({args.width} x {args.height})")
    return 0
