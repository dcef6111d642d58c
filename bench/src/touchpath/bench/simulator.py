"""``touchpath bench sim``: how much faster than real time the simulator follows a path.

It executes a collision-free 1 m straight path (default) at 0.2 m/s on the bare arm holding a
small box, headless, through :meth:`MujocoExecutor.execute` exactly as the server does, and
reports the best of ``--repeat`` runs:

* ``realtime_factor``: path duration / wall time of the whole ``execute`` (checks, IK, loop);
* ``steps_per_second``: 1 kHz physics ticks (step + sensing + checks) per wall second of the
  follow loop alone;
* ``ik_ms_per_tick``: wall time of the pre-motion planning (IK along the path and checks) per
  physics tick of the path, ms.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np

__all__ = ["add_arguments", "run", "run_bench"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Flags of ``touchpath bench sim``."""
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--length", type=float, default=1.0, help="path length, m (<= 1.0)")
    parser.add_argument("--speed", type=float, default=0.2, help="TCP speed, m/s")
    parser.add_argument("--repeat", type=int, default=3, help="runs; the best is reported")
    parser.add_argument("--noise", type=float, default=0.1, help="wrench noise sigma, N")


def run_bench(
    length_m: float = 1.0, speed_m_s: float = 0.2, repeat: int = 3, noise: float = 0.1
) -> dict[str, Any]:
    """Run the benchmark; returns the figures (see the module docstring)."""
    from scipy.spatial.transform import Rotation

    from touchpath.protocol.messages import Trajectory
    from touchpath.simulator.arm import dh_fk
    from touchpath.simulator.model import Primitive
    from touchpath.simulator.mujoco_executor import HOME_Q, MujocoExecutor

    if not 0.0 < length_m <= 1.0:
        raise ValueError(f"length must be in (0, 1] m, got {length_m}")
    ex = MujocoExecutor(
        held_geoms=[Primitive("box", (0.02, 0.05, 0.04), (0.0, 0.0, 0.04))], noise_sigma=noise
    )
    T_home = dh_fk(HOME_Q)
    quat = Rotation.from_matrix(T_home[:3, :3]).as_quat().tolist()
    # A line across the front of the robot, centred at x = 0.45 m, z = 0.35 m.
    start = np.array([0.45, -length_m / 2, 0.35])
    end = np.array([0.45, length_m / 2, 0.35])
    n = 201
    poses = np.zeros((n, 6))
    poses[:, :3] = start + np.linspace(0.0, 1.0, n)[:, None] * (end - start)
    times = np.linspace(0.0, length_m / speed_m_s, n)
    traj = Trajectory(
        trajectory_id="bench",
        run_id="bench",
        attempt=1,
        reference_quat_xyzw=quat,
        poses=poses.tolist(),
        times=times.tolist(),
        control_points=poses[[0, -1]].tolist(),
        max_tcp_speed_m_s=speed_m_s,
        contact_force_threshold_n=50.0,
    )
    best: dict[str, Any] | None = None
    for _ in range(max(1, repeat)):
        ex.home()
        t0 = time.perf_counter()
        res = ex.execute(traj, lambda: False)
        wall = time.perf_counter() - t0
        if res.outcome != "reached":
            raise RuntimeError(f"bench path did not complete: {res.outcome} {res.reason}")
        timing = ex.last_timing
        figures = {
            "realtime_factor": float(times[-1] / wall),
            "steps_per_second": float(timing["ticks"] / timing["follow_s"]),
            "ik_ms_per_tick": float(1e3 * timing["plan_s"] / timing["ticks"]),
            "sim_time_s": float(times[-1]),
            "wall_time_s": wall,
            "distance_m": res.distance_m,
        }
        if best is None or figures["realtime_factor"] > best["realtime_factor"]:
            best = figures
    assert best is not None
    return best


def run(args: argparse.Namespace) -> int:
    """Print the benchmark figures (JSON with ``--json``); returns 0."""
    figures = run_bench(args.length, args.speed, args.repeat, args.noise)
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key:>18}: {value:.4g}")
    return 0
