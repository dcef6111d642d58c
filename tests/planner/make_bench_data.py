"""Write bench/src/touchpath/bench/bench_data/*.json: contact histories recorded on the kinematic
executor.

Run from the repository root: ``.venv/bin/python -m tests.planner.make_bench_data``. Each
file holds the problem of one optimisation as the loop met it: the preset, X_init, the
control points X it started from and the contact history.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tests.support.scenes import slot_scene, straight_path, wall_scene
from touchpath.method.loop import LoopEvent, run_correction_loop
from touchpath.method.params import preset

OUT = Path(__file__).resolve().parents[2] / "bench" / "src" / "touchpath" / "bench" / "bench_data"


def record(name: str, preset_name: str, overrides: dict, X0, executor, n_contacts: int) -> None:
    """Run the loop and keep the problem of the optimisation after contact ``n_contacts``."""
    params = preset(preset_name, **overrides)
    kept: dict = {}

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
    (OUT / f"{name}.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(name, np.array(doc["X"]).shape[0], "control points,", len(doc["contacts"]), "contacts")


def main() -> None:
    OUT.mkdir(exist_ok=True)
    X0, ex = wall_scene()
    record("wall_n3_c1", "part_extraction", {}, X0, ex, 1)
    X0, ex = slot_scene()
    record("slot_n3_c10", "part_extraction", {}, X0, ex, 10)
    _, ex = slot_scene()
    record("slot_n5_c6", "yarn_cone_removal", {}, straight_path([0, 0.2, 0.35, 0.55, 0.8]), ex, 6)
    _, ex = slot_scene()
    X8 = straight_path(list(np.linspace(0.0, 0.8, 8)))
    record("slot_n8_c20", "part_box_unloading", {"insertion": False}, X8, ex, 20)


if __name__ == "__main__":
    main()
