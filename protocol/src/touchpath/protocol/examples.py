"""One valid example of every message, for tests, docs/protocol.md and bridge authors."""

from __future__ import annotations

from typing import Any

from touchpath.protocol.messages import (
    CheckReply,
    Command,
    CommandReply,
    ContactReport,
    ExecutorInfo,
    ExecutorState,
    Heartbeat,
    JobEvent,
    JobReply,
    JobRequest,
    Message,
    Result,
    Trajectory,
)

_HEADER: dict[str, Any] = {
    "sender": "example",
    "seq": 7,
    "msg_id": "0f1e2d3c4b5a69788796a5b4c3d2e1f0",
}
_STAMP = 1_765_700_000_000_000_000
_JOINTS = [0.0, -0.5, 1.2, 0.0, 0.9, 0.0]


def straight_trajectory(
    trajectory_id: str = "run1-a1",
    start: tuple[float, float, float] = (0.4, 0.0, 0.3),
    goal: tuple[float, float, float] = (0.5, 0.0, 0.3),
    samples: int = 11,
    speed_m_s: float = 0.1,
) -> Trajectory:
    """A straight TCP path from ``start`` to ``goal`` (m, base frame) at constant speed.

    Orientation stays at the reference (rotation vector zero, R_ref identity).
    """
    length = sum((g - s) ** 2 for s, g in zip(start, goal, strict=True)) ** 0.5
    duration = max(length / speed_m_s, 1e-3)
    poses = []
    times = []
    for i in range(samples):
        u = i / (samples - 1)
        poses.append([s + u * (g - s) for s, g in zip(start, goal, strict=True)] + [0.0] * 3)
        times.append(round(u * duration, 9))
    return Trajectory(
        trajectory_id=trajectory_id,
        run_id="run1",
        attempt=1,
        reference_quat_xyzw=[0.0, 0.0, 0.0, 1.0],
        poses=poses,
        times=times,
        control_points=[poses[0], poses[-1]],
        max_tcp_speed_m_s=max(0.25, 2 * speed_m_s),
        contact_force_threshold_n=2.0,
    )


def example_messages() -> dict[str, Message]:
    """A deterministic example of each message kind, keyed by kind."""
    traj = straight_trajectory(samples=3).model_copy(update={**_HEADER, "stamp_ns": _STAMP})
    contact = ContactReport(
        pose=[0.45, 0.0, 0.3, 0.0, 0.0, 0.0],
        wrench=[-3.1, 0.0, 0.2, 0.0, -0.06, 0.0],
        joint_positions=_JOINTS,
        progress=0.5,
        sample_index=1,
        time_s=0.5,
    )
    common: dict[str, Any] = {**_HEADER, "stamp_ns": _STAMP}
    msgs: list[Message] = [
        traj,
        Result(
            **common,
            trajectory_id="run1-a1",
            run_id="run1",
            attempt=1,
            outcome="contact",
            contact=contact,
            distance_m=0.05,
            final_joint_positions=_JOINTS,
            homing="retrace",
        ),
        ExecutorState(
            **common,
            mode="executing",
            joint_positions=_JOINTS,
            tcp_pose=[0.42, 0.0, 0.3, 0.0, 0.0, 0.0],
            wrench=[0.0] * 6,
            trajectory_id="run1-a1",
            progress=0.2,
        ),
        Command(**common, command_id="c1", action="reset_scene", scene="part_extraction", seed=3),
        CommandReply(**common, command_id="c1", ok=True),
        CheckReply(
            **common,
            trajectory_id="run1-a2",
            ok=False,
            sample_index=41,
            pose=[0.47, 0.04, 0.17, 0.0, 0.0, -0.9],
            reason_kind="singularity",
            reason="unreachable: IK failed (near a singularity: smallest singular value 0.021)",
        ),
        ExecutorInfo(
            **common,
            robot="mock-6dof",
            dof=6,
            joint_limits=[[-3.14, 3.14]] * 6,
            max_tcp_speed_m_s=0.5,
            dh=[[0.0, 0.3, 0.0, 1.5708]] * 6,
            features=["reset_scene"],
            scene="part_extraction",
        ),
        Heartbeat(**common, role="planner", period_s=0.1),
        JobRequest(**common, task="part_extraction", method="proposed", seed=1),
        JobReply(**common, accepted=True, run_id="run1"),
        JobEvent(
            **common,
            run_id="run1",
            event="corrected",
            attempt=1,
            n_contacts=1,
            cost_before=3.2,
            cost_after=0.4,
            optimisation_s=0.03,
            distance_m=0.05,
            message="control points re-optimised",
        ),
    ]
    return {type(m).KIND: m for m in msgs}
