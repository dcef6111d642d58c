"""Task files: ``scenes/src/touchpath/scenes/<name>/task.json`` read into a validated
:class:`TaskSpec`.

A task is one of the paper's scenes (Fig. 7), one of our generalization or held-out scenes
(``touchpath.scenes.catalog``) or any task folder, with everything the planner and the executor
need to run it: the taught control points, the parameter preset name, the contact threshold,
the held object and how the scene varies between trials. The format is decided in
``docs/conventions.md``; the fields below add what the simulator needs.

Frames and units: every position is in the robot ``base`` frame (z up), in metres; a pose is
``[x, y, z, rx, ry, rz]`` with a rotation vector (rad) relative to ``reference_quat_xyzw``
(``R_abs = Rot(r) @ R_ref``); quaternions are ``[x, y, z, w]``. The held object's geoms are
given in the TCP frame (the origin of the held object's frame, at the flange).

Only pydantic, numpy and the standard library are imported here, so a protocol-only install can
import ``scenes`` without MuJoCo or SciPy.

Use::

    from touchpath.scenes.task import load_task, list_scenes, scene_xml_path
    task = load_task("part_extraction")  # or a task folder, or a path to a task.json
    xml = scene_xml_path(task)  # .../scenes/part_extraction/scene.xml
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    field_validator,
    model_validator,
)

__all__ = [
    "SCENES_DIR",
    "CartDynamics",
    "HeldGeom",
    "PaperFigures",
    "PaperNoiseFigures",
    "Perturbation",
    "TaskError",
    "TaskSpec",
    "list_scenes",
    "load_task",
    "scene_xml_path",
]

DEFAULT_SCENE_XML = "scene.xml"
"""The scene file a task without ``scene_xml`` uses when its folder has one."""
SCENES_DIR = Path(__file__).resolve().parent
"""The folder holding one sub-folder per scene (``<name>/task.json`` + ``<name>/scene.xml``)."""


class TaskError(ValueError):
    """A task name, path or file that cannot be used; the message says what is valid."""


def _finite(values: list[float]) -> list[float]:
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"must be finite numbers, got {values}")
    return values


def _unit_quat(q: list[float]) -> list[float]:
    norm = math.sqrt(sum(v * v for v in q))
    # A file is written by hand: allow rounding in the last printed digit, then normalise.
    if abs(norm - 1.0) > 1e-3:
        raise ValueError(f"quaternion [x, y, z, w] must have unit norm, got norm {norm:.6f}")
    return [v / norm for v in q]


Vec3 = Annotated[list[float], Field(min_length=3, max_length=3), AfterValidator(_finite)]
Pose = Annotated[list[float], Field(min_length=6, max_length=6), AfterValidator(_finite)]
QuatXYZW = Annotated[
    list[float],
    Field(min_length=4, max_length=4),
    AfterValidator(_finite),
    AfterValidator(_unit_quat),
]
Rgba = Annotated[list[float], Field(min_length=4, max_length=4), AfterValidator(_finite)]


class _Strict(BaseModel):
    # Unknown keys are errors: a misspelt field in a hand-written file must not pass silently.
    model_config = ConfigDict(extra="forbid", frozen=True)


_GEOM_SIZE_LEN = {"sphere": 1, "capsule": 2, "cylinder": 2, "box": 3}


class HeldGeom(_Strict):
    """One primitive of the held object, in the TCP frame.

    ``size`` is as MuJoCo uses it: box half-sizes (x, y, z); cylinder/capsule (radius,
    half-length along the geom's z); sphere (radius); all in m.
    """

    type: Literal["box", "cylinder", "capsule", "sphere"]
    size: Annotated[list[float], Field(min_length=1, max_length=3), AfterValidator(_finite)]
    pos: Vec3 = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    quat_xyzw: QuatXYZW = Field(default_factory=lambda: [0.0, 0.0, 0.0, 1.0])
    rgba: Rgba = Field(default_factory=lambda: [0.8, 0.5, 0.2, 1.0])
    name: str | None = None
    friction: float | None = Field(default=None, ge=0.0, le=2.0)
    """Sliding friction coefficient of this geom's contacts; None: the simulator's default."""

    @model_validator(mode="after")
    def _size_matches_type(self) -> HeldGeom:
        want = _GEOM_SIZE_LEN[self.type]
        if len(self.size) != want:
            raise ValueError(f"a {self.type} takes {want} size value(s), got {self.size}")
        if any(s <= 0 for s in self.size):
            raise ValueError(f"geom sizes must be positive, got {self.size}")
        return self


class Perturbation(_Strict):
    """Seeded jitter of obstacle placement between trials (paper 5.1: five trials per scene).

    Each named body's position is offset by N(0, sigma_m) per axis in ``axes`` (base frame).
    """

    bodies: list[str] = Field(min_length=1)
    sigma_m: float = Field(ge=0.0, le=0.05)
    axes: Literal["x", "y", "z", "xy", "xz", "yz", "xyz"] = "xyz"


class CartDynamics(_Strict):
    """A body that moves once the held object comes near it (paper 5.1, part box unloading).

    Physically: a cart on a rail. When the distance from the held object's geoms (or the TCP,
    by ``trigger_from``) to any geom of ``body`` drops below ``trigger_distance_m``, the cart
    starts to travel ``displacement_m`` (base frame) at ``speed_m_s``, then stays there. It is
    kinematic (a mocap body): contact does not push it back.
    """

    kind: Literal["triggered_move"] = "triggered_move"
    body: str
    trigger_distance_m: float = Field(gt=0.0, le=1.0)
    trigger_from: Literal["object", "tcp"] = "object"
    displacement_m: Vec3
    speed_m_s: float = Field(gt=0.0, le=2.0)


class PaperNoiseFigures(_Strict):
    """Table 3: the task under wrench noise N(0, noise_sigma), ten trials, 20 attempts at most."""

    corrections_mean: float = Field(ge=0.0)
    corrections_sd: float | None = Field(default=None, ge=0.0)
    success_ratio: float = Field(ge=0.0, le=1.0)
    final_length_m: float | None = Field(default=None, gt=0.0)
    final_length_sd_m: float | None = Field(default=None, ge=0.0)


class PaperFigures(_Strict):
    """The paper's numbers for this task (Table 2, and Table 3 under ``noise``)."""

    initial_length_m: float = Field(gt=0.0)
    corrections_mean: float = Field(ge=0.0)
    final_length_m: float | None = Field(default=None, gt=0.0)
    corrections_sd: float | None = Field(default=None, ge=0.0)
    final_length_sd_m: float | None = Field(default=None, ge=0.0)
    noise: PaperNoiseFigures | None = None


class TaskSpec(_Strict):
    """One task: scene, taught path, Table 1 preset, limits and the held object."""

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    description: str = ""
    scene_xml: str | None = None
    """MJCF of the obstacles, relative to the task file's folder; simulation only. None:
    ``scene.xml`` in that folder if there is one, else no scene (a hardware cell's task)."""
    reference_quat_xyzw: QuatXYZW
    control_points: list[Pose] = Field(min_length=2)
    """Taught start, via..., goal poses (N x 6, base frame, rotation vectors rel. R_ref)."""
    params: str = "auto"
    """Name of the parameter preset in ``touchpath.method.params``: a Table 1 preset (named after
    the paper's scenes) or ``"auto"`` (widths derived from the held object)."""
    param_overrides: dict[str, Any] = Field(default_factory=dict)
    contact_force_threshold_n: float = Field(gt=0.0)
    tcp_speed_m_s: float = Field(gt=0.0, le=2.0)
    max_attempts: int = Field(default=20, ge=1)
    # At most the protocol's MAX_NOISE_SIGMA (scenes does not depend on the protocol; a test
    # holds the two equal): a job with more would be refused on the wire.
    noise_sigma: float = Field(default=0.0, ge=0.0, le=100.0)
    """Table 3 noise level for this task (N and N·m, per wrench component)."""
    paper: PaperFigures | None = None
    """The paper's figures (Tables 2 and 3) for its three tasks; None for our own scenes."""
    held_object: list[HeldGeom] = Field(default_factory=list)
    """The held object's geoms (MuJoCo sizes); simulation only, and the size the ``auto``
    preset starts from. Empty: a hardware cell's task (``auto`` then sizes from contacts)."""
    perturbation: Perturbation | None = None
    dynamics: CartDynamics | None = None
    clearing_control_points: list[Pose] | None = None
    """A hand-made collision-free path (same start and goal), the proof that one exists."""
    ik_seed_joints_rad: (
        Annotated[list[float], Field(min_length=6, max_length=6), AfterValidator(_finite)] | None
    ) = None
    """Joint angles (rad, Table A1 order) near the start pose, to seed IK on the right branch."""

    _task_dir: Path | None = PrivateAttr(default=None)

    @field_validator("control_points")
    @classmethod
    def _distinct_ends(cls, pts: list[list[float]]) -> list[list[float]]:
        if np.allclose(pts[0], pts[-1]):
            raise ValueError("start and goal control points are the same pose")
        return pts

    @model_validator(mode="after")
    def _clearing_shares_ends(self) -> TaskSpec:
        clear = self.clearing_control_points
        if clear is not None:
            if len(clear) < 2:
                raise ValueError("clearing_control_points needs at least start and goal")
            ends_ok = np.allclose(clear[0], self.control_points[0], atol=1e-9) and np.allclose(
                clear[-1], self.control_points[-1], atol=1e-9
            )
            if not ends_ok:
                raise ValueError("clearing_control_points must start and end at the taught ends")
        return self

    @property
    def control_points_array(self) -> np.ndarray:
        """The taught control points as an (N, 6) float array."""
        return np.asarray(self.control_points, dtype=float)

    @property
    def task_dir(self) -> Path | None:
        """Folder the task file was read from (None if built in memory)."""
        return self._task_dir

    def scene_xml_path(self) -> Path:
        """Absolute path of this task's scene MJCF; TaskError for a task without one."""
        base = self._task_dir if self._task_dir is not None else SCENES_DIR / self.name
        path = (base / (self.scene_xml or DEFAULT_SCENE_XML)).resolve()
        if self.scene_xml is None and not path.is_file():
            raise TaskError(f"task {self.name} has no scene ({path} does not exist)")
        return path


def list_scenes() -> list[str]:
    """Names of the scenes shipped in ``scenes/`` (folders holding a ``task.json``), sorted."""
    return sorted(p.parent.name for p in SCENES_DIR.glob("*/task.json"))


def _resolve(name_or_path: str | Path) -> Path:
    text = str(name_or_path)
    path = Path(text)
    if path.suffix == ".json" or path.is_file():
        if not path.is_file():
            raise TaskError(f"task file {path} does not exist")
        return path
    if path.is_dir() and (path / "task.json").is_file():
        return path / "task.json"
    candidate = SCENES_DIR / text / "task.json"
    if candidate.is_file():
        return candidate
    valid = ", ".join(list_scenes()) or "(none found)"
    raise TaskError(f"unknown scene {text!r}; valid scene names: {valid} (or a task.json path)")


def load_task(name_or_path: str | Path) -> TaskSpec:
    """Read and validate a task: a scene name (see :func:`list_scenes`) or a task.json path.

    Raises :class:`TaskError` with the file name and every invalid field.
    """
    path = _resolve(name_or_path)
    try:
        raw = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise TaskError(f"{path}: not valid JSON: {exc}") from exc
    try:
        task = TaskSpec.model_validate(raw)
    except ValidationError as exc:
        lines = [f"{path}: invalid task file ({exc.error_count()} error(s))"]
        for err in exc.errors():
            where = ".".join(str(p) for p in err["loc"]) or "(top level)"
            lines.append(f"  {where}: {err['msg']}")
        raise TaskError("\n".join(lines)) from exc
    task._task_dir = path.resolve().parent
    if task.scene_xml is not None and not task.scene_xml_path().is_file():
        raise TaskError(f"{path}: scene file {task.scene_xml_path()} does not exist")
    return task


def scene_xml_path(name_or_task: str | Path | TaskSpec) -> Path:
    """Absolute path of a scene's MJCF, from a scene name, a task.json path or a TaskSpec."""
    task = name_or_task if isinstance(name_or_task, TaskSpec) else load_task(name_or_task)
    return task.scene_xml_path()
