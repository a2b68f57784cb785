"""ddgkit: discrete differential geometry of curves and triangle meshes.

Every public function is re-exported here under a unique flat name, so that
``import ddgkit as ddg; ddg.cotan_laplacian(V, F)`` works as it does in libigl
and gpytoolbox. Conventions (sign of the Laplacian, integrated versus
pointwise, edge numbering) are in ``docs/conventions.md``.
"""

from __future__ import annotations

__version__ = "0.1.0"

from . import errors
from .errors import (
    CurveError,
    DDGError,
    DegenerateError,
    FileFormatError,
    MeshError,
    NonManifoldError,
    ParameterError,
)

# --- mesh (edges, halfedges, topology, checks) ---
from .mesh.edges import (
    boundary_edges,
    boundary_vertex_mask,
    edge_face_adjacency,
    edges,
    face_edges,
)
# --- end mesh ---

# --- geometry (metric, areas, angles, cotangents) ---
from .geometry.angles import corner_angles, corner_angles_intrinsic
from .geometry.areas import (
    face_areas,
    face_areas_intrinsic,
    total_area,
    vertex_areas,
    vertex_areas_intrinsic,
)
from .geometry.cotan import corner_cotangents, corner_cotangents_intrinsic
from .geometry.metric import (
    check_triangle_inequality,
    edge_lengths,
    face_edge_lengths,
    mollify_lengths,
    triangle_inequality_violations,
)
# --- end geometry ---

# --- operators ---
from .operators.laplacian import cotan_laplacian, cotan_laplacian_intrinsic
from .operators.mass import mass_matrix, mass_matrix_intrinsic
# --- end operators ---

# --- shapes ---
from .shapes import (
    circle,
    cylinder,
    disk,
    ellipse,
    grid,
    helix,
    icosphere,
    torus,
    trefoil,
    uv_sphere,
)
# --- end shapes ---

__all__ = [
    "__version__",
    "errors",
    "DDGError",
    "ParameterError",
    "MeshError",
    "DegenerateError",
    "NonManifoldError",
    "FileFormatError",
    "CurveError",
    # mesh
    "edges",
    "face_edges",
    "edge_face_adjacency",
    "boundary_edges",
    "boundary_vertex_mask",
    # end mesh
    # geometry
    "face_edge_lengths",
    "edge_lengths",
    "triangle_inequality_violations",
    "check_triangle_inequality",
    "mollify_lengths",
    "face_areas",
    "face_areas_intrinsic",
    "total_area",
    "vertex_areas",
    "vertex_areas_intrinsic",
    "corner_angles",
    "corner_angles_intrinsic",
    "corner_cotangents",
    "corner_cotangents_intrinsic",
    # end geometry
    # operators
    "cotan_laplacian",
    "cotan_laplacian_intrinsic",
    "mass_matrix",
    "mass_matrix_intrinsic",
    # end operators
    # shapes
    "icosphere",
    "uv_sphere",
    "torus",
    "grid",
    "disk",
    "cylinder",
    "circle",
    "ellipse",
    "helix",
    "trefoil",
    # end shapes
]
