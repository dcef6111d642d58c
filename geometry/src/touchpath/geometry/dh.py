"""The paper's arm as a standard DH table (Table A1), the one source of its numbers.

Link i is ``Rot_z(theta_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)`` with
``theta_i = q_i + offset_i``. The simulator uses the rows (``touchpath.simulator.arm``), the
method the same numbers as an (n, 4) array (``touchpath.method.dh_ik.PAPER_ARM_DH``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["PAPER_DH", "DHRow"]


class DHRow(NamedTuple):
    """One row of a standard DH table: joint angle offset (rad), d (m), a (m), alpha (rad)."""

    offset: float
    d: float
    a: float
    alpha: float


# Table A1 of the paper: theta_i = q_i + offset_i.
PAPER_DH: tuple[DHRow, ...] = (
    DHRow(-np.pi / 2, 0.106, 0.0, np.pi / 2),
    DHRow(np.pi / 2, 0.140, 0.428, np.pi),
    DHRow(np.pi / 2, 0.135, 0.0, np.pi / 2),
    DHRow(0.0, 0.428, 0.0, np.pi / 2),
    DHRow(0.0, 0.111, 0.0, -np.pi / 2),
    DHRow(np.pi / 2, 0.076, 0.0, 0.0),
)
