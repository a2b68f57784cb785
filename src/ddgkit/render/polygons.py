"""Pictures of polygon meshes with their own edges (SCOPE P6).

A :class:`~ddgkit.PolygonMesh` is shaded through a fan triangulation of each
polygon and drawn with its polygon edges (not the fan's diagonals) as line
segments over the surface, by :func:`~ddgkit.render.render_mesh`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_flag
from ..errors import ParameterError
from ..mesh.polygons import PolygonMesh
from .png import save_png
from .raster import RenderedImage, _as_segments, render_mesh

__all__ = ["fan_triangles", "polygon_edge_segments", "render_polygon_mesh",
           "render_polygon_mesh_png"]

_EDGE_COLOR = (0.12, 0.12, 0.12)


def _check(mesh: Any) -> PolygonMesh:
    if not isinstance(mesh, PolygonMesh):
        raise ParameterError(f"`mesh` must be a PolygonMesh (read_mesh(path, polygons=True)); "
                             f"got {type(mesh).__name__}", parameter="mesh")
    return mesh


def fan_triangles(mesh: PolygonMesh) -> tuple[IndexArray, IndexArray]:
    """Fan triangulation of every polygon from its first corner, and each triangle's polygon.

    Face ``(c_0, ..., c_{k-1})`` becomes ``(c_0, c_j, c_{j+1})`` for
    ``j = 1 .. k - 2`` (exact for convex and star-shaped polygons seen from
    ``c_0``; enough for shading).

    Parameters
    ----------
    mesh : PolygonMesh
        The polygon mesh.

    Returns
    -------
    F : (t, 3) numpy.ndarray of int64
        ``t = sum(k_f - 2)`` triangles, polygon after polygon.
    face : (t,) numpy.ndarray of int64
        The polygon of each triangle.

    Raises
    ------
    ParameterError
        If ``mesh`` is not a :class:`~ddgkit.PolygonMesh`.

    Notes
    -----
    Cost O(c) for ``c`` corners.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> F, face = fan_triangles(ddg.polygon_mesh(np.eye(3).tolist() + [[1, 1, 1]],
    ...                                          [[0, 1, 3, 2]]))
    >>> F.tolist(), face.tolist()
    ([[0, 1, 3], [0, 3, 2]], [0, 0])
    """
    P = _check(mesh)
    owner = P.owner
    c = np.arange(P.indices.size, dtype=np.int64)
    first = P.offsets[:-1][owner]
    inner = (c > first) & (c < P.offsets[1:][owner] - 1)
    ci = c[inner]
    F = np.stack([P.indices[first[inner]], P.indices[ci], P.indices[ci + 1]], axis=1)
    return F, owner[inner]


def polygon_edge_segments(mesh: PolygonMesh) -> FloatArray:
    """The polygon edges of a mesh as 3D segments, for ``render_mesh(..., lines=...)``.

    Parameters
    ----------
    mesh : PolygonMesh
        The polygon mesh.

    Returns
    -------
    (e, 2, 3) numpy.ndarray of float64
        One segment per polygon edge (:attr:`~ddgkit.PolygonMesh.edges`).

    Raises
    ------
    ParameterError
        If ``mesh`` is not a :class:`~ddgkit.PolygonMesh`.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> polygon_edge_segments(ddg.quad_grid(2, 2)).shape
    (12, 2, 3)
    """
    P = _check(mesh)
    return P.V[P.edges]


def render_polygon_mesh(
    mesh: PolygonMesh,
    scalars: ArrayLike | None = None,
    *,
    per: Literal["vertex", "face"] = "vertex",
    edges: bool = True,
    edge_color: Sequence[float] = _EDGE_COLOR,
    edge_width: float = 1.0,
    lines: ArrayLike | None = None,
    **options: Any,
) -> RenderedImage:
    """Picture of a polygon mesh: shaded polygons with their own edges drawn over them.

    The polygons are shaded through :func:`fan_triangles` (a per-face field
    colours every triangle of its polygon) and each polygon edge is drawn
    once as a depth-tested line (a hidden edge does not show), so a quad mesh
    shows its quads, not the triangles' diagonals.

    Parameters
    ----------
    mesh : PolygonMesh
        The mesh (e.g. ``read_mesh(path, polygons=True)``, :func:`ddgkit.quad_sphere`).
    scalars : (n,) or (m,) array_like of float, optional
        One value per vertex, or per polygon with ``per="face"``.
    per : {"vertex", "face"}
        Where ``scalars`` lives.
    edges : bool
        Draw the polygon edges.
    edge_color : (3,) sequence of float
        Their colour in ``[0, 1]``.
    edge_width : float
        Their width in output pixels.
    lines : (k, 2, 3) array_like of float, optional
        More segments (arrows, paths), drawn with the edges in ``edge_color``.
    **options
        Options of :func:`~ddgkit.render.render_mesh` (``views``, ``cmap``,
        ``limits``, ``isolines``, ``label``, ``width``, ``height``, ...).

    Returns
    -------
    image : (height, width, 3) or (height, width, 4) RenderedImage of uint8

    Raises
    ------
    MeshError, ParameterError
        As :func:`~ddgkit.render.render_mesh`; a ``mesh`` that is not a
        :class:`~ddgkit.PolygonMesh`, or per-face ``scalars`` of the wrong
        length (names the number of polygons).

    See Also
    --------
    render_mesh : The same for triangle meshes (``wireframe=True`` draws triangle edges).

    Notes
    -----
    Cost that of :func:`~ddgkit.render.render_mesh` on the ``sum(k_f - 2)``
    fan triangles plus O(e) line samples.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> Q = ddg.quad_sphere(4)
    >>> img = render_polygon_mesh(Q, Q.V[:, 2], width=64, height=48, colorbar=False)
    >>> img.shape
    (48, 64, 3)
    """
    P = _check(mesh)
    F, face = fan_triangles(P)
    where = per
    vals = scalars
    if scalars is not None and per == "face":
        a = np.asarray(scalars)
        if a.shape != (P.n_faces,):
            raise ParameterError(f"`scalars` with per='face' must have shape ({P.n_faces},) "
                                 f"(one per polygon); got {a.shape}", parameter="scalars")
        vals = a[face]
    segs = []
    if as_flag(edges, "edges") and P.n_faces:
        segs.append(polygon_edge_segments(P))
    if lines is not None:
        segs.append(_as_segments(lines))
    drawn = np.concatenate(segs) if segs else None
    return render_mesh(P.V, F, vals, per=where, lines=drawn, line_color=edge_color,
                       line_width=edge_width, **options)


def render_polygon_mesh_png(
    path: str | os.PathLike[str], mesh: PolygonMesh, scalars: ArrayLike | None = None,
    **options: Any,
) -> Path:
    """Render a polygon mesh with :func:`render_polygon_mesh` and write the picture as PNG.

    Parameters
    ----------
    path : str or path-like
        Output file.
    mesh : PolygonMesh
        The mesh.
    scalars : (n,) or (m,) array_like of float, optional
        Field shown as colour.
    **options
        Options of :func:`render_polygon_mesh`.

    Returns
    -------
    path : pathlib.Path
        The file written.

    Raises
    ------
    MeshError, ParameterError
        As :func:`render_polygon_mesh`.
    OSError
        If the file cannot be written.

    Examples
    --------
    >>> import os, tempfile
    >>> import ddgkit as ddg
    >>> out = render_polygon_mesh_png(os.path.join(tempfile.mkdtemp(), "q.png"),
    ...                               ddg.quad_torus(12, 6), width=96, height=64)
    >>> out.stat().st_size > 0
    True
    """
    return save_png(path, render_polygon_mesh(mesh, scalars, **options))
