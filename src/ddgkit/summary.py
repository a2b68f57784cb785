"""One-dictionary summaries of a mesh, shared by ``ddgkit info``, ``batch`` and ``report``.

The summary holds the topology (counts, pieces, boundary loops, Euler
characteristic, genus, manifold / orientable / immersed flags), the area and
bounding box, the Gauss-Bonnet check and curvature statistics. Every entry is
a plain Python scalar (or ``None`` where it is undefined, e.g. the genus of a
non-manifold mesh), so rows serialise to CSV, JSON and Parquet unchanged.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ._frame import column_extremes
from ._mesh import Mesh
from ._typing import ArrayLike
from ._validate import as_count, mesh_arrays
from .errors import DDGError, ParameterError

__all__ = ["mesh_summary", "summary_fields"]

_BASE_FIELDS = (
    "n_vertices",
    "n_edges",
    "n_faces",
    "n_unreferenced_vertices",
    "components",
    "boundary_loops",
    "euler_characteristic",
    "genus",
    "manifold",
    "orientable",
    "oriented",
    "immersed",
    "area",
    "bbox_min_x",
    "bbox_min_y",
    "bbox_min_z",
    "bbox_max_x",
    "bbox_max_y",
    "bbox_max_z",
    "total_gaussian_curvature",
    "total_geodesic_curvature",
    "gauss_bonnet_error",
    "gaussian_curvature_min",
    "gaussian_curvature_median",
    "gaussian_curvature_max",
    "mean_curvature_min",
    "mean_curvature_median",
    "mean_curvature_max",
)


def summary_fields(spectrum: int = 0) -> tuple[str, ...]:
    """Names of the entries :func:`mesh_summary` returns, in order.

    Parameters
    ----------
    spectrum : int
        Number of eigenvalue columns ``eig_1 .. eig_k`` appended.

    Returns
    -------
    fields : tuple of str

    Examples
    --------
    >>> summary_fields(2)[-2:]
    ('eig_1', 'eig_2')
    """
    k = as_count(spectrum, "spectrum")
    return _BASE_FIELDS + tuple(f"eig_{i}" for i in range(1, k + 1))


def _as_view(V: ArrayLike | Mesh, F: ArrayLike | None) -> Mesh:
    """The :class:`Mesh` a lab function works on: the one given, or one made from ``(V, F)``."""
    if isinstance(V, Mesh):
        if F is not None:
            raise ParameterError("give a Mesh alone, or positions V with faces F", parameter="F")
        return V
    if F is None and mesh_arrays(V) is not None:  # a trimesh, meshio or pyvista mesh
        return Mesh(V)  # type: ignore[call-arg]
    if F is None:
        raise ParameterError("`F` is required with vertex positions `V`", parameter="F")
    return Mesh(V, F)


def _stats(x: np.ndarray, used: np.ndarray) -> tuple[float | None, float | None, float | None]:
    x = x[used]
    if x.size == 0:
        return None, None, None
    return float(x.min()), float(np.median(x)), float(x.max())


def mesh_summary(
    V: ArrayLike | Mesh,
    F: ArrayLike | None = None,
    *,
    spectrum: int = 0,
    check: Callable[[], None] | None = None,
) -> dict[str, Any]:
    """Topology, area, Gauss-Bonnet check and curvature statistics of a mesh.

    Parameters
    ----------
    V : (n, 3) array_like of float, or Mesh
        Vertex positions, or a :class:`ddgkit.Mesh` (then ``F`` is omitted
        and the view's cached quantities are used and kept).
    F : (m, 3) array_like of int
        Triangles (with positions ``V``).
    spectrum : int
        Also compute the ``spectrum`` smallest non-zero eigenvalues of
        ``W phi = lambda A phi`` (a fixed-length shape descriptor).
    check : callable, optional
        Called between stages (``ddgkit.batch`` uses it for time limits).

    Returns
    -------
    summary : dict
        Keys :func:`summary_fields`. Curvature statistics are over the
        vertices that faces use: pointwise Gaussian curvature (angle defect
        over mixed Voronoi area, 1/length^2) and pointwise mean curvature
        (cotan, signed by the outward normal, 1/length). ``genus`` and
        ``orientable`` are ``None`` on non-manifold meshes; ``immersed`` is
        ``None`` where the check does not apply.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        If ``F`` is missing with positions, or given with a ``Mesh``.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> s = mesh_summary(*ddg.icosphere(subdivisions=2))
    >>> s["euler_characteristic"], s["genus"], s["manifold"]
    (2, 0, True)
    >>> abs(s["gauss_bonnet_error"]) < 1e-10
    True
    >>> m = ddg.Mesh(*ddg.icosphere(subdivisions=2))
    >>> mesh_summary(m) == s
    True
    """
    from .geometry.embedding import is_immersed

    k = as_count(spectrum, "spectrum")
    m = _as_view(V, F)
    n = m.n_vertices
    tick = check or (lambda: None)
    used = np.zeros(n, dtype=bool)
    used[m.F.ravel()] = True
    s: dict[str, Any] = dict.fromkeys(summary_fields(k))
    s.update(
        n_vertices=int(n),
        n_edges=int(m.intrinsic.n_edges),
        n_faces=int(m.n_faces),
        n_unreferenced_vertices=int(n - used.sum()),
        components=int(m.connected_components.count),
        euler_characteristic=int(m.euler_characteristic),
        manifold=bool(m.is_manifold),
    )
    if s["manifold"]:
        s["boundary_loops"] = int(m.n_boundary_loops)
        s["orientable"] = bool(m.is_orientable)
        s["oriented"] = bool(m.is_oriented)
        if s["orientable"]:
            s["genus"] = int(m.genus)
    else:
        s["oriented"] = bool(m.is_oriented)
    tick()
    try:
        s["immersed"] = bool(is_immersed(m.V, m.F))
    except DDGError:
        s["immersed"] = None
    s["area"] = float(m.total_area)
    if used.any():
        lo, hi = column_extremes(m.V[used])
        for i, ax in enumerate("xyz"):
            s[f"bbox_min_{ax}"] = float(lo[i])
            s[f"bbox_max_{ax}"] = float(hi[i])
    tick()
    gb = m.gauss_bonnet
    s["total_gaussian_curvature"] = float(gb.total_gaussian)
    s["total_geodesic_curvature"] = float(gb.total_geodesic)
    s["gauss_bonnet_error"] = float(gb.defect_error)
    K = m.gaussian_curvature
    (s["gaussian_curvature_min"], s["gaussian_curvature_median"],
     s["gaussian_curvature_max"]) = _stats(K, used)
    tick()
    H = m.mean_curvature
    s["mean_curvature_min"], s["mean_curvature_median"], s["mean_curvature_max"] = _stats(H, used)
    tick()
    if k:
        from .spectral import laplacian_eigenpairs

        want = min(k + 1, max(int(used.sum()) - 1, 1))
        vals = np.asarray(laplacian_eigenpairs(m.V, m.F, k=want).values, dtype=float)
        vals = np.sort(vals)[1:]  # drop the zero mode of the first piece
        for i in range(k):
            s[f"eig_{i + 1}"] = float(vals[i]) if i < vals.size else None
        tick()
    return s
