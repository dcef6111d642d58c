"""Plots of `touchpath bench paper`: ours beside the paper's figures (matplotlib, PNG)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # headless

import matplotlib.pyplot as plt
import numpy as np

from touchpath.scenes.task import load_task


def _paper(task: str) -> dict[str, Any]:
    """The paper's figures for ``task``; NaN (no bar drawn) for a scene not in the paper."""
    p = load_task(task).paper
    if p is None:
        nan = float("nan")
        return {
            "corrections": nan,
            "corrections_sd": 0.0,
            "length": nan,
            "initial": nan,
            "noise_corrections": nan,
            "noise_success": nan,
        }
    noise = p.noise
    return {
        "corrections": p.corrections_mean,
        "corrections_sd": p.corrections_sd or 0.0,
        "length": p.final_length_m,
        "initial": p.initial_length_m,
        "noise_corrections": noise.corrections_mean if noise else None,
        "noise_success": noise.success_ratio if noise else None,
    }


def plot_tables(result: dict[str, Any], out: Path) -> Path:
    """Corrections and final path length per task: ours (Table 2 and 3) against the paper."""
    tasks = [r["task"] for r in result["table2"]]
    paper = [_paper(t) for t in tasks]
    x = np.arange(len(tasks))
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    ours_c = [r["corrections_mean"] or 0.0 for r in result["table2"]]
    ours_sd = [r["corrections_sd"] or 0.0 for r in result["table2"]]
    axes[0].bar(
        x - 0.2,
        [p["corrections"] for p in paper],
        0.4,
        yerr=[p["corrections_sd"] for p in paper],
        label="paper",
        color="0.6",
    )
    axes[0].bar(x + 0.2, ours_c, 0.4, yerr=ours_sd, label="touchpath", color="tab:red")
    axes[0].set_title("corrections, noise-free (Table 2)")
    lengths = [r["path_length_mean"] or 0.0 for r in result["table2"]]
    axes[1].bar(x - 0.2, [p["length"] or 0.0 for p in paper], 0.4, label="paper final", color="0.6")
    axes[1].bar(x + 0.2, lengths, 0.4, label="touchpath final", color="tab:red")
    axes[1].scatter(
        x + 0.2,
        [r["initial_path_length"] or 0.0 for r in result["table2"]],
        marker="_",
        s=400,
        color="k",
        label="our taught",
    )
    axes[1].set_title("path length [m]")
    succ = [r["success"] / max(1, r["trials"]) for r in result["table3"]]
    axes[2].bar(
        x - 0.2, [p["noise_success"] or 0.0 for p in paper], 0.4, label="paper", color="0.6"
    )
    axes[2].bar(x + 0.2, succ, 0.4, label="touchpath", color="tab:red")
    axes[2].set_title("success ratio with noise (Table 3)")
    axes[2].set_ylim(0, 1.05)
    for ax in axes:
        ax.set_xticks(x, [t.replace("_", "\n") for t in tasks])
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    path = out / "tables.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_fig9(raw: list[dict[str, Any]], out: Path) -> Path:
    """Fig. 9 style: per attempt, distance travelled until contact (x) or goal (o)."""
    fig, ax = plt.subplots(figsize=(8, 4))
    colors = {"proposed": "tab:red", "baseline": "tab:blue"}
    for k, r in enumerate(raw):
        d = r.get("distances_m", [])
        if not d:
            continue
        att = np.arange(1, len(d) + 1)
        c = colors.get(r["method"], "k")
        ax.plot(att, d, color=c, alpha=0.4, lw=0.8)
        last_ok = bool(r.get("success"))
        ax.scatter(att[:-1] if last_ok else att, d[:-1] if last_ok else d, marker="x", color=c)
        if last_ok:
            ax.scatter(att[-1:], d[-1:], marker="o", facecolors="none", edgecolors=c, s=60)
        if k < 2:
            ax.plot([], [], color=c, label=r["method"])
    ax.set_xlabel("attempt")
    ax.set_ylabel("distance travelled [m]")
    ax.set_title("part extraction: proposed vs joint-space baseline (x contact, o goal)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = out / "fig9.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_plots(
    result: dict[str, Any], raw: dict[str, list[dict[str, Any]]], out: Path
) -> list[Path]:
    """All bench plots into ``out``; returns the files."""
    files = [plot_tables(result, out)]
    if raw.get("fig9"):
        files.append(plot_fig9(raw["fig9"], out))
    return files
