"""``touchpath bench record-data``: write the contact histories of ``bench_data/*.json``,
recorded on the kinematic test executor.

Each file holds the problem of one optimisation as the loop met it: the preset, X_init, the
control points X it started from and the contact history (``touchpath bench optimizer``
replays them). ``--out DIR`` writes elsewhere than the package's ``bench_data/``. Two runs
write the same bytes; the method's own changes since the stored files were recorded may
not (compare with ``--out`` into a scratch folder before replacing them).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from touchpath.bench.kinematic_executor import KinematicExecutor
from touchpath.bench.kinematic_scenes import slot_scene, straight_path, wall_scene
from touchpath.method.loop import LoopEvent, run_correction_loop
from touchpath.method.params import preset

BENCH_DATA = Path(__file__).resolve().parent / "bench_data"


def record(
    out: Path,
    name: str,
    preset_name: str,
    overrides: dict[str, Any],
    X0: np.ndarray,
    executor: KinematicExecutor,
    n_contacts: int,
) -> None:
    """Run the loop and keep the problem of the optimisation after contact ``n_contacts``."""
    params = preset(preset_name, **overrides)
    kept: dict[str, Any] = {}

    def on_event(ev: LoopEvent) -> None:
        if ev.kind == "followed" and len(ev.state.contacts) == n_contacts and not kept:
            kept.update(ev.state.to_dict())

    run_correction_loop(X0, params, executor, max_attempts=n_contacts, on_event=on_event)
    if not kept:
        raise SystemExit(f"{name}: the loop ended before {n_contacts} contacts")
    doc = {
        "name": name,
        "preset": preset_name,
        "overrides": overrides,
        "X_init": kept["X_init"],
        "X": kept["X"],
        "contacts": kept["contacts"],
    }
    (out / f"{name}.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(name, np.array(doc["X"]).shape[0], "control points,", len(doc["contacts"]), "contacts")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags: the output folder."""
    parser.add_argument(
        "--out",
        type=Path,
        default=BENCH_DATA,
        help="folder to write the JSON files to (default: the package's bench_data/)",
    )


def run(args: argparse.Namespace) -> int:
    """Record the four histories into ``args.out``; returns 0."""
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    X0, ex = wall_scene()
    record(out, "wall_n3_c1", "part_extraction", {}, X0, ex, 1)
    X0, ex = slot_scene()
    record(out, "slot_n3_c10", "part_extraction", {}, X0, ex, 10)
    _, ex = slot_scene()
    X5 = straight_path([0, 0.2, 0.35, 0.55, 0.8])
    record(out, "slot_n5_c6", "yarn_cone_removal", {}, X5, ex, 6)
    _, ex = slot_scene()
    X8 = straight_path(list(np.linspace(0.0, 0.8, 8)))
    record(out, "slot_n8_c20", "part_box_unloading", {"insertion": False}, X8, ex, 20)
    return 0
