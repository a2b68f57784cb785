"""ddgkit.mesh: connectivity and topology of triangle meshes (SCOPE S2-S5).

* :mod:`~ddgkit.mesh.edges` owns the global edge numbering;
* :mod:`~ddgkit.mesh.halfedge` builds half-edges and ordered traversals;
* :mod:`~ddgkit.mesh.topology` counts (Euler characteristic, genus, pieces);
* :mod:`~ddgkit.mesh.checks` tests manifoldness and orientation.

Immersion and embedding need positions and live in
:mod:`ddgkit.geometry.embedding`.
"""

from __future__ import annotations

from .checks import (
    Orientation,
    check_manifold,
    is_manifold,
    is_orientable,
    is_oriented,
    orient,
)
from .edges import (
    EdgeTopology,
    boundary_edges,
    boundary_vertex_mask,
    edge_face_adjacency,
    edge_topology,
    edges,
    face_edges,
)
from .halfedge import (
    Halfedges,
    VertexRings,
    boundary_loops,
    halfedges,
    vertex_face_rings,
    vertex_faces,
    vertex_neighbors,
)
from .polygons import PolygonMesh, polygon_mesh
from .topology import (
    ConnectedComponents,
    connected_components,
    euler_characteristic,
    genus,
    n_boundary_loops,
)

__all__ = [
    # polygons
    "PolygonMesh",
    "polygon_mesh",
    # edges
    "EdgeTopology",
    "edge_topology",
    "edges",
    "face_edges",
    "edge_face_adjacency",
    "boundary_edges",
    "boundary_vertex_mask",
    # halfedge
    "Halfedges",
    "VertexRings",
    "halfedges",
    "vertex_neighbors",
    "vertex_faces",
    "vertex_face_rings",
    "boundary_loops",
    # topology
    "ConnectedComponents",
    "euler_characteristic",
    "genus",
    "connected_components",
    "n_boundary_loops",
    # checks
    "Orientation",
    "check_manifold",
    "is_manifold",
    "is_oriented",
    "is_orientable",
    "orient",
]
