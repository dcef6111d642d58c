"""Geometry shared by the protocol, the method and the simulator, in NumPy alone.

Imports nothing of ours and nothing but NumPy (an import-linter contract), so the protocol a
bridge author installs can depend on it. Frames and units as in docs/conventions.md: ``base``
frame, z up, metres, radians, quaternions ``[x, y, z, w]``.

* ``rotations``: ``quat_xyzw_to_matrix``.
* ``dh``: a standard DH row (``DHRow``) and the paper's Table A1 (``PAPER_DH``).
* ``path``: ``polyline_length`` of sampled poses.
* ``workspace``: ``Workspace``, the reach sphere about the shoulder above a floor.
"""

from touchpath.geometry.dh import PAPER_DH, DHRow
from touchpath.geometry.path import polyline_length
from touchpath.geometry.rotations import quat_xyzw_to_matrix
from touchpath.geometry.workspace import Workspace

__all__ = ["PAPER_DH", "DHRow", "Workspace", "polyline_length", "quat_xyzw_to_matrix"]
