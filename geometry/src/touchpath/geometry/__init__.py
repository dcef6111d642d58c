"""Geometry shared by the protocol, the method and the simulator, in NumPy alone.

Imports nothing of ours and nothing but NumPy (an import-linter contract), so the protocol a
bridge author installs can depend on it. Frames and units as in docs/conventions.md: ``base``
frame, z up, metres, radians, quaternions ``[x, y, z, w]``.

* ``rotations``: ``quat_xyzw_to_matrix``.
* ``dh``: a standard DH row (``DHRow``) and the paper's Table A1 (``PAPER_DH``).
* ``path``: ``polyline_length`` and ``segment_speeds`` of sampled poses.
* ``box``: ``Box``, an axis-aligned obstacle, and how far points are inside it.
* ``workspace``: ``Workspace``, the reach sphere about the shoulder above a floor.
"""

from touchpath.geometry.box import Box
from touchpath.geometry.dh import PAPER_DH, DHRow
from touchpath.geometry.path import polyline_length, segment_speeds
from touchpath.geometry.rotations import quat_xyzw_to_matrix
from touchpath.geometry.workspace import Workspace

__all__ = [
    "PAPER_DH",
    "Box",
    "DHRow",
    "Workspace",
    "polyline_length",
    "quat_xyzw_to_matrix",
    "segment_speeds",
]
