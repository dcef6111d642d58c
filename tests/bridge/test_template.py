"""The hardware template: imports, reports its limits, and says where hardware calls go."""

from __future__ import annotations

import numpy as np
import pytest

from touchpath.bridge.template import HardwareExecutorTemplate
from touchpath.protocol.examples import straight_trajectory


def _template() -> HardwareExecutorTemplate:
    return HardwareExecutorTemplate(
        robot="my-arm",
        joint_limits=[(-3.0, 3.0)] * 6,
        workspace=([-1.0, -1.0, 0.0], [1.0, 1.0, 1.5]),
        max_tcp_speed_m_s=0.25,
    )


def test_template_info_needs_no_hardware() -> None:
    """info() works before any hardware call is filled in."""
    info = _template().info()
    assert info.dof == 6 and info.max_tcp_speed_m_s == 0.25


def test_template_rejects_before_touching_hardware() -> None:
    """A too-fast path is rejected by the shared checks before any hardware call."""
    traj = straight_trajectory(speed_m_s=0.1)
    fast = traj.model_copy(update={"times": [t / 100 for t in traj.times]})

    class Encoders(HardwareExecutorTemplate):
        """Only the encoders are filled in: motion would raise NotImplementedError."""

        def read_joints(self) -> np.ndarray:
            return np.zeros(6)

    template = Encoders("my-arm", [(-3.0, 3.0)] * 6, ([-1.0, -1.0, 0.0], [1.0, 1.0, 1.5]), 0.25)
    result = template.execute(fast, lambda: False)
    assert result.outcome == "rejected" and "speed" in result.reason


def test_template_hardware_calls_raise_not_implemented_with_hint() -> None:
    """An unfilled hardware call raises NotImplementedError saying what to implement."""
    with pytest.raises(NotImplementedError, match="joint encoders"):
        _template().state()
