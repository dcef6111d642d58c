"""Offscreen pictures of a scene: the arm at the start pose, paths and contacts overlaid.

``render_scene(task, out_png, path_poses=None, contacts=None, seed=0, camera=None)`` writes a
PNG. The arm comes from ``touchpath.simulator.model.build_model`` posed by
``touchpath.simulator.ik`` at the
task's first control point; if that fails (no arm model, IK does not converge) the picture
falls back to the obstacles and the held object alone at the start pose. The scene is the
seeded one (``seed`` perturbs obstacles as in a trial); the cart stands parked.

Overlays are visual-only geoms appended to the renderer's ``MjvScene`` after
``update_scene`` (``mjv_initGeom`` + ``mjv_connector``): they never touch the model.

* ``path_poses`` (M, 6): poses in the task convention (base frame, rotation vectors relative
  to ``R_ref``), drawn as a polyline through the TCP positions; ``extra_paths`` adds more
  ``(poses, rgba)`` polylines; ``ghost_poses`` draws the held object translucent at poses.
* ``contacts``: items ``(point, force)`` (point (3,) m, force (3,) N or a wrench (6,), base
  frame) or mappings with ``pose``/``position`` and ``wrench``/``force``: a sphere at the
  contact and an arrow along the force (the direction the obstacle pushes the object).

Headless machines: without a ``DISPLAY`` the GL context is EGL unless ``MUJOCO_GL`` names
another backend (``osmesa``), whatever MuJoCo was imported with; ``MUJOCO_GL`` is also set to
``egl`` for the rest of the process when it is unset and no display exists.
"""

from __future__ import annotations

import itertools
import os
import struct
import zlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"

import mujoco  # imported after choosing the GL backend above
import numpy as np
from scipy.spatial.transform import Rotation

from touchpath.scenes.task import TaskSpec, load_task

__all__ = ["CAMERAS", "Camera", "render_image", "render_scene", "scene_model", "write_png"]


class Camera(NamedTuple):
    """A free camera: ``lookat`` (3,) m in base, ``distance`` m, azimuth/elevation in deg."""

    lookat: tuple[float, float, float]
    distance: float
    azimuth: float
    elevation: float


# Chosen per scene so the obstacle the taught path meets is in view. Azimuth 0 looks along
# +x; these look from the robot's side towards +x.
CAMERAS: dict[str, Camera] = {
    "part_box_unloading": Camera((0.6, 0.0, 0.3), 2.2, 25.0, -35.0),
    "yarn_cone_removal": Camera((0.58, -0.1, 0.4), 1.3, 70.0, -20.0),
    "part_extraction": Camera((0.6, -0.05, 0.22), 1.3, 20.0, -65.0),
}

PATH_RGBA = (1.0, 0.45, 0.0, 1.0)
CONTACT_RGBA = (0.9, 0.05, 0.05, 1.0)
GHOST_ALPHA = 0.25
_GEOM_TYPES = {
    "box": mujoco.mjtGeom.mjGEOM_BOX,
    "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
    "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
}


def write_png(path: str | Path, rgb: np.ndarray) -> None:
    """Write an (H, W, 3) uint8 image as an 8-bit RGB PNG (stdlib zlib, no imaging library)."""
    img = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w, _ = img.shape
    # Filter type 0 (none) per scanline, then one zlib stream: the minimal valid PNG.
    raw = b"".join(b"\x00" + img[row].tobytes() for row in range(h))

    def chunk(tag: bytes, body: bytes) -> bytes:
        return struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body))

    header = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
    data += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    Path(path).write_bytes(data)


def _abs_rotations(task: TaskSpec, poses: np.ndarray) -> np.ndarray:
    R_ref = Rotation.from_quat(task.reference_quat_xyzw)
    return np.asarray((Rotation.from_rotvec(poses[:, 3:]) * R_ref).as_matrix())  # (M, 3, 3)


def _posed_arm(task: TaskSpec, seed: int) -> tuple[mujoco.MjModel, mujoco.MjData] | None:
    """The arm model at the start pose, or None when the arm or its IK is unavailable."""
    try:
        from touchpath.simulator.ik import IKSolver
        from touchpath.simulator.model import build_model
    except ImportError:
        return None
    arm = build_model(task, seed)
    start = np.asarray(task.control_points[0], dtype=float)
    q0 = np.asarray(task.ik_seed_joints_rad or np.zeros(6), dtype=float)
    res = IKSolver(arm).solve(start[:3], _abs_rotations(task, start[None])[0], q0, restarts=10)
    if not res.ok:
        return None
    data = mujoco.MjData(arm.model)
    data.qpos[arm.qpos_adr] = res.q
    mujoco.mj_forward(arm.model, data)
    return arm.model, data


def _object_only(task: TaskSpec, seed: int) -> tuple[mujoco.MjModel, mujoco.MjData]:
    from touchpath.simulator.scene_dynamics import build_sweep_model

    model, adr = build_sweep_model(task, seed)
    data = mujoco.MjData(model)
    start = np.asarray(task.control_points[0], dtype=float)
    x, y, z, w = Rotation.from_matrix(_abs_rotations(task, start[None])[0]).as_quat()
    data.qpos[adr : adr + 3] = start[:3]
    data.qpos[adr + 3 : adr + 7] = [w, x, y, z]
    mujoco.mj_forward(model, data)
    return model, data


class _Overlay:
    """Appends visual-only geoms to an MjvScene, refusing silently past its capacity."""

    def __init__(self, scene: mujoco.MjvScene) -> None:
        self.scene = scene

    def _next(self) -> mujoco.MjvGeom | None:
        if self.scene.ngeom >= self.scene.maxgeom:
            return None
        geom = self.scene.geoms[self.scene.ngeom]
        self.scene.ngeom += 1
        return geom

    def sphere(self, p: np.ndarray, r: float, rgba: Sequence[float]) -> None:
        geom = self._next()
        if geom is not None:
            mujoco.mjv_initGeom(
                geom,
                mujoco.mjtGeom.mjGEOM_SPHERE,
                np.array([r, r, r]),
                np.asarray(p, dtype=float),
                np.eye(3).ravel(),
                np.asarray(rgba, dtype=np.float32),
            )

    def connector(self, kind: int, a: np.ndarray, b: np.ndarray, width: float, rgba: Any) -> None:
        if np.linalg.norm(np.asarray(b) - np.asarray(a)) < 1e-9:
            return
        geom = self._next()
        if geom is not None:
            mujoco.mjv_initGeom(
                geom, kind, np.zeros(3), np.zeros(3), np.eye(3).ravel(), np.asarray(rgba, "f4")
            )
            mujoco.mjv_connector(geom, kind, width, np.asarray(a, float), np.asarray(b, float))

    def polyline(self, points: np.ndarray, width: float, rgba: Sequence[float]) -> None:
        for a, b in itertools.pairwise(points):
            self.connector(mujoco.mjtGeom.mjGEOM_CAPSULE, a, b, width, rgba)

    def held_object(self, task: TaskSpec, p: np.ndarray, R: np.ndarray, alpha: float) -> None:
        for prim in task.held_object:
            geom = self._next()
            if geom is None:
                return
            size = np.zeros(3)
            size[: len(prim.size)] = prim.size
            R_geom = R @ Rotation.from_quat(prim.quat_xyzw).as_matrix()
            rgba = np.array([*prim.rgba[:3], alpha], dtype=np.float32)
            pos = p + R @ np.asarray(prim.pos)
            mujoco.mjv_initGeom(geom, _GEOM_TYPES[prim.type], size, pos, R_geom.ravel(), rgba)


def _move_to_end(model: mujoco.MjModel, data: mujoco.MjData, task: TaskSpec) -> None:
    """Put the task's dynamic body (the cart) where its travel ends."""
    assert task.dynamics is not None
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, task.dynamics.body)
    mocap = int(model.body_mocapid[body]) if body >= 0 else -1
    if mocap >= 0:
        data.mocap_pos[mocap] = model.body_pos[body] + np.asarray(task.dynamics.displacement_m)
        mujoco.mj_forward(model, data)


def scene_model(
    task: TaskSpec, seed: int = 0, *, with_arm: bool = True, moved: bool = False
) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """Model and data of the seeded scene posed for a picture: the arm at the start pose (IK),
    or, without the arm or when IK fails, the held object alone there; the cart parked, or at
    the end of its travel with ``moved``."""
    posed = _posed_arm(task, seed) if with_arm else None
    model, data = posed if posed is not None else _object_only(task, seed)
    if moved and task.dynamics is not None:
        _move_to_end(model, data, task)
    return model, data


def _contact_items(contacts: Any) -> list[tuple[np.ndarray, np.ndarray]]:
    items = []
    for c in contacts or ():
        if isinstance(c, Mapping):
            point = c.get("position", c.get("pose"))
            force = c.get("force", c.get("wrench"))
        else:
            point, force = c[0], c[1]
        items.append((np.asarray(point, float)[:3], np.asarray(force, float)[:3]))
    return items


def _camera(task: TaskSpec, camera: Any) -> mujoco.MjvCamera | int | str:
    if isinstance(camera, (int, str)) and not isinstance(camera, bool):
        return camera  # a camera defined in the model, by id or name
    spec = camera if isinstance(camera, Camera) else CAMERAS.get(task.name)
    if spec is None:
        pts = np.asarray(task.control_points)[:, :3]
        spec = Camera(tuple(pts.mean(axis=0)), 1.6, -145.0, -30.0)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = spec.lookat
    cam.distance = spec.distance
    cam.azimuth = spec.azimuth
    cam.elevation = spec.elevation
    return cam


def render_image(
    task: TaskSpec | str,
    *,
    path_poses: Any = None,
    contacts: Any = None,
    seed: int = 0,
    camera: Any = None,
    width: int = 640,
    height: int = 480,
    extra_paths: Sequence[tuple[Any, Sequence[float]]] = (),
    ghost_poses: Any = None,
    with_arm: bool = True,
    moved: bool = False,
) -> np.ndarray:
    """The picture as an (height, width, 3) uint8 array; arguments as in :func:`render_scene`."""
    if width < 16 or height < 16:
        raise ValueError(f"image size {width} x {height} too small (16 px minimum)")
    task = task if isinstance(task, TaskSpec) else load_task(task)
    model, data = scene_model(task, seed, with_arm=with_arm, moved=moved)
    paths: list[tuple[np.ndarray, Sequence[float]]] = []
    if path_poses is not None:
        paths.append((np.atleast_2d(np.asarray(path_poses, dtype=float)), PATH_RGBA))
    paths += [(np.atleast_2d(np.asarray(p, float)), rgba) for p, rgba in extra_paths]
    ghosts = np.zeros((0, 6)) if ghost_poses is None else np.atleast_2d(ghost_poses)
    items = _contact_items(contacts)
    n_extra = sum(len(p) for p, _ in paths) + 2 * len(items) + len(ghosts) * len(task.held_object)
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)

    def draw(scene: mujoco.MjvScene) -> None:
        overlay = _Overlay(scene)
        for poses, rgba in paths:
            overlay.polyline(poses[:, :3], 0.004, rgba)
            overlay.sphere(poses[0, :3], 0.012, rgba)
            overlay.sphere(poses[-1, :3], 0.012, rgba)
        if len(ghosts):
            for p, R in zip(ghosts[:, :3], _abs_rotations(task, ghosts), strict=True):
                overlay.held_object(task, p, R, GHOST_ALPHA)
        for point, force in items:
            overlay.sphere(point, 0.012, CONTACT_RGBA)
            norm = float(np.linalg.norm(force))
            if norm > 1e-9:
                # Arrow length grows with the force but stays readable: 5-20 cm.
                length = float(np.clip(0.05 + 0.01 * norm, 0.05, 0.2))
                tip = point + length * force / norm
                overlay.connector(mujoco.mjtGeom.mjGEOM_ARROW, point, tip, 0.008, CONTACT_RGBA)

    max_geom = model.ngeom + n_extra + 100
    return _offscreen(model, data, _camera(task, camera), width, height, max_geom, draw)


def _gl_context(width: int, height: int) -> Any:
    """An OpenGL context for offscreen rendering, chosen by MUJOCO_GL and the display.

    Chosen here rather than through ``mujoco.Renderer`` because that reads MUJOCO_GL once, at
    MuJoCo's import: a process that imported MuJoCo before any rendering was asked for (a test
    run, the report) would otherwise be stuck with GLFW and no display.
    """
    backend = os.environ.get("MUJOCO_GL", "").lower().strip()
    if backend in ("", "glfw") and not os.environ.get("DISPLAY"):
        backend = "egl"
    if backend == "egl":
        from mujoco.egl import GLContext
    elif backend == "osmesa":
        from mujoco.osmesa import GLContext
    else:
        from mujoco.glfw import GLContext
    return GLContext(width, height)


def _offscreen(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    camera: Any,
    width: int,
    height: int,
    max_geom: int,
    draw: Any,
) -> np.ndarray:
    """Render one frame (height, width, 3) uint8; ``draw(scene)`` adds overlay geoms."""
    if isinstance(camera, (int, str)):
        cam_id = (
            camera
            if isinstance(camera, int)
            else mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        )
        if not 0 <= cam_id < model.ncam:
            raise ValueError(f"camera {camera!r} not in the model ({model.ncam} cameras)")
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        camera.fixedcamid = cam_id
    ctx = _gl_context(width, height)
    ctx.make_current()
    try:
        con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150.value)
        try:
            mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, con)
            scene = mujoco.MjvScene(model, maxgeom=max_geom)
            mujoco.mjv_updateScene(
                model,
                data,
                mujoco.MjvOption(),
                mujoco.MjvPerturb(),
                camera,
                mujoco.mjtCatBit.mjCAT_ALL.value,
                scene,
            )
            draw(scene)
            rect = mujoco.MjrRect(0, 0, width, height)
            mujoco.mjr_render(rect, scene, con)
            rgb = np.empty((height, width, 3), dtype=np.uint8)
            mujoco.mjr_readPixels(rgb, None, rect, con)
        finally:
            con.free()
    finally:
        ctx.free()
    return np.ascontiguousarray(np.flipud(rgb))  # OpenGL rows run bottom-up


def render_scene(
    task: TaskSpec | str,
    out_png: str | Path,
    path_poses: Any = None,
    contacts: Any = None,
    seed: int = 0,
    camera: Any = None,
    *,
    width: int = 640,
    height: int = 480,
    extra_paths: Sequence[tuple[Any, Sequence[float]]] = (),
    ghost_poses: Any = None,
    with_arm: bool = True,
    moved: bool = False,
) -> Path:
    """Render ``task`` (TaskSpec or scene name) to ``out_png``; returns the path written.

    ``camera``: None (the scene's preset in :data:`CAMERAS`), a :class:`Camera`, or a model
    camera's id or name. ``moved`` draws the cart at the end of its travel (default: parked).
    ``with_arm=False`` skips the arm. See the module docstring for the overlays.
    """
    img = render_image(
        task,
        path_poses=path_poses,
        contacts=contacts,
        seed=seed,
        camera=camera,
        width=width,
        height=height,
        extra_paths=extra_paths,
        ghost_poses=ghost_poses,
        with_arm=with_arm,
        moved=moved,
    )
    out = Path(out_png)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_png(out, img)
    return out
