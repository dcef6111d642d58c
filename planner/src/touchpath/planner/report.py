"""`touchpath report RUN_ID`: plots of a stored run, for people who would rather look.

Writes into ``--out`` (default ``runs/<run_id>/``):

* ``paths.png``: the taught path, every attempted path (faded) and the final one, in three
  views (top, front, 3-D), with the contact points and their force directions;
* ``cost.png``: per attempt, the cost before and after the correction, the optimisation time
  and the distance travelled until contact or goal;
* ``snapshot.png``: the scene rendered offscreen with the final path and contacts overlaid
  (needs the simulator extra; skipped with a note otherwise).

Everything is read from the run store; nothing is recomputed but the splines.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # headless: reports are written on servers without a display

import matplotlib.pyplot as plt
import numpy as np

from touchpath.method.spline import evaluate
from touchpath.planner.store import RunStore, StoreError, default_store_path

Array = np.ndarray


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath report`."""
    parser.add_argument("run_id", help="run id (or a unique prefix), see `touchpath runs`")
    parser.add_argument("--store", type=Path, default=None, help="run store file")
    parser.add_argument("--out", type=Path, default=None, help="output folder")
    parser.add_argument("--no-snapshot", action="store_true", help="skip the rendered snapshot")


def _contacts(results: list[dict[str, Any]]) -> tuple[Array, Array]:
    pts = [r["contact"]["pose"][:3] for r in results if r.get("contact")]
    forces = [r["contact"]["wrench"][:3] for r in results if r.get("contact")]
    return np.array(pts).reshape(-1, 3), np.array(forces).reshape(-1, 3)


def plot_paths(
    trajectories: list[dict[str, Any]], results: list[dict[str, Any]], final_X: Array, out: Path
) -> Path:
    """Taught, attempted and final paths with contacts and force arrows; returns the file."""
    fig = plt.figure(figsize=(13, 4.6))
    views = [
        (fig.add_subplot(1, 3, 1), (0, 1), "top (x-y)"),
        (fig.add_subplot(1, 3, 2), (1, 2), "side (y-z)"),
    ]
    ax3 = fig.add_subplot(1, 3, 3, projection="3d")
    final = evaluate(final_X, 400)[:, :3]
    pts, forces = _contacts(results)
    scale = 0.08 / max(1e-9, float(np.max(np.linalg.norm(forces, axis=1)))) if len(forces) else 0.0
    for k, traj in enumerate(trajectories):
        p = np.asarray(traj["poses"])[:, :3]
        style: dict[str, Any] = (
            {"color": "tab:blue", "lw": 1.6, "label": "taught"}
            if k == 0
            else {"color": "0.6", "lw": 0.8, "alpha": 0.6, "label": "attempts" if k == 1 else None}
        )
        for ax, (i, j), _ in views:
            ax.plot(p[:, i], p[:, j], **style)
        ax3.plot(p[:, 0], p[:, 1], p[:, 2], **style)
    for ax, (i, j), title in views:
        ax.plot(final[:, i], final[:, j], color="tab:green", lw=2.2, label="final")
        if len(pts):
            ax.scatter(pts[:, i], pts[:, j], color="tab:red", s=18, zorder=5, label="contacts")
            ax.quiver(
                pts[:, i],
                pts[:, j],
                forces[:, i] * scale,
                forces[:, j] * scale,
                color="tab:red",
                angles="xy",
                scale_units="xy",
                scale=1.0,
                width=0.004,
            )
        ax.set_title(title)
        ax.set_xlabel("xyz"[i] + " [m]")
        ax.set_ylabel("xyz"[j] + " [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    ax3.plot(final[:, 0], final[:, 1], final[:, 2], color="tab:green", lw=2.2)
    if len(pts):
        ax3.scatter(pts[:, 0], pts[:, 1], pts[:, 2], color="tab:red", s=18)
        f = forces * scale
        ax3.quiver(pts[:, 0], pts[:, 1], pts[:, 2], f[:, 0], f[:, 1], f[:, 2], color="tab:red")
    ax3.set_title("3-D")
    views[0][0].legend(loc="best", fontsize=8)
    fig.suptitle("path before and after correction; arrows: contact force on the object")
    fig.tight_layout()
    path = out / "paths.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_costs(history: list[dict[str, Any]], out: Path) -> Path:
    """Cost before/after, optimisation seconds and distance per attempt; returns the file."""
    att = [h["attempt"] for h in history]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    corr = [h for h in history if h.get("cost_before") is not None]
    if corr:
        a = [h["attempt"] for h in corr]
        axes[0].plot(a, [h["cost_before"] for h in corr], "o-", label="before")
        axes[0].plot(a, [h["cost_after"] for h in corr], "s-", label="after")
        axes[0].legend()
        axes[1].bar(a, [h["seconds"] for h in corr], color="tab:purple")
    axes[0].set_title("cost L per correction")
    axes[1].set_title("optimisation time [s]")
    colors = ["tab:green" if h["reached"] else "tab:red" for h in history]
    axes[2].bar(att, [h["distance_m"] for h in history], color=colors)
    axes[2].set_title("distance travelled [m] (green: goal)")
    for ax in axes:
        ax.set_xlabel("attempt")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path = out / "cost.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def snapshot(
    task: str, final_X: Array, results: list[dict[str, Any]], seed: int, out: Path
) -> Path:
    """Render the scene with the final path and contacts (needs the simulator extra)."""
    from touchpath.scenes.task import load_task
    from touchpath.simulator.render import render_scene

    pts, forces = _contacts(results)
    contacts = [(p, f) for p, f in zip(pts, forces, strict=True)]
    path = out / "snapshot.png"
    render_scene(
        load_task(task), path, path_poses=evaluate(final_X, 200), contacts=contacts, seed=seed
    )
    return path


def write_report(
    store: RunStore, run_id: str, out: Path | None, with_snapshot: bool = True
) -> list[Path]:
    """Write the run's plots; returns the files written."""
    row = store.get_run(run_id)
    state = store.latest_state(row.run_id)
    if state is None:
        raise StoreError(f"run {row.run_id} has no loop state yet: nothing to plot")
    out = out if out is not None else store.path.parent / row.run_id
    out.mkdir(parents=True, exist_ok=True)
    trajectories, results = store.trajectories(row.run_id), store.results(row.run_id)
    final_X = np.asarray(state["X"], dtype=float)
    files = [plot_paths(trajectories, results, final_X, out), plot_costs(state["history"], out)]
    if with_snapshot:
        try:
            files.append(snapshot(row.task, final_X, results, row.seed, out))
        except ImportError as exc:
            print(f"touchpath report: no snapshot ({exc.name} not installed)", file=sys.stderr)
    (out / "summary.json").write_text(json.dumps(row.summary or {}, indent=2))
    files.append(out / "summary.json")
    return files


def run(args: argparse.Namespace) -> int:
    """Write the plots of one run and print where they are.

    An unknown run id, a run with nothing to plot, or a store that cannot be read raises
    ``StoreError`` (`touchpath` prints it on one line and exits 2).
    """
    with RunStore(args.store or default_store_path(), readonly=True) as store:
        files = write_report(store, args.run_id, args.out, not args.no_snapshot)
    for f in files:
        print(f)
    return 0
