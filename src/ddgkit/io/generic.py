"""Format-independent mesh reading and writing (SCOPE S1)."""

from __future__ import annotations

import os
from typing import Literal, overload

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import mesh_arrays, mesh_function
from ..errors import MeshError, ParameterError
from ..mesh.polygons import PolygonMesh
from ._common import PathLike, as_flag, as_path, fail, memory_guard, merge_coincident
from .obj import read_obj, write_obj
from .off import read_off, write_off
from .ply import read_ply, write_ply
from .polygon_mesh import read_polygon_mesh, write_polygon_mesh
from .stl import read_stl, write_stl

__all__ = ["read_mesh", "write_mesh", "MESH_FORMATS"]

#: the formats ddgkit reads and writes, by file extension
MESH_FORMATS = ("off", "obj", "ply", "stl")


def _format(path: str, fmt: str | None) -> str:
    if fmt is not None:
        if not isinstance(fmt, str) or fmt.lower().lstrip(".") not in MESH_FORMATS:
            raise ParameterError(f"`format` must be one of {', '.join(map(repr, MESH_FORMATS))}; "
                                 f"got {fmt!r}", parameter="format")
        return fmt.lower().lstrip(".")
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if ext not in MESH_FORMATS:
        fail(path, f"unknown mesh file extension {ext and '.' + ext or '(none)'!r}; expected "
             f"{', '.join('.' + f for f in MESH_FORMATS)} (or pass format=)")
    return ext


@overload
def read_mesh(path: PathLike, *, triangulate: bool = ..., merge_vertices: bool = ...,
              format: str | None = ..., polygons: Literal[False] = ...
              ) -> tuple[FloatArray, IndexArray]: ...


@overload
def read_mesh(path: PathLike, *, triangulate: bool = ..., merge_vertices: bool = ...,
              format: str | None = ..., polygons: Literal[True]) -> PolygonMesh: ...


def read_mesh(
    path: PathLike,
    *,
    triangulate: bool = False,
    merge_vertices: bool = False,
    format: str | None = None,
    polygons: bool = False,
) -> tuple[FloatArray, IndexArray] | PolygonMesh:
    r"""Vertices and triangles (or polygons) of a mesh file (OFF, OBJ, PLY or STL).

    The format comes from the extension (case-insensitive) unless ``format``
    is given, and the file is read by :func:`read_off`, :func:`read_obj`,
    :func:`read_ply` or :func:`read_stl`. The result is a triangle mesh

    .. math::

        V \in \mathbb{R}^{n \times 3}, \qquad F \in \{0, \dots, n-1\}^{m \times 3}.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read.
    triangulate : bool
        Fan-triangulate polygons (see :func:`triangulate_polygons`). Without
        it a face with more than three corners is an error naming its line;
        polygons are never triangulated silently. STL holds only triangles.
    merge_vertices : bool
        Merge vertices with exactly equal coordinates (first occurrence kept,
        in order of appearance). Mostly useful for STL, which stores three
        vertices per facet.
    format : {'off', 'obj', 'ply', 'stl'}, optional
        Override the extension.
    polygons : bool
        Keep the faces as read and return a
        :class:`~ddgkit.mesh.polygons.PolygonMesh` (face offsets and
        indices); ``triangulate`` and ``merge_vertices`` are then not
        allowed. A face with fewer than 3 corners, a repeated corner or an
        index out of range is an error naming the face. STL holds only
        triangles, each read as a polygon of 3 corners.

    Returns
    -------
    V : (n, 3) numpy.ndarray of float64
        Vertex positions.
    F : (m, 3) numpy.ndarray of int64
        Triangles as 0-based indices into ``V``.
    P : PolygonMesh
        Instead of ``(V, F)`` with ``polygons=True``.

    Raises
    ------
    FileFormatError
        For an unknown extension, or a file that cannot be parsed; the
        message starts with ``path:line:`` (text) or ``path: byte N:``
        (binary) and ``.path``, ``.line``, ``.offset`` are set. Also for a
        file that is not a regular file, or whose arrays (or the merge of
        ``merge_vertices``) do not fit in memory: no ``MemoryError``
        escapes.
    ParameterError
        For an unknown ``format`` or a non-bool flag.
    OSError
        If the file cannot be opened.

    See Also
    --------
    write_mesh, read_off, read_obj, read_ply, read_stl

    Notes
    -----
    O(bytes) time; peak memory at most about 4 times the file's size plus
    ``V`` and ``F`` (each reader's Notes). ``merge_vertices`` adds an
    O(n log n) sort of the vertex rows.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tet.PLY"
    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    >>> F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    >>> write_mesh(path, V, F)
    >>> V2, F2 = read_mesh(path)
    >>> bool(np.array_equal(V, V2) and np.array_equal(F, F2))
    True

    A quad kept as a quad:

    >>> import ddgkit as ddg
    >>> write_mesh(path.with_suffix(".obj"), ddg.quad_grid(2, 1))
    >>> read_mesh(path.with_suffix(".obj"), polygons=True).counts.tolist()
    [4, 4]
    """
    p = as_path(path)
    fmt = _format(p, format)
    triangulate = as_flag(triangulate, "triangulate")
    merge_vertices = as_flag(merge_vertices, "merge_vertices")
    if as_flag(polygons, "polygons"):
        if triangulate or merge_vertices:
            raise ParameterError("`polygons=True` keeps the faces as read; it takes neither "
                                 "`triangulate` nor `merge_vertices`", parameter="polygons")
        if fmt == "stl":
            V, F = read_stl(p)
            return PolygonMesh(V, np.arange(0, 3 * F.shape[0] + 1, 3), F.reshape(-1))
        return read_polygon_mesh(p, fmt)
    if fmt == "stl":
        return read_stl(p, merge_vertices=merge_vertices)
    reader = {"off": read_off, "obj": read_obj, "ply": read_ply}[fmt]
    V, F = reader(p, triangulate=triangulate, merge_vertices=False)
    if merge_vertices:
        with memory_guard(p):
            V, F = merge_coincident(V, F)
    return V, F


def write_mesh(
    path: PathLike,
    V: ArrayLike | PolygonMesh,
    F: ArrayLike | None = None,
    *,
    binary: bool | None = None,
    format: str | None = None,
) -> None:
    r"""Write a triangle mesh (or a polygon mesh) as OFF, OBJ, PLY or STL, chosen by extension.

    The format comes from the extension (case-insensitive) unless ``format``
    is given; the file is written by :func:`write_off`, :func:`write_obj`,
    :func:`write_ply` or :func:`write_stl`, which store

    .. math::

        V \in \mathbb{R}^{n \times 3}, \qquad F \in \{0, \dots, n-1\}^{m \times 3}.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (overwritten).
    V : (n, 3) array_like of float, or PolygonMesh
        Vertex positions; must be finite. Or a
        :class:`~ddgkit.mesh.polygons.PolygonMesh` (without ``F``), written
        with each face's own number of corners to OBJ, OFF or PLY (STL holds
        only triangles: an error).
    F : (m, 3) array_like of int
        Triangles as 0-based indices into ``V``.
    binary : bool, optional
        ``None`` (default) uses the format's usual form: ASCII for OFF and
        OBJ, binary for PLY (little-endian) and STL. ``True`` asks for binary
        (an error for OFF and OBJ), ``False`` for ASCII.
    format : {'off', 'obj', 'ply', 'stl'}, optional
        Override the extension.

    Returns
    -------
    None

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed, ``V`` is not finite, or ``F`` refers
        to a vertex that does not exist.
    FileFormatError
        For an unknown extension.
    ParameterError
        For an unknown ``format``, or ``binary=True`` with OFF or OBJ.

    See Also
    --------
    read_mesh

    Notes
    -----
    OFF, OBJ, PLY and ASCII STL are lossless for float64 coordinates; binary
    STL rounds them to float32 and, like ASCII STL, does not store shared
    vertices (see :func:`read_stl`).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tri.off"
    >>> write_mesh(path, [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> path.read_text().splitlines()[:2]
    ['OFF', '3 1 0']
    """
    if isinstance(V, PolygonMesh):
        if F is not None:
            raise ParameterError("write_mesh(path, P) takes a PolygonMesh without `F`",
                                 parameter="F")
        _write_polygons(path, V, binary, format)
        return
    if F is None and mesh_arrays(V) is None:
        raise MeshError("write_mesh needs the faces `F` with vertex positions `V` (or a mesh "
                        "object, or a PolygonMesh, alone)")
    if F is None:  # a mesh object (trimesh, meshio, ...) in place of V, F
        _write_triangles(path, V, binary=binary, format=format)  # type: ignore[call-arg]
        return
    _write_triangles(path, V, F, binary=binary, format=format)


def _write_polygons(path: PathLike, P: PolygonMesh, binary: bool | None,
                    format: str | None) -> None:
    p = as_path(path)
    fmt = _format(p, format)
    if binary is not None:
        binary = as_flag(binary, "binary")
    if fmt == "stl":
        raise ParameterError("STL holds only triangles; write a PolygonMesh as OBJ, OFF or PLY",
                             parameter="format")
    if fmt in ("off", "obj") and binary:
        raise ParameterError(f"ddgkit writes {fmt.upper()} as ASCII only; use binary=None "
                             "or False, or write PLY for a binary file", parameter="binary")
    write_polygon_mesh(p, fmt, P, True if binary is None else binary)


@mesh_function
def _write_triangles(
    path: PathLike,
    V: ArrayLike,
    F: ArrayLike,
    *,
    binary: bool | None = None,
    format: str | None = None,
) -> None:
    p = as_path(path)
    fmt = _format(p, format)
    if binary is not None:
        binary = as_flag(binary, "binary")
    if fmt in ("off", "obj"):
        if binary:
            raise ParameterError(f"ddgkit writes {fmt.upper()} as ASCII only; use binary=None "
                                 "or False, or write PLY or STL for a binary file",
                                 parameter="binary")
        (write_off if fmt == "off" else write_obj)(p, V, F)
    elif fmt == "ply":
        write_ply(p, V, F, binary=True if binary is None else binary)
    else:
        write_stl(p, V, F, binary=True if binary is None else binary)
