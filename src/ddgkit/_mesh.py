"""The thin, immutable :class:`Mesh` view (STYLE.md 4.2 c), for notebooks and scripts.

``m = ddg.Mesh(V, F)`` validates once and keeps read-only copies; then
``m.face_areas``, ``m.cotan_laplacian``, ``m.gaussian_curvature`` ... are the
public functions of the same names with their default options, computed on
first use and cached. The view adds no mathematics: each attribute's
documentation is one line naming the function it calls, and the functions
stay the source of truth (call them directly for non-default options).

``m.with_vertices(V2)`` is the same connectivity with new positions: it keeps
the caches that depend on ``F`` only (edges, half-edges, ``d0``, ``d1``,
boundary, components, ...) and recomputes the geometric ones on demand. This
is geometry-central's mesh / geometry split, without trimesh's hashing.

The backbone is ``m.intrinsic``, the :class:`~ddgkit.IntrinsicMesh` (edge
topology, cached with the connectivity, plus one length per edge, cached with
the geometry); ``m.edge_lengths`` and ``m.face_edge_lengths`` are read from it.

Validating once: ``m.V`` and ``m.F`` come from
:func:`ddgkit._validate.as_frozen_mesh`, so every public function given them
skips its input checks (``O(1)`` instead of ``O(n + m)``). The lab modules
(``summary``, ``report``, ``batch``) and the command line build one view and
pass it on.

Layers: this module sits above ``curvature`` / ``operators`` (whose functions
it caches) and below the solvers and applications, which may accept a view.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.sparse as sp

from . import curvature, mesh, operators
from ._typing import ArrayLike, FloatArray, IndexArray
from ._validate import as_frozen_mesh, mesh_arrays, mesh_function
from .errors import ParameterError
from .geometry import angles, areas, cotan, normals
from .geometry.intrinsic import IntrinsicMesh, intrinsic_mesh
from .geometry.volume import enclosed_volume

__all__ = ["Mesh"]


def _freeze(value: Any) -> Any:
    """Make the arrays inside a cached result read-only (lists become tuples)."""
    if isinstance(value, np.ndarray):
        value.flags.writeable = False
    elif sp.issparse(value):
        for a in (getattr(value, k, None) for k in ("data", "indices", "indptr", "row", "col")):
            if isinstance(a, np.ndarray):
                a.flags.writeable = False
    elif isinstance(value, list):
        return tuple(_freeze(v) for v in value)
    elif isinstance(value, tuple):
        for v in value:
            _freeze(v)
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            _freeze(getattr(value, f.name))
    return value


#: names of the cached attributes that depend on the connectivity only
_TOPOLOGICAL: set[str] = set()


def _topological(fn: Callable[..., Any]) -> functools.cached_property[Any]:
    """A cached attribute ``fn(F, n_vertices=n)``; kept by :meth:`Mesh.with_vertices`."""

    def get(self: Mesh) -> Any:
        return _freeze(fn(self._F, n_vertices=self._n))

    get.__name__ = fn.__name__
    get.__doc__ = f"``ddgkit.{fn.__name__}(F, n_vertices=n)`` (cached; topology only)."
    _TOPOLOGICAL.add(fn.__name__)
    return functools.cached_property(get)


def _geometric(fn: Callable[..., Any]) -> functools.cached_property[Any]:
    """A cached attribute ``fn(V, F)`` with the function's default options."""

    def get(self: Mesh) -> Any:
        return _freeze(fn(self._V, self._F))

    get.__name__ = fn.__name__
    get.__doc__ = f"``ddgkit.{fn.__name__}(V, F)`` with its defaults (cached)."
    return functools.cached_property(get)


class Mesh:
    """An immutable triangle mesh whose attributes are ddgkit's functions, cached.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles (indices into ``V``).

    Attributes
    ----------
    V : (n, 3) numpy.ndarray of float64
        Read-only copy of the positions; public functions given it (with
        ``F``) do not validate it again.
    F : (m, 3) numpy.ndarray of int64
        Read-only copy of the triangles.
    n_vertices, n_faces : int
        ``n`` and ``m``.
    intrinsic : IntrinsicMesh
        Edge topology (``edge_topology``, kept by :meth:`with_vertices`)
        and edge lengths (recomputed after it); ``edge_lengths`` and
        ``face_edge_lengths`` are read from it.

    Every other attribute is the public function of the same name called
    with the defaults, ``f(V, F)`` for geometry (``face_areas``,
    ``vertex_normals``, ``cotan_laplacian``, ``mass_matrix``,
    ``gaussian_curvature``, ``mean_curvature``, ``principal_curvatures``,
    ...) or ``f(F, n_vertices=n)`` for connectivity (``edges``,
    ``halfedges``, ``d0``, ``d1``, ``boundary_loops``, ``genus``, ...),
    computed on first access and cached; the arrays it returns are
    read-only (a list result comes back as a tuple). Conventions (sign,
    integrated or pointwise, edge numbering) are those of the functions.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed (as :func:`ddgkit.cotan_laplacian`).

    See Also
    --------
    Mesh.with_vertices : New positions, same connectivity, topology caches kept.

    Notes
    -----
    The view never changes after construction: setting or deleting an
    attribute raises ``AttributeError``, and the input arrays are copied, so
    changing them later does not reach the mesh. Attributes that raise (for
    example ``genus`` of a non-manifold mesh) raise every time, as the
    function does.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> m = ddg.Mesh(*ddg.icosphere(radius=1.0, subdivisions=3))
    >>> m.n_vertices, m.euler_characteristic, m.genus
    (642, 2, 0)
    >>> round(float(m.angle_defect.sum() / (4 * np.pi)), 12)
    1.0
    >>> E = m.edges  # computed now, and kept by with_vertices
    >>> m2 = m.with_vertices(2.0 * m.V)
    >>> m2.edges is E, round(m2.total_area / m.total_area, 12)
    (True, 4.0)
    """

    __slots__ = ("_V", "_F", "_n", "__dict__")
    _V: FloatArray
    _F: IndexArray
    _n: int

    @mesh_function
    def __init__(self, V: ArrayLike, F: ArrayLike) -> None:
        Vc, Fc = as_frozen_mesh(V, F)  # read-only, and recognised by the validators
        object.__setattr__(self, "_V", Vc)
        object.__setattr__(self, "_F", Fc)
        object.__setattr__(self, "_n", int(Vc.shape[0]))

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"a ddgkit.Mesh is immutable (cannot set {name!r})")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"a ddgkit.Mesh is immutable (cannot delete {name!r})")

    def __reduce__(self) -> tuple[type, tuple[FloatArray, IndexArray]]:
        """Pickle and copy as ``Mesh(V, F)``: the cached quantities are recomputed on use."""
        return (Mesh, (np.array(self._V), np.array(self._F)))

    def __repr__(self) -> str:
        return f"Mesh(n_vertices={self._n}, n_faces={self._F.shape[0]})"

    def _repr_html_(self) -> str:
        """A small table for Jupyter: counts and bounding box (O(n), nothing cached)."""
        F, V = self._F, self._V
        used = np.unique(F) if F.size else np.zeros(0, dtype=np.int64)
        lo = V[used].min(axis=0) if used.size else np.zeros(3)
        hi = V[used].max(axis=0) if used.size else np.zeros(3)
        rows = [("vertices", self._n), ("faces", F.shape[0]), ("unused vertices",
                self._n - used.size)] + [(f"{c} range", f"{a:.6g} .. {b:.6g}")
                                         for c, a, b in zip("xyz", lo, hi, strict=False)]
        body = "".join(f"<tr><th style='text-align:left'>{a}</th><td>{b}</td></tr>"
                       for a, b in rows)
        return f"<table><caption>ddgkit.Mesh</caption>{body}</table>"

    @property
    def V(self) -> FloatArray:
        """Vertex positions (read-only copy)."""
        return self._V

    @property
    def F(self) -> IndexArray:
        """Triangles (read-only copy)."""
        return self._F

    @property
    def n_vertices(self) -> int:
        """Number of vertices ``n``."""
        return self._n

    @property
    def n_faces(self) -> int:
        """Number of faces ``m``."""
        return int(self._F.shape[0])

    @classmethod
    def from_trimesh(cls, mesh: Any) -> Mesh:
        """A view of a ``trimesh.Trimesh``: its ``vertices`` and ``faces``, copied.

        ``Mesh(mesh)`` does the same; this spelling says what is expected.

        Parameters
        ----------
        mesh : trimesh.Trimesh
            Any object with ``vertices`` (n, 3) and ``faces`` (m, 3).

        Returns
        -------
        Mesh

        Raises
        ------
        ParameterError
            If ``mesh`` has no ``vertices`` and ``faces``.
        MeshError
            If they are malformed (as :class:`Mesh`).

        Examples
        --------
        >>> import trimesh
        >>> m = Mesh.from_trimesh(trimesh.creation.icosphere(subdivisions=1))
        >>> m.n_faces, m.euler_characteristic
        (80, 2)
        """
        if not (hasattr(mesh, "vertices") and hasattr(mesh, "faces")):
            raise ParameterError(f"expected a trimesh.Trimesh (vertices and faces), got "
                                 f"{type(mesh).__name__}", parameter="mesh")
        return cls(np.asarray(mesh.vertices), np.asarray(mesh.faces))

    def to_trimesh(self) -> Any:
        """This mesh as a ``trimesh.Trimesh`` (copies; trimesh's processing off).

        ``process=False`` keeps the vertices and faces as they are (trimesh
        would otherwise merge duplicate vertices and drop degenerate faces).

        Returns
        -------
        trimesh.Trimesh

        Raises
        ------
        ImportError
            If trimesh is not installed.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> tm = ddg.Mesh(*ddg.icosphere(subdivisions=1)).to_trimesh()
        >>> tm.faces.shape, bool(tm.is_watertight)
        ((80, 3), True)
        """
        import trimesh

        return trimesh.Trimesh(vertices=self._V.copy(), faces=self._F.copy(), process=False)

    @classmethod
    def from_meshio(cls, mesh: Any) -> Mesh:
        """A view of a ``meshio.Mesh``: its ``points`` and its triangle cells, copied.

        Parameters
        ----------
        mesh : meshio.Mesh
            A mesh with ``points`` and ``cells``; the blocks of type
            ``"triangle"`` are used, in order (other cells are ignored).

        Returns
        -------
        Mesh

        Raises
        ------
        ParameterError
            If ``mesh`` has no ``points`` and ``cells``.
        MeshError
            If it has no triangle cells, or they are malformed.

        Examples
        --------
        >>> import meshio
        >>> V, F = [[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], [[0, 1, 2], [1, 3, 2]]
        >>> mm = meshio.Mesh(V, [("vertex", [[0]]), ("triangle", F)])
        >>> Mesh.from_meshio(mm).n_faces
        2
        """
        if not (hasattr(mesh, "points") and hasattr(mesh, "cells")):
            raise ParameterError(f"expected a meshio.Mesh (points and cells), got "
                                 f"{type(mesh).__name__}", parameter="mesh")
        return cls(mesh)  # type: ignore[call-arg]  # read by mesh_arrays

    def to_meshio(self) -> Any:
        """This mesh as a ``meshio.Mesh`` with one ``"triangle"`` cell block (copies).

        Returns
        -------
        meshio.Mesh

        Raises
        ------
        ImportError
            If meshio is not installed.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> mm = ddg.Mesh(*ddg.icosphere(subdivisions=1)).to_meshio()
        >>> mm.cells[0].type, mm.cells[0].data.shape
        ('triangle', (80, 3))
        """
        import meshio

        return meshio.Mesh(self._V.copy(), [("triangle", self._F.copy())])

    def with_vertices(self, V: ArrayLike) -> Mesh:
        """The same connectivity with new positions, keeping the topology-only caches.

        Parameters
        ----------
        V : (n, 3) array_like of float
            New positions, one row per vertex of this mesh.

        Returns
        -------
        Mesh
            A new view. Cached connectivity attributes (``edges``,
            ``edge_topology``, ``halfedges``, ``d0``, ``d1``,
            ``boundary_loops``, ...) and ``F`` itself are shared with this
            one; geometric ones are recomputed on demand (``intrinsic``
            measures the new edge lengths on the shared ``edge_topology``,
            ``O(n + e)``).

        Raises
        ------
        ParameterError
            If ``V`` does not have this mesh's number of rows (names ``V``).
        MeshError
            If ``V`` is malformed (a non-finite coordinate names its vertex).

        Examples
        --------
        >>> import ddgkit as ddg
        >>> m = ddg.Mesh(*ddg.icosphere(radius=1.0, subdivisions=1))
        >>> d0 = m.d0
        >>> m.with_vertices(m.V + 1.0).d0 is d0
        True
        """
        shape = np.shape(V)
        if len(shape) != 2 or shape[0] != self._n:
            raise ParameterError(
                f"`V` must have one row per vertex of the mesh ({self._n}), got shape {shape}",
                parameter="V",
            )
        new = Mesh(V, self._F)
        for name in _TOPOLOGICAL & self.__dict__.keys():
            new.__dict__[name] = self.__dict__[name]
        return new

    # connectivity (kept by with_vertices) -------------------------------------
    edges = _topological(mesh.edges)
    edge_topology = _topological(mesh.edge_topology)
    face_edges = _topological(mesh.face_edges)
    halfedges = _topological(mesh.halfedges)
    vertex_faces = _topological(mesh.vertex_faces)
    vertex_neighbors = _topological(mesh.vertex_neighbors)
    boundary_edges = _topological(mesh.boundary_edges)
    boundary_vertex_mask = _topological(mesh.boundary_vertex_mask)
    boundary_loops = _topological(mesh.boundary_loops)
    n_boundary_loops = _topological(mesh.n_boundary_loops)
    connected_components = _topological(mesh.connected_components)
    euler_characteristic = _topological(mesh.euler_characteristic)
    genus = _topological(mesh.genus)
    is_manifold = _topological(mesh.is_manifold)
    is_orientable = _topological(mesh.is_orientable)
    is_oriented = _topological(mesh.is_oriented)
    d0 = _topological(operators.d0)
    d1 = _topological(operators.d1)
    uniform_laplacian = _topological(operators.uniform_laplacian)

    # the intrinsic layer: topology kept by with_vertices, lengths recomputed ---
    @functools.cached_property
    def intrinsic(self) -> IntrinsicMesh:
        """``ddgkit.intrinsic_mesh(V, F)``, on the cached ``edge_topology`` (cached)."""
        return _freeze(intrinsic_mesh(self._V, self._F, topology=self.edge_topology))

    @functools.cached_property
    def edge_lengths(self) -> FloatArray:
        """``ddgkit.edge_lengths(V, F)``, read from :attr:`intrinsic` (cached)."""
        return self.intrinsic.edge_lengths

    @functools.cached_property
    def face_edge_lengths(self) -> FloatArray:
        """``ddgkit.face_edge_lengths(V, F)``, read from :attr:`intrinsic` (cached)."""
        return _freeze(self.intrinsic.face_edge_lengths)

    # geometry (recomputed after with_vertices) --------------------------------
    face_areas = _geometric(areas.face_areas)
    total_area = _geometric(areas.total_area)
    vertex_areas = _geometric(areas.vertex_areas)
    face_normals = _geometric(normals.face_normals)
    vertex_normals = _geometric(normals.vertex_normals)
    vertex_vector_areas = _geometric(normals.vertex_vector_areas)
    corner_angles = _geometric(angles.corner_angles)
    corner_cotangents = _geometric(cotan.corner_cotangents)
    dihedral_angles = _geometric(angles.dihedral_angles)
    cotan_laplacian = _geometric(operators.cotan_laplacian)
    mass_matrix = _geometric(operators.mass_matrix)
    gradient_operator = _geometric(operators.gradient_operator)
    divergence_operator = _geometric(operators.divergence_operator)
    hodge0 = _geometric(operators.hodge0)
    hodge1 = _geometric(operators.hodge1)
    hodge2 = _geometric(operators.hodge2)
    angle_defect = _geometric(curvature.angle_defect)
    gaussian_curvature = _geometric(curvature.gaussian_curvature)
    gauss_bonnet = _geometric(curvature.gauss_bonnet)
    mean_curvature = _geometric(curvature.mean_curvature)
    principal_curvatures = _geometric(curvature.principal_curvatures)
    enclosed_volume = _geometric(enclosed_volume)


def mesh_input(V: ArrayLike | Mesh, F: ArrayLike | None) -> tuple[Mesh | None, Any, Any]:
    """``(mesh, V, F)`` of a solver's mesh argument: a mesh object alone, or ``V`` and ``F``.

    The solver classes take either form; given a :class:`Mesh` they use its
    validated arrays and its cached operators (no second validation or
    assembly). O(1). Another library's mesh (``trimesh.Trimesh``,
    ``meshio.Mesh``, ``pyvista.PolyData``; see
    :func:`ddgkit._validate.mesh_arrays`) gives its arrays.

    Parameters
    ----------
    V : Mesh, mesh object or (n, 3) array_like of float
        A mesh view, another library's mesh, or vertex positions.
    F : (m, 3) array_like of int or None
        Triangles; ``None`` exactly when ``V`` is a mesh object.

    Returns
    -------
    mesh : Mesh or None
        The view, when one was given (None for another library's mesh).
    V, F : array_like
        The view's read-only arrays, or the arguments unchanged (not validated).

    Raises
    ------
    ParameterError
        If a mesh object comes with ``F``, or arrays come without it.
    MeshError
        If a pyvista or meshio mesh holds no triangles (see ``mesh_arrays``).

    Examples
    --------
    >>> import ddgkit as ddg
    >>> m = ddg.Mesh(*ddg.icosphere(subdivisions=0))
    >>> mesh_input(m, None)[0] is m
    True
    """
    if isinstance(V, Mesh):
        if F is not None:
            raise ParameterError("give a ddgkit.Mesh alone, or `V` and `F`", parameter="F")
        return V, V.V, V.F
    arrays = mesh_arrays(V)  # a trimesh, meshio or pyvista mesh
    if arrays is not None:
        if F is not None:
            raise ParameterError("give a mesh object alone, or `V` and `F`", parameter="F")
        return None, *arrays
    if F is None:
        raise ParameterError(
            "`F` is missing: give `V` and `F`, or a ddgkit.Mesh alone", parameter="F"
        )
    return None, V, F
