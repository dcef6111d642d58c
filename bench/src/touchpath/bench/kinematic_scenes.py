"""Scenes for the kinematic test executor: a wall across the path, a slot (the tests and
`touchpath bench record-data` use them)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from touchpath.bench.kinematic_executor import Box, KinematicExecutor, box_points

Array = NDArray[np.float64]


def straight_path(xs: list[float], z: float = 0.3) -> Array:
    """Control points (N, 6) along +x at height z, zero orientation."""
    X = np.zeros((len(xs), 6))
    X[:, 0] = xs
    X[:, 2] = z
    return X


def wall_scene() -> tuple[Array, KinematicExecutor]:
    """A 4 cm cube carried along +x into a wall 4 cm higher than the path."""
    wall = Box((0.28, -0.15, 0.0), (0.32, 0.15, 0.34))
    return straight_path([0.0, 0.3, 0.6]), KinematicExecutor([wall], box_points([0.04, 0.04, 0.04]))


def slot_scene(ik: object = None) -> tuple[Array, KinematicExecutor]:
    """A 0.04 x 0.4 x 0.08 m bar (the paper's part-extraction object, long along y)
    carried along +x through a 0.28 m gap between two staggered, floor-to-ceiling walls:
    it only passes after turning about z by more than about 55 degrees."""
    gap = 0.14
    walls = [
        Box((0.28, -1.0, -1.0), (0.32, -gap, 1.5)),
        Box((0.34, gap, -1.0), (0.38, 1.0, 1.5)),
    ]
    ex = KinematicExecutor(walls, box_points([0.04, 0.4, 0.08], 0.02), ik=ik)  # type: ignore[arg-type]
    return straight_path([0.0, 0.35, 0.8]), ex


#: Tool pointing down (180 degrees about x), the reference orientation of the arm scenes.
TOOL_DOWN_XYZW = (1.0, 0.0, 0.0, 0.0)


def slot_scene_for_arm(ik: object = None) -> tuple[Array, KinematicExecutor]:
    """The slot scene moved into the paper arm's workspace (0.4 m to the side, centred on
    the base, 0.4 m up) with the tool pointing down."""
    off = np.array([-0.4, 0.5, 0.1])
    gap = 0.14

    def box(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> Box:
        a, b = np.add(lo, off), np.add(hi, off)
        return Box((a[0], a[1], a[2]), (b[0], b[1], b[2]))

    walls = [box((0.28, -0.6, -0.3), (0.32, -gap, 0.6)), box((0.34, gap, -0.3), (0.38, 0.6, 0.6))]
    X0 = straight_path([0.0, 0.35, 0.8])
    X0[:, :3] += off
    ex = KinematicExecutor(
        walls,
        box_points([0.04, 0.4, 0.08], 0.02),
        reference_quat_xyzw=TOOL_DOWN_XYZW,
        ik=ik,  # type: ignore[arg-type]
    )
    return X0, ex
