"""Reading and writing triangle meshes: OFF, OBJ, PLY and STL (SCOPE S1).

:func:`read_mesh` and :func:`write_mesh` choose the format from the file
extension; the per-format functions take the same arguments. Every reader
returns ``V`` as a ``(n, 3)`` float64 array and ``F`` as a ``(m, 3)`` int64
array of 0-based triangles. Polygons are triangulated only on request
(``triangulate=True``), never silently, and every parse error is a
:class:`~ddgkit.errors.FileFormatError` whose message starts with
``path:line:`` (or ``path: byte N:`` in a binary file).

Polygon meshes (SCOPE P4): ``read_mesh(path, polygons=True)`` keeps the faces
of an OBJ, OFF or PLY file as read and returns a
:class:`~ddgkit.mesh.polygons.PolygonMesh`; ``write_mesh(path, P)`` writes one.

Point clouds (SCOPE P1): :func:`read_points` and :func:`write_points` read and
write points with optional normals as PLY (vertex element), XYZ or NPY.
"""

from __future__ import annotations

from .generic import MESH_FORMATS, read_mesh, write_mesh
from .obj import read_obj, write_obj
from .off import read_off, write_off
from .ply import read_ply, write_ply
from .points import POINT_FORMATS, read_points, write_points
from .polygons import triangulate_polygons
from .stl import read_stl, write_stl

__all__ = [
    "MESH_FORMATS",
    "read_mesh",
    "write_mesh",
    "read_off",
    "write_off",
    "read_obj",
    "write_obj",
    "read_ply",
    "write_ply",
    "read_stl",
    "write_stl",
    "triangulate_polygons",
    "POINT_FORMATS",
    "read_points",
    "write_points",
]
