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
