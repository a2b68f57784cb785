"""Discrete curves: polylines in the plane and in space (thesis chapter 2; SCOPE C1-C8, A1).

A curve is an array ``P`` of ``k`` points, ``(k, 2)`` or ``(k, 3)``; every
function takes the keyword-only flag ``closed`` (default ``False``). Open
curves have ``k - 1`` edges, closed ones ``k`` (the last joins point ``k - 1``
to point ``0``; the first point is not repeated). Per-edge results have one
row per edge and per-point results one row per point; the end points of an
open curve get curvature ``0``.

Modules: :mod:`~ddgkit.curves.polyline` (regularity, lengths, arc length),
:mod:`~ddgkit.curves.frames` (tangents, normals, Frenet and parallel-transport
frames), :mod:`~ddgkit.curves.curvature` (turning angles, curvature variants,
turning number), :mod:`~ddgkit.curves.torsion`,
:mod:`~ddgkit.curves.reconstruct` (fundamental theorem),
:mod:`~ddgkit.curves.flow` (Laplacian smoothing) and
:mod:`~ddgkit.curves.io` (curve files).
"""

from __future__ import annotations

from .curvature import (
    CURVATURE_KINDS,
    curve_curvature,
    curve_curvature_vectors,
    total_turning,
    turning_angles,
    turning_number,
)
from .flow import CurveSmoother, curve_laplacian, curve_mass_matrix, smooth_curve
from .frames import (
    CurveFrame,
    curve_normals,
    curve_tangents,
    frenet_frame,
    parallel_transport_frame,
)
from .io import read_curve, write_curve
from .polyline import (
    check_regular,
    curve_dual_lengths,
    curve_edge_lengths,
    curve_edge_vectors,
    curve_length,
    is_arclength,
    is_regular,
    resample_arclength,
)
from .reconstruct import reconstruct_plane_curve, reconstruct_space_curve
from .torsion import torsion, torsion_angles

__all__ = [
    # polyline (C1, C2)
    "check_regular",
    "is_regular",
    "curve_edge_vectors",
    "curve_edge_lengths",
    "curve_length",
    "curve_dual_lengths",
    "is_arclength",
    "resample_arclength",
    # frames (C3)
    "CurveFrame",
    "curve_tangents",
    "curve_normals",
    "frenet_frame",
    "parallel_transport_frame",
    # curvature (C4, C5)
    "CURVATURE_KINDS",
    "turning_angles",
    "curve_curvature",
    "curve_curvature_vectors",
    "total_turning",
    "turning_number",
    # torsion (C6)
    "torsion_angles",
    "torsion",
    # reconstruction (C7)
    "reconstruct_plane_curve",
    "reconstruct_space_curve",
    # smoothing (C8, A1)
    "curve_laplacian",
    "curve_mass_matrix",
    "CurveSmoother",
    "smooth_curve",
    # files
    "read_curve",
    "write_curve",
]
