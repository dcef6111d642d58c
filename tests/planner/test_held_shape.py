"""Which tasks get the held object's shape (turn verdicts, departure floor): `auto` tasks with
a held object only; Table 1's presets keep the paper's cost."""

import numpy as np

from touchpath.planner.job import held_shape
from touchpath.scenes.task import load_task


def test_an_auto_task_with_a_held_object_gets_its_shape_at_its_size() -> None:
    """door_frame's crate (half-sizes 0.07 x 0.06 x 0.05 m at 0.055 m below the TCP): eight
    corners, bounding radius |(0.07, 0.06, 0.105)| about the TCP."""
    shape = held_shape(load_task("door_frame"))
    assert shape is not None
    assert shape.points_tcp.shape == (8, 3)
    assert np.isclose(shape.size_m, float(np.linalg.norm([0.07, 0.06, 0.105])))


def test_the_paper_presets_get_no_shape() -> None:
    """The three paper tasks name Table 1 presets: no verdicts, no floor."""
    for name in ("part_box_unloading", "yarn_cone_removal", "part_extraction"):
        assert held_shape(load_task(name)) is None
