"""touchpath.geometry: the one definition of each shared formula, and the names re-importing it."""

from __future__ import annotations

import numpy as np

from touchpath.geometry import PAPER_DH, polyline_length, quat_xyzw_to_matrix


def test_old_names_are_the_geometry_s() -> None:
    """The protocol, the simulator and the method re-import the geometry's definitions."""
    from touchpath.method.dh_ik import PAPER_ARM_DH
    from touchpath.protocol import rotations
    from touchpath.simulator import arm, pose

    assert rotations.quat_xyzw_to_matrix is quat_xyzw_to_matrix
    assert pose.quat_xyzw_to_matrix is quat_xyzw_to_matrix
    assert arm.PAPER_DH is PAPER_DH
    np.testing.assert_array_equal(PAPER_ARM_DH, np.array([tuple(r) for r in PAPER_DH]))
    assert not PAPER_ARM_DH.flags.writeable


def test_quat_xyzw_to_matrix_is_a_rotation() -> None:
    """Normalised here; 90 deg about z turns x into y."""
    R = quat_xyzw_to_matrix([0.0, 0.0, 2.0 * np.sin(np.pi / 4), 2.0 * np.cos(np.pi / 4)])
    np.testing.assert_allclose(R @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)


def test_polyline_length_reads_positions_only() -> None:
    """The sum of the segment lengths of the position part; rotations are ignored."""
    poses = np.array([[0, 0, 0, 1, 2, 3], [3, 4, 0, 0, 0, 0], [3, 4, 1, 5, 5, 5]], dtype=float)
    assert polyline_length(poses) == 6.0


def test_method_path_length_is_the_spline_s_polyline() -> None:
    """touchpath.method.spline.path_length samples the spline, then measures the polyline."""
    from touchpath.method.spline import evaluate, path_length

    X = np.array([[0, 0, 0, 0, 0, 0], [0.1, 0.2, 0, 0, 0, 0], [0.3, 0.1, 0.1, 0, 0, 0.1]])
    assert path_length(X) == polyline_length(evaluate(X, 2001))


def test_one_workspace_type_for_the_simulator_and_the_method() -> None:
    """The simulator's executor and the method use the geometry's Workspace; the margin shrinks
    the reach and raises the floor for all three checks alike."""
    from touchpath.geometry import Workspace
    from touchpath.simulator import workspace as sim_workspace

    # touchpath.method.workspace re-imports it too (tests/method/test_workspace.py checks).
    assert sim_workspace.Workspace is Workspace
    ws = Workspace((0.0, 0.0, 0.0), 1.0, 0.0)
    p = np.array([[0.5, 0.0, 0.5], [0.0, 0.0, -0.1], [0.0, 1.2, 0.1]])
    np.testing.assert_allclose(ws.outside_m(p), [0.0, 0.1, np.hypot(1.2, 0.1) - 1.0])
    assert ws.first_outside(p) == 1
    assert ws.violation(p).startswith("outside workspace: sample 1 at [0.0, 0.0, -0.1] m")
    assert ws.violation(p[:1]) == "" and ws.first_outside(p[:1]) == -1
    shrunk = Workspace((0.0, 0.0, 0.0), 1.0, 0.0, margin_m=0.5)
    # (0.5, 0, 0.5) is 0.707 m out, past the 0.5 m reach left; 0.5 m up, on the raised floor.
    np.testing.assert_allclose(shrunk.outside_m(p[:1]), [np.hypot(0.5, 0.5) - 0.5])
    assert shrunk.first_outside(p[:1]) == 0


def test_one_box_for_the_bridge_mock_and_the_kinematic_executor() -> None:
    """Box.push_out (one point) and Box.penetration (vectorised) agree: the nearest face."""
    from touchpath.bench.kinematic_executor import Box as BenchBox
    from touchpath.bridge.mock import Box as MockBox
    from touchpath.geometry import Box

    assert MockBox is Box is BenchBox
    box = Box((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    pts = np.array([[0.1, 0.5, 0.5], [0.5, 0.5, 0.95], [1.5, 0.5, 0.5], [0.0, 0.5, 0.5]])
    inside, push = box.penetration(pts)
    assert inside.tolist() == [True, True, False, False]
    for p, ins, q in zip(pts, inside, push, strict=True):
        out = box.push_out(p)
        assert (out is not None) == ins
        if out is not None:
            np.testing.assert_allclose(out, q)


def test_segment_speeds() -> None:
    """Position part only, per segment, over the segment's time."""
    from touchpath.geometry import segment_speeds

    poses = np.array([[0, 0, 0, 9, 9, 9], [0.3, 0.4, 0, 0, 0, 0], [0.3, 0.4, 1.0, 0, 0, 0]])
    np.testing.assert_allclose(segment_speeds(poses, [0.0, 1.0, 3.0]), [0.5, 0.5])
