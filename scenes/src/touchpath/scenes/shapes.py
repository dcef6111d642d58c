"""Shapes MuJoCo has no primitive for, built from convex primitives (numpy only).

``hollow_cone_staves`` gives the yarn cone of the yarn-cone-removal task: a truncated cone
with an axial bore (the paper tube that slides over the creel's peg). A hollow body is not
convex, so one mesh or one primitive cannot hold a peg inside it; instead each of
``n_layers`` axial slices is a ring of ``n_sides`` boxes ("staves") between the bore and the
outer surface. The outer surface is the regular ``n_sides``-gon circumscribing the cone's
radius at the slice's mid-height; the bore is the ``n_sides``-gon whose flats lie at
``bore_radius`` (for a tapered bore, ``bore_radius_end`` given: at the bore's radius at the
slice's mid-height).

The returned dicts are ``HeldGeom`` fields (``touchpath.scenes.task``): positions in the frame whose
origin is on the cone axis at ``z0`` with z along the axis, half-sizes in m, quaternions
``[x, y, z, w]``.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["hollow_cone_staves"]


def hollow_cone_staves(
    *,
    radius_start: float,
    radius_end: float,
    length: float,
    bore_radius: float,
    z0: float = 0.0,
    n_sides: int = 8,
    n_layers: int = 3,
    rgba: tuple[float, float, float, float] = (0.93, 0.86, 0.55, 1.0),
    bore_radius_end: float | None = None,
    friction: float | None = None,
) -> list[dict[str, Any]]:
    """Boxes approximating a hollow truncated cone along z from ``z0`` to ``z0 + length``.

    ``radius_start`` is the outer radius (m) at ``z0``, ``radius_end`` at the far end.
    ``bore_radius`` is the bore's radius at ``z0``; ``bore_radius_end`` (default: the same, a
    cylindrical bore) its radius at the far end, for a tapered bore like a real cone tube's.
    Each slice's staves start at the bore radius at the slice's mid-height. ``friction``, if
    given, is set as every stave's sliding friction (``HeldGeom.friction``).
    """
    bore_end = bore_radius if bore_radius_end is None else bore_radius_end
    if not 0.0 < bore_radius < radius_start or not 0.0 < bore_end < radius_end:
        raise ValueError("bore radii must be positive and below the outer radii at both ends")
    if n_sides < 3 or n_layers < 1 or length <= 0.0:
        raise ValueError("need n_sides >= 3, n_layers >= 1, length > 0")
    half_angle = math.pi / n_sides
    slice_half = length / (2 * n_layers)
    geoms: list[dict[str, Any]] = []
    for k in range(n_layers):
        z_mid = z0 + (2 * k + 1) * slice_half
        frac = (z_mid - z0) / length
        r_out = radius_start + frac * (radius_end - radius_start)
        r_in = bore_radius + frac * (bore_end - bore_radius)
        radial_half = (r_out - r_in) / 2
        # Half-width so that neighbouring staves meet at the outer polygon's corners.
        tangential_half = r_out * math.tan(half_angle)
        for j in range(n_sides):
            a = 2 * half_angle * j
            r_mid = r_in + radial_half
            geom: dict[str, Any] = {
                "type": "box",
                "name": f"cone_l{k}_s{j}",
                "size": [round(radial_half, 6), round(tangential_half, 6), slice_half],
                "pos": [round(r_mid * math.cos(a), 6), round(r_mid * math.sin(a), 6), z_mid],
                # Rotation about the cone axis by a: the stave's x axis points outwards.
                "quat_xyzw": [0.0, 0.0, round(math.sin(a / 2), 9), round(math.cos(a / 2), 9)],
                "rgba": list(rgba),
            }
            if friction is not None:
                geom["friction"] = friction
            geoms.append(geom)
    return geoms
