"""The real planner service against an executor written from the documents alone
(tests/support/doc_executor.py: zenoh, msgpack, numpy; no touchpath code), with hardware-style
task files (no scene, no held object, the ``auto`` preset): a wall case and a part that must
turn to pass a gap end collision-free with the documented signs. The other tests here show
what a flipped moment sign or rotation frame does, and hold the planner's reading of the
sign convention at the level of one correction."""

from __future__ import annotations

import itertools
import math
import time
from pathlib import Path

import numpy as np
import pytest

from tests.support.doc_cell import blade_points, box_points, doc_cell, write_task
from touchpath.protocol.liveliness import PeerWatcher
from touchpath.protocol.session import make_config, open_session

TOOL_DOWN = (1.0, 0.0, 0.0, 0.0)
"""R_ref of an arm whose tool points down (180 degrees about x), as on a real cell."""

# A 4 cm cube carried along +y at z = 0.30 into a block whose top is at z = 0.33.
WALL_SCENE = {
    "boxes": [[0.2, -0.05, 0.0, 0.6, 0.05, 0.33]],
    "points": box_points([0.04, 0.04, 0.04], 0.01),
    "start": [0.4, -0.3, 0.3, 0.0, 0.0, 0.0],
    "start_ref_xyzw": list(TOOL_DOWN),
}
WALL_PATH = [[0.4, -0.3, 0.3, 0, 0, 0], [0.4, 0.0, 0.3, 0, 0, 0], [0.4, 0.3, 0.3, 0, 0, 0]]

# A 0.4 m bar (held along the tool's y) carried along +x through a 0.28 m gap between two
# staggered floor-to-ceiling walls (the -y one first): it passes once turned by 62 degrees
# about -z (the turn the first contact's moment asks for), 78 degrees about +z.
GAP = 0.14
GAP_SCENE = {
    "boxes": [[0.28, -1.0, -1.0, 0.32, -GAP, 1.5], [0.34, GAP, -1.0, 0.38, 1.0, 1.5]],
    "points": box_points([0.04, 0.4, 0.08], 0.02),
    "start": [0.0, 0.0, 0.3, 0.0, 0.0, 0.0],
    "start_ref_xyzw": list(TOOL_DOWN),
}
GAP_PATH = [[0.0, 0, 0.3, 0, 0, 0], [0.35, 0, 0.3, 0, 0, 0], [0.8, 0, 0.3, 0, 0, 0]]


@pytest.mark.integration
@pytest.mark.parametrize(
    ("case", "scene", "path"),
    [("wall", WALL_SCENE, WALL_PATH), ("gap", GAP_SCENE, GAP_PATH)],
)
def test_the_planner_service_corrects_a_path_on_the_doc_executor(
    case: str, scene: dict[str, object], path: list[list[float]], tmp_path: Path, port: int
) -> None:
    """Collision-free at the end, within the task's 20 attempts, with the documented sign
    and frame; the executor homed itself after every contact (its first-pose check passed)."""
    task = write_task(tmp_path, f"doc_{case}", path, TOOL_DOWN)
    with doc_cell(tmp_path / "cell", port, scene, ["--time-scale", "0"]) as cell:
        t0 = time.monotonic()
        code, summary = cell.run(task)
        took = time.monotonic() - t0
        tail = cell.log_tail()
    print(
        f"{case}: {summary.get('attempts')} attempts, {summary.get('corrections')} "
        f"corrections, {took:.1f} s"
    )
    assert code == 0 and summary.get("success"), f"{summary}\n{tail}"
    assert summary["refused"] == 0, summary  # no rejection: the arm was home every time


def test_the_planner_prefers_turning_about_the_contact_moment_in_base() -> None:
    """The objective the planner minimises (the NumPy kernel and the compiled cost) is
    lowest for a turn about +n in the base frame, as docs/protocol.md section 4 defines n:
    with a contact tilted 90 degrees about x, turning by 0.5 rad about +n in base costs less
    than about -n (the moment read with the other sign) or about n in the tool frame (the
    axis of Rot(r^c)^T Rot(r^q), which is another axis here). That turn moves the contact
    point out of the obstacle, along +f."""
    from scipy.spatial.transform import Rotation

    from touchpath.method.auto_params import auto_params
    from touchpath.method.contact import Contact
    from touchpath.method.cost_jit import build_jit_cost
    from touchpath.method.cost_kernel import build_cost

    r_c = np.array([math.pi / 2, 0.0, 0.0])
    lever, f = np.array([0.0, -0.18, 0.0]), np.array([-10.0, 0.0, 0.0])  # -y end on a wall
    n = np.cross(lever, f)  # about -z
    contact = Contact(
        pose=np.r_[0.35, 0.0, 0.3, r_c], wrench=np.r_[f, n], joint_positions=np.zeros(6)
    )
    X0 = np.array([np.r_[0.0, 0, 0.3, r_c], np.r_[0.35, 0, 0.3, r_c], np.r_[0.8, 0, 0.3, r_c]])
    axis, R_c = n / np.linalg.norm(n), Rotation.from_rotvec(r_c)
    turned = {
        "base +n": Rotation.from_rotvec(0.5 * axis) * R_c,
        "base -n": Rotation.from_rotvec(-0.5 * axis) * R_c,
        "tool +n": R_c * Rotation.from_rotvec(0.5 * axis),
    }
    params = auto_params(0.2)
    for cost in (build_cost(X0, [contact], params), build_jit_cost(X0, [contact], params)):
        g1 = {}
        for name, rotation in turned.items():
            X = X0.copy()
            X[1, 3:] = rotation.as_rotvec()
            g1[name] = cost.terms(X[1:-1].ravel())[0]
        assert g1["base +n"] < 0.7 * g1["base -n"], g1
        assert g1["base +n"] < 0.7 * g1["tool +n"], g1
    # The contact point moves out of the obstacle under a turn about +n: (n x r) . f > 0.
    assert float(np.cross(n, lever) @ f) > 0


def _loop(
    scene: dict[str, object], path: list[list[float]], sign: float, frame: str
) -> tuple[bool, int]:
    """The correction loop in-process against the doc executor's analytic cell (its wrench
    code, the planner's own sampling): reached, attempts."""
    from tests.support.doc_executor import Cell, quat_matrix
    from touchpath.method.auto_params import auto_params, size_from_contacts
    from touchpath.method.contact import Contact
    from touchpath.method.loop import FollowOutcome, run_correction_loop
    from touchpath.method.spline import sample_for_execution

    cell = Cell(scene, sign, frame)
    R_ref = quat_matrix(list(TOOL_DOWN))

    class Follower:
        def follow(self, X: np.ndarray, attempt: int) -> FollowOutcome:
            poses, _ = sample_for_execution(X, 0.005, 0.2)
            for a, b in itertools.pairwise(poses):
                n = max(
                    1,
                    math.ceil(
                        max(
                            np.linalg.norm(b[:3] - a[:3]) / 0.001,
                            np.linalg.norm(b[3:] - a[3:]) / 0.005,
                        )
                    ),
                )
                for k in range(1, n + 1):
                    pose = a + (b - a) * k / n
                    w = cell.wrench(pose, R_ref)
                    if np.linalg.norm(w[:3]) > 2.0:
                        return FollowOutcome(False, Contact(pose, w, pose.copy()), 0.0)
            return FollowOutcome(True, None, 0.0)

    res = run_correction_loop(
        np.asarray(path, dtype=float),
        auto_params(None),
        Follower(),
        max_attempts=20,
        params_for=lambda c: auto_params(size_from_contacts(c), measured=False),
    )
    return res.reached, res.state.moved_attempts


@pytest.mark.parametrize(("sign", "frame"), [(-1.0, "base"), (1.0, "tool")])
def test_the_gap_is_not_passed_with_a_flipped_moment_or_rotation_frame(
    sign: float, frame: str
) -> None:
    """The gap case with the moment negated, or the rotation vector applied in the tool frame
    (R_ref Rot(r): with the tool down that mirrors every turn about z): 20 attempts and still
    in contact. With the documented sign and frame it passes (as the process test shows)."""
    reached, attempts = _loop(GAP_SCENE, GAP_PATH, sign, frame)
    assert not reached and attempts == 20
    assert _loop(GAP_SCENE, GAP_PATH, 1.0, "base")[0]


def _slot_scene(offset_y: float) -> dict[str, object]:
    """A 10 cm blade in front of a 9.5 cm slot (in a 4 cm wall) centred ``offset_y`` off the
    path: the slot is symmetric, so a turn either way by 46 degrees passes."""
    lo, hi = offset_y - 0.0475, offset_y + 0.0475
    return {
        "boxes": [[0.48, -0.5, 0.0, 0.52, lo, 0.6], [0.48, hi, 0.0, 0.52, 0.5, 0.6]],
        "points": blade_points(0.10),
        "start": [0.3, 0.0, 0.3, 0.0, 0.0, 0.0],
        "start_ref_xyzw": list(TOOL_DOWN),
    }


SLOT_PATH = [[0.3, 0, 0.3, 0, 0, 0], [0.5, 0, 0.3, 0, 0, 0], [0.7, 0, 0.3, 0, 0, 0]]


@pytest.mark.xfail(
    strict=True,
    reason="planner (h^v): in a symmetric slot the next contact after a turn is the leading "
    "end's, whose moment asks to turn back; the corrections unwind the turn (issue #12 item 7)",
)
@pytest.mark.parametrize("offset_y", [-0.01, 0.01])
def test_a_blade_turns_to_pass_a_symmetric_slot(offset_y: float) -> None:
    """The case of issue #12: a 10 cm blade, a 9.5 cm slot, the documented sign."""
    assert _loop(_slot_scene(offset_y), SLOT_PATH, 1.0, "base")[0]


@pytest.mark.integration
def test_a_job_query_without_payload_gets_an_error_reply(tmp_path: Path, port: int) -> None:
    """docs/protocol.md section 2: a query whose payload does not decode (here: none) is
    answered with a reply error at once, not left to time out."""
    with (
        doc_cell(tmp_path / "cell", port, WALL_SCENE) as cell,
        open_session(make_config(port=port)) as session,
    ):
        with PeerWatcher(session, cell.name, "planner") as planner:
            assert planner.wait_alive(10.0)  # linked to it (peers do not route)
        t0 = time.monotonic()
        replies = list(session.get(f"touchpath/{cell.name}/planner/job", timeout=5.0))
        took = time.monotonic() - t0
    assert len(replies) == 1 and replies[0].err is not None, replies
    assert b"JobRequest" in replies[0].err.payload.to_bytes()
    assert took < 1.0, took
