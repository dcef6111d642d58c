"""The kinematic test executor senses contact as the conventions define it."""

from __future__ import annotations

import numpy as np

from touchpath.bench.kinematic_executor import Box, KinematicExecutor, box_points
from touchpath.bench.kinematic_scenes import straight_path


def test_bar_end_against_a_wall_pushes_back_and_turns_the_bar() -> None:
    """A bar long along y, its -y end driven along +x into a wall: the force points out of
    the wall (-x) and the moment (r x f about the TCP) is about -z; the contact is at the
    first sample that overlaps, a few mm into the wall."""
    wall = Box((0.3, -1.0, -1.0), (0.4, -0.1, 1.0))  # only the -y end can reach it
    ex = KinematicExecutor([wall], box_points([0.02, 0.4, 0.02], 0.01))
    out = ex.follow(straight_path([0.0, 0.25, 0.5], z=0.0), attempt=1)
    assert not out.reached and out.contact is not None
    f, n = out.contact.force, out.contact.moment
    assert f[0] < 0 and abs(f[1]) < 1e-9 and abs(f[2]) < 1e-9
    assert n[2] < 0 and abs(n[0]) < 1e-9 and abs(n[1]) < 1e-9
    tcp_x = out.contact.position[0]
    assert 0.3 - 0.01 < tcp_x < 0.3 - 0.01 + 0.006  # bar face at tcp + 0.01, 5 mm steps
    assert 0.28 < out.distance_m < 0.3  # travelled up to the contact


def test_turned_reference_orientation_carries_the_held_points() -> None:
    """With R_ref a half turn about x, a point at +z in the TCP frame sits below the TCP."""
    floor = Box((-1.0, -1.0, -1.0), (1.0, 1.0, 0.0))
    ex = KinematicExecutor(
        [floor], np.array([[0.0, 0.0, 0.15]]), reference_quat_xyzw=(1.0, 0.0, 0.0, 0.0)
    )
    out = ex.follow(straight_path([0.0, 0.1, 0.2], z=0.1), attempt=1)
    assert out.contact is not None and out.contact.force[2] > 0  # pushed up, out of the floor
    ex_up = KinematicExecutor([floor], np.array([[0.0, 0.0, 0.15]]))
    assert ex_up.follow(straight_path([0.0, 0.1, 0.2], z=0.1), attempt=1).reached
