"""Which tasks get the held object's shape (turn verdicts, departure floor, corridors): `auto`
tasks with a held object only; Table 1's presets keep the paper's cost."""

import numpy as np

from touchpath.planner.job import held_shape, held_size_m
from touchpath.scenes.task import load_task


def test_an_auto_task_with_a_held_object_gets_its_shape_at_its_size() -> None:
    """door_frame's crate (half-sizes 0.07 x 0.06 x 0.05 m, centred 0.055 m along TCP z): one
    box, and the size section 10's auto preset takes (|pos| + half-diagonal)."""
    task = load_task("door_frame")
    shape = held_shape(task)
    assert shape is not None
    assert [p.kind for p in shape.primitives] == ["box"]
    assert np.isclose(shape.size_m, 0.055 + float(np.linalg.norm([0.07, 0.06, 0.05])))
    assert shape.size_m == held_size_m(task)


def test_the_paper_presets_get_no_shape() -> None:
    """The three paper tasks name Table 1 presets: no verdicts, no floor."""
    for name in ("part_box_unloading", "yarn_cone_removal", "part_extraction"):
        assert held_shape(load_task(name)) is None
    bare = load_task("door_frame").model_copy(update={"held_object": []})
    assert held_shape(bare) is None  # auto, but no held object: the lever-arm estimate only
