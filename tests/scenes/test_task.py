"""Tests of touchpath.scenes.task: the task files load, validate, and bad ones fail clearly."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from touchpath.scenes.catalog import GENERALIZATION_SCENES, HELDOUT_SCENES, PAPER_SCENES
from touchpath.scenes.shapes import hollow_cone_staves
from touchpath.scenes.task import (
    SCENES_DIR,
    TaskError,
    TaskSpec,
    list_scenes,
    load_task,
    scene_xml_path,
)

PAPER = {  # Table 2 initial lengths and mean corrections; Table 3 noise levels
    "part_box_unloading": (1.04, 1.6, 0.1),
    "yarn_cone_removal": (0.31, 4.2, 0.01),
    "part_extraction": (0.52, 6.0, 0.1),
}


def _good() -> dict:
    return json.loads((SCENES_DIR / "part_extraction" / "task.json").read_text())


def _write(tmp_path: Path, data: dict) -> Path:
    # A task file outside scenes/ needs its scene next to it.
    (tmp_path / "scene.xml").write_text((SCENES_DIR / "part_extraction" / "scene.xml").read_text())
    path = tmp_path / "task.json"
    path.write_text(json.dumps(data))
    return path


def test_list_scenes_names_the_paper_the_generalization_and_the_heldout_scenes():
    """list_scenes names exactly the three tasks of Fig. 7, the generalization scenes and the
    held-out ones, three disjoint groups; only the paper's tasks carry the paper's figures."""
    assert set(PAPER) == set(PAPER_SCENES)
    assert not set(PAPER_SCENES) & set(GENERALIZATION_SCENES)
    assert not set(HELDOUT_SCENES) & set(PAPER_SCENES + GENERALIZATION_SCENES)
    assert list_scenes() == sorted(PAPER_SCENES + GENERALIZATION_SCENES + HELDOUT_SCENES)
    assert [n for n in list_scenes() if load_task(n).paper is not None] == sorted(PAPER_SCENES)


@pytest.mark.parametrize("name", PAPER_SCENES)
def test_every_task_file_loads_and_matches_the_paper(name):
    """Each task.json validates, names its preset after the scene and carries Table 2/3 figures."""
    task = load_task(name)
    assert task.name == name and task.params == name
    length, corrections, sigma = PAPER[name]
    assert task.paper.initial_length_m == length
    assert task.paper.corrections_mean == corrections
    assert task.noise_sigma == sigma
    assert task.paper.final_length_m is not None and task.paper.noise is not None
    assert task.max_attempts == 20
    assert len(task.control_points) >= 3  # at least one via point for the optimiser to move
    assert scene_xml_path(name).is_file() and scene_xml_path(task) == task.scene_xml_path()
    assert task.clearing_control_points is not None


@pytest.mark.parametrize("name", GENERALIZATION_SCENES + HELDOUT_SCENES)
def test_generalization_task_files_follow_the_benchmark_rules(name):
    """Each generalization and held-out scene: the "auto" preset without overrides, a held
    object (the preset's widths and step schedule come from it), 2 N, 0.1-0.2 m/s, 20
    attempts, a noise level and an obstacle jitter of a few mm, a clearing path, an IK seed,
    and no paper figures."""
    task = load_task(name)
    assert task.name == name and task.paper is None
    assert task.params == "auto" and task.param_overrides == {}
    assert task.held_object
    assert task.contact_force_threshold_n == 2.0
    assert 0.1 <= task.tcp_speed_m_s <= 0.2
    assert task.max_attempts == 20
    assert 0.05 <= task.noise_sigma <= 0.1
    assert task.perturbation is not None and 0.001 <= task.perturbation.sigma_m <= 0.005
    assert task.dynamics is None
    assert len(task.control_points) >= 3  # at least one via point for the optimiser to move
    assert task.clearing_control_points is not None and task.ik_seed_joints_rad is not None
    assert scene_xml_path(name).is_file()


def test_a_task_without_paper_figures_loads(tmp_path):
    """The paper field is optional: a task file without it validates with paper None."""
    data = _good()
    del data["paper"]
    assert load_task(_write(tmp_path, data)).paper is None


def test_load_by_path_equals_load_by_name():
    """A task.json path or its folder loads the same spec as the scene name."""
    by_name = load_task("yarn_cone_removal")
    assert load_task(SCENES_DIR / "yarn_cone_removal" / "task.json") == by_name
    assert load_task(SCENES_DIR / "yarn_cone_removal") == by_name


def test_unknown_scene_lists_the_valid_names():
    """An unknown name raises TaskError naming every valid scene."""
    with pytest.raises(TaskError) as err:
        load_task("no_such_scene")
    for name in PAPER:
        assert name in str(err.value)


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (lambda d: d.pop("control_points"), "control_points"),
        (lambda d: d["control_points"][1].pop(), "control_points.1"),
        (lambda d: d.update(reference_quat_xyzw=[0, 0, 0, 2]), "unit norm"),
        (lambda d: d.update(contact_force_threshold_n=-1), "contact_force_threshold_n"),
        (lambda d: d.update(colour="red"), "colour"),
        (lambda d: d["held_object"][0].update(type="cone"), "held_object.0.type"),
        (lambda d: d["held_object"][0].update(size=[0.1]), "takes 3 size"),
        (lambda d: d["clearing_control_points"][-1].__setitem__(0, 9.0), "taught ends"),
        (lambda d: d.update(control_points=[d["control_points"][0]] * 3), "same pose"),
        (lambda d: d.update(perturbation={"bodies": ["cabinet"], "sigma_m": 1.0}), "sigma_m"),
        (lambda d: d.update(noise_sigma=1e308), "noise_sigma"),
    ],
)
def test_bad_task_files_give_clear_errors(tmp_path, change, expected):
    """A malformed task file raises TaskError naming the file and the offending field."""
    data = _good()
    change(data)
    path = _write(tmp_path, data)
    with pytest.raises(TaskError) as err:
        load_task(path)
    assert str(path) in str(err.value)
    assert expected in str(err.value)


def test_invalid_json_and_missing_scene_file_are_reported(tmp_path):
    """Broken JSON and a task whose scene.xml is missing both raise TaskError."""
    bad = tmp_path / "task.json"
    bad.write_text("{ not json")
    with pytest.raises(TaskError, match="not valid JSON"):
        load_task(bad)
    data = _good()
    data["scene_xml"] = "missing.xml"
    with pytest.raises(TaskError, match=r"missing\.xml"):
        load_task(_write(tmp_path, data))


def test_quaternion_is_normalised_and_spec_is_frozen():
    """A slightly off-norm quaternion is normalised; a loaded spec cannot be mutated."""
    data = _good()
    data["reference_quat_xyzw"] = [0.7072, 0.0, 0.7072, 0.0]
    spec = TaskSpec.model_validate(data)
    assert abs(sum(v * v for v in spec.reference_quat_xyzw) - 1.0) < 1e-12
    with pytest.raises(ValueError):
        spec.name = "other"  # type: ignore[misc]


def test_yarn_cone_matches_its_generator():
    """The yarn cone in task.json is exactly touchpath.scenes.shapes.hollow_cone_staves' output."""
    task = load_task("yarn_cone_removal")
    want = hollow_cone_staves(
        radius_start=0.05,
        radius_end=0.10,
        length=0.16,
        bore_radius=0.025,
        bore_radius_end=0.05,
        z0=0.005,
        friction=0.2,
    )
    assert len(task.held_object) == len(want) == 24
    for got, ref in zip(task.held_object, want, strict=True):
        assert got.type == ref["type"]
        assert got.friction == ref["friction"] == 0.2
        assert got.size == pytest.approx(ref["size"], abs=1e-6)
        assert got.pos == pytest.approx(ref["pos"], abs=1e-6)
        assert got.quat_xyzw == pytest.approx(ref["quat_xyzw"], abs=1e-8)


def test_importing_scenes_needs_neither_mujoco_nor_scipy():
    """touchpath.scenes.task imports without pulling in MuJoCo or SciPy (protocol-only install)."""
    code = (
        "import sys, touchpath.scenes.task, touchpath.scenes.shapes; "
        "bad = [m for m in ('mujoco', 'scipy') if m in sys.modules]; "
        "sys.exit(1 if bad else 0)"
    )
    root = Path(__file__).resolve().parents[2]
    subprocess.run([sys.executable, "-c", code], check=True, cwd=root)


@pytest.mark.parametrize("name", PAPER_SCENES)
def test_params_name_a_planner_preset(name):
    """Each task's params names a Table 1 preset the planner defines, overrides applied cleanly."""
    params = pytest.importorskip("touchpath.method.params")
    task = load_task(name)
    assert task.params in params.preset_names()
    params.preset(task.params, **task.param_overrides)


def test_the_task_files_noise_bound_is_the_protocols():
    """A task file's noise_sigma is capped where the protocol caps reset_scene's and a job's
    (scenes does not import the protocol, so the two numbers are held equal here)."""
    from touchpath.protocol.messages_base import MAX_NOISE_SIGMA
    from touchpath.scenes.task import TaskSpec

    bound = TaskSpec.model_fields["noise_sigma"].metadata
    assert any(getattr(m, "le", None) == MAX_NOISE_SIGMA for m in bound), bound
