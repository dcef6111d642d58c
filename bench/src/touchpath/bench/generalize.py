"""`touchpath bench generalize`: the method on our own task scenes, the ones it was not shown
(``touchpath.scenes.catalog.GENERALIZATION_SCENES``, described in scenes/README.md; with
``--heldout`` the ``HELDOUT_SCENES`` instead), over the real two-process system like `touchpath
bench paper`.

For each scene a cell is started with that scene (simulator server + planner service,
``touchpath.cli.services.start_cell``), and every trial is a `touchpath run` subprocess whose JSON
summary is read back: seeds 0..N-1 noise-free, and with ``--noise`` the same seeds again at
the scene's ``noise_sigma``. Each run gives up after the task's ``max_attempts`` (20).

Output (``--json``: one object on stdout; else a table; ``--out DIR`` also gets
``generalize.json`` and ``raw_runs.json``; progress lines go to stderr)::

    {"scenes": [{"name", "runs", "successes", "corrections_mean", "replans_mean",
                 "failures": ["seed S: reason", ...],
                 "noisy": {"noise_sigma", "runs", "successes", "corrections_mean",
                           "replans_mean", "failures"} | null}, ...],
     "success_rate", "noisy_success_rate"}

``corrections_mean`` and ``replans_mean`` are over the runs that returned a run summary (a
refused or crashed job has none); ``replans`` is the summary's ``"replans"`` (0 when absent).
A failure's reason is the summary's ``"error"``, else its ``"status"``; for a run without a
summary, the client's last stderr line. The noisy fields are null without ``--noise``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from touchpath.cli.demo import wait_for_cell
from touchpath.cli.services import PEER_WAIT_S, start_cell, stop_all, touchpath_argv
from touchpath.protocol.session import free_loopback_port
from touchpath.scenes.catalog import GENERALIZATION_SCENES, HELDOUT_SCENES
from touchpath.scenes.task import TaskError, load_task

RUN_TIMEOUT_S = 1800.0
"""Longest one `touchpath run` may take (20 attempts on the slowest scene take about a minute)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of `touchpath bench generalize`."""
    parser.add_argument("--seeds", type=int, default=5, help="trials per scene: seeds 0..N-1")
    parser.add_argument(
        "--noise", action="store_true", help="also run every seed at the scene's noise_sigma"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--scenes",
        nargs="+",
        default=None,
        metavar="SCENE",
        help="scenes to run (default: all generalization scenes)",
    )
    parser.add_argument(
        "--heldout",
        action="store_true",
        help="run the held-out scenes (written from the docs after the method was fixed)",
    )
    parser.add_argument("--out", type=Path, default=None, help="write results, raw runs, logs")


def _reason(run: Mapping[str, Any]) -> str:
    """Why a run failed: the summary's error, else its status."""
    return str(run.get("error") or run.get("status") or "unknown")


def _mean(xs: Sequence[float]) -> float | None:
    return statistics.fmean(xs) if xs else None


def scene_figures(runs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Success count, mean corrections and replans, failure reasons of one scene's runs."""
    summaries = [r for r in runs if "corrections" in r]
    return {
        "runs": len(runs),
        "successes": sum(1 for r in runs if r.get("success")),
        "corrections_mean": _mean([float(r["corrections"]) for r in summaries]),
        "replans_mean": _mean([float(r.get("replans", 0)) for r in summaries]),
        "failures": [
            f"seed {r.get('seed', '?')}: {_reason(r)}" for r in runs if not r.get("success")
        ],
    }


def _rate(rows: Iterable[Mapping[str, Any] | None]) -> float | None:
    present = [r for r in rows if r is not None]
    runs = sum(int(r["runs"]) for r in present)
    return sum(int(r["successes"]) for r in present) / runs if runs else None


def aggregate(
    clean: Mapping[str, Sequence[Mapping[str, Any]]],
    noisy: Mapping[str, Sequence[Mapping[str, Any]]] | None = None,
    noise_sigma: Mapping[str, float] | None = None,
) -> dict[str, Any]:
    """The bench result from the run summaries per scene (noise-free, and noisy or None).

    ``clean`` maps scene name -> its noise-free run summaries, in scene order; ``noisy`` the
    same for the noisy runs (None: not run); ``noise_sigma`` the level each scene ran at.
    Pure: no processes, no files.
    """
    scenes: list[dict[str, Any]] = []
    for name, runs in clean.items():
        row: dict[str, Any] = {"name": name, **scene_figures(runs), "noisy": None}
        if noisy is not None:
            sigma = (noise_sigma or {}).get(name)
            row["noisy"] = {"noise_sigma": sigma, **scene_figures(noisy.get(name, []))}
        scenes.append(row)
    return {
        "scenes": scenes,
        "success_rate": _rate(scenes),
        "noisy_success_rate": None if noisy is None else _rate(s["noisy"] for s in scenes),
    }


def _run_trial(
    scene: str, seed: int, noise: float, attempts: int, port: int, cell: str
) -> dict[str, Any]:
    """One `touchpath run` subprocess; its JSON summary, or a failure record with the reason."""
    argv = touchpath_argv(
        "run", scene, "--json", "--seed", str(seed), "--noise", str(noise),
        "--max-attempts", str(attempts), "--cell", cell, "--port", str(port),
        "--wait", str(PEER_WAIT_S),
    )  # fmt: skip
    try:
        proc = subprocess.run(argv, capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
        lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
        if lines:
            summary: dict[str, Any] = json.loads(lines[-1])
        else:
            said = [ln for ln in proc.stderr.splitlines() if ln.strip()]
            why = said[-1].strip() if said else ""
            summary = {"success": False, "error": f"client exit {proc.returncode}: {why}"}
    except subprocess.TimeoutExpired:
        summary = {"success": False, "error": f"no result within {RUN_TIMEOUT_S:.0f} s"}
    summary.update(task=scene, seed=seed, noise=noise)
    verdict = "ok" if summary.get("success") else f"FAIL ({_reason(summary)})"
    print(
        f"  {scene} seed {seed} noise {noise}: {verdict}, "
        f"corrections {summary.get('corrections', '-')}, replans {summary.get('replans', '-')}",
        file=sys.stderr,
        flush=True,
    )
    return summary


def _run_scene(
    scene: str, seeds: int, noise: float | None, out: Path
) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Start a cell with ``scene``, run its trials, stop it: (noise-free runs, noisy runs)."""
    task = load_task(scene)
    port, cell = free_loopback_port(), "generalize"
    # By the task's name: a scene given as a path (absolute or not) must not put the logs
    # into its own folder.
    logs = out / "logs" / task.name
    attempts = task.max_attempts
    print(f"bench generalize: {scene} (logs in {logs})", file=sys.stderr, flush=True)
    services = start_cell(
        scene=scene, cell=cell, port=port, store=out / "touchpath.sqlite3", log_dir=logs
    )
    plan = [(s, 0.0) for s in range(seeds)]
    if noise is not None:
        plan += [(s, noise) for s in range(seeds)]
    runs: list[dict[str, Any]] = []
    try:
        missing = wait_for_cell(cell, port, timeout_s=60.0)
        for seed, sigma in plan:
            if missing:
                down = {"success": False, "error": f"{', '.join(missing)} did not come up"}
                runs.append({**down, "task": scene, "seed": seed, "noise": sigma})
            else:
                runs.append(_run_trial(scene, seed, sigma, attempts, port, cell))
    finally:
        stop_all(services)
    return runs[:seeds], runs[seeds:]


def chosen_scenes(args: argparse.Namespace) -> list[str]:
    """The scenes the flags name: ``--scenes``, else the held-out or the generalization
    scenes of the catalogue, in its order."""
    if args.scenes:
        return list(args.scenes)
    return list(HELDOUT_SCENES if args.heldout else GENERALIZATION_SCENES)


def run(args: argparse.Namespace) -> int:
    """Run every scene's trials, print the result (and write it with --out)."""
    if args.scenes and args.heldout:
        print("touchpath bench generalize: give --scenes or --heldout, not both", file=sys.stderr)
        return 2
    args.scenes = chosen_scenes(args)
    try:
        sigma = {name: load_task(name).noise_sigma for name in args.scenes}
    except TaskError as exc:
        print(f"touchpath bench generalize: {exc}", file=sys.stderr)
        return 2
    if args.seeds < 1:
        print("touchpath bench generalize: --seeds must be at least 1", file=sys.stderr)
        return 2
    out = args.out or Path("runs") / "bench_generalize"
    clean: dict[str, list[dict[str, Any]]] = {}
    noisy: dict[str, list[dict[str, Any]]] = {}
    for name in args.scenes:
        clean[name], noisy[name] = _run_scene(
            name, args.seeds, sigma[name] if args.noise else None, out
        )
    result = aggregate(clean, noisy if args.noise else None, sigma)
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "generalize.json").write_text(json.dumps(result, indent=2))
        raw = {"clean": clean, "noisy": noisy if args.noise else None}
        (args.out / "raw_runs.json").write_text(json.dumps(raw, indent=2))
    print(json.dumps(result) if args.json else format_table(result))
    return 0


def format_table(result: Mapping[str, Any]) -> str:
    """Human table of the bench result, failure reasons below it."""

    def f(x: float | None) -> str:
        return "-" if x is None else f"{x:.2f}"

    def ok(row: Mapping[str, Any] | None) -> str:
        return "-" if row is None else f"{row['successes']}/{row['runs']}"

    head = (
        f"{'scene':<20} {'ok':>6} {'corrections':>11} {'replans':>8}   "
        f"{'noisy ok':>8} {'corrections':>11} {'replans':>8} {'sigma':>6}"
    )
    lines = ["Generalization scenes (noise-free; noisy at the scene's sigma)", head]
    for r in result["scenes"]:
        n = r["noisy"]
        noisy = (
            f"{ok(n):>8} {f(n['corrections_mean']):>11} {f(n['replans_mean']):>8} "
            f"{f(n['noise_sigma']):>6}"
            if n is not None
            else f"{'-':>8} {'-':>11} {'-':>8} {'-':>6}"
        )
        lines.append(
            f"{r['name']:<20} {ok(r):>6} {f(r['corrections_mean']):>11} "
            f"{f(r['replans_mean']):>8}   {noisy}"
        )
    lines.append(
        f"success rate {f(result['success_rate'])}, with noise {f(result['noisy_success_rate'])}"
    )
    failures = [
        (r["name"], kind, why)
        for r in result["scenes"]
        for kind, row in (("", r), ("noisy ", r["noisy"]))
        if row is not None
        for why in row["failures"]
    ]
    if failures:
        lines += ["", "failures:"] + [f"  {name} {kind}{why}" for name, kind, why in failures]
    return "\n".join(lines)
