r"""Geodesic tracing: the exponential map by straightest geodesics (SCOPE V3).

From a point of the surface and a tangent vector ``v``, walk the straightest
geodesic (Polthier and Schmies 1998) of length :math:`\lvert v\rvert`: inside a
face a straight line; across an edge, the two faces are unfolded into one
plane and the line continues straight, so the angle with the crossed edge is
kept. The end point is :math:`\exp_x(v)`. The walk uses the side lengths only
(the intrinsic metric); Cartesian points are the barycentric points mapped
onto the input triangles.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._mesh import Mesh, mesh_input
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_indices, as_mesh, mesh_function
from ..errors import ParameterError
from ..geometry.angles import corner_angles_of
from ..geometry.metric import metric_unchecked
from ..geometry.tangent import (
    TangentBases,
    bases_unchecked,
    face_side_twins,
    tangent_spaces_of,
    tangent_to_complex_unchecked,
)
from ..mesh.edges import edge_topology_unchecked

__all__ = ["GeodesicTrace", "GeodesicTracer", "trace_geodesic"]

_NEXT = np.array([1, 2, 0])
#: tangency tolerance of 3D directions (normal component / length)
_TANGENT_RTOL = 1e-3


class GeodesicTrace(NamedTuple):
    """A traced geodesic (see :func:`trace_geodesic`)."""

    points: FloatArray
    """(k, 3) the start, every edge crossing and the end, in 3D."""
    faces: IndexArray
    """(k,) face of each point (the face being left, at a crossing)."""
    barycentric: FloatArray
    """(k, 3) barycentric coordinates of each point in its face."""
    end_face: int
    """Face of the end point."""
    end_barycentric: FloatArray
    """(3,) barycentric coordinates of the end point in ``end_face``."""
    end_point: FloatArray
    """(3,) the end point in 3D."""
    length: float
    """Length walked (the vector's length, unless the walk stopped early)."""
    hit_boundary: bool
    """Whether the walk stopped at a boundary edge."""


class GeodesicTracer:
    r"""Straightest geodesics from points and tangent vectors (the exponential map).

    Builds the face layouts (side lengths), the side twins and the vertex
    tangent spaces once; each :meth:`trace` walks face by face, O(faces crossed).

    Parameters
    ----------
    V : Mesh or (n, 3) array_like of float
        A :class:`~ddgkit.Mesh` (then ``F`` is omitted) or vertex positions.
    F : (m, 3) array_like of int, optional
        Triangles, consistently oriented and manifold.
    max_steps : int
        Most edge crossings of one trace (default 1,000,000); a trace that
        needs more stops there (see :attr:`GeodesicTrace.length`).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    NonManifoldError
        If a vertex's faces are not one consistently oriented fan.

    See Also
    --------
    trace_geodesic : One-off wrapper.
    VectorHeatSolver.log_map : The inverse map (approximately).

    Notes
    -----
    Boundary: the walk stops at the first boundary edge it meets (and at
    non-manifold or inconsistently oriented edges), with ``hit_boundary``
    set. Through a vertex: a line that meets a vertex exactly continues into
    one of the faces of the edge it was crossing (straightest geodesics are
    not unique through a vertex whose angle sum is not 2 pi).

    Cost: O(m) construction; O(k) per trace over k crossed faces (compiled).

    References
    ----------
    .. [1] K. Polthier, M. Schmies. Straightest geodesics on polyhedral
           surfaces. Mathematical Visualization, 1998.
    .. [2] N. Sharp, K. Crane. You can find geodesic paths in triangle meshes by
           just flipping edges. ACM Transactions on Graphics 39(6), 2020.

    Examples
    --------
    A quarter of a great circle on the unit sphere:

    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=4)
    >>> tr = GeodesicTracer(V, F).trace(0, np.pi / 2 + 0j)
    >>> bool(abs(tr.end_point @ V[0]) < 0.02), round(tr.length, 6)
    (True, 1.570796)
    """

    def __init__(
        self, V: ArrayLike | Mesh, F: ArrayLike | None = None, *, max_steps: int = 1_000_000
    ) -> None:
        mesh, V, F = mesh_input(V, F)
        Vv, Ff = as_mesh(V, F)
        n = Vv.shape[0]
        self._max = as_count(max_steps, "max_steps", minimum=1)
        topo = mesh.edge_topology if mesh is not None else edge_topology_unchecked(Ff, n)
        met = metric_unchecked(Vv, Ff, "mollify")
        self._l = np.ascontiguousarray(met.lengths)  # unit frame: lengths / scale
        self._s = met.scale
        self._T = face_side_twins(Ff, n, met.keep, topo)
        self._ts = tangent_spaces_of(corner_angles_of(met), Ff, self._T, n)
        self._V, self._F, self._n = Vv, Ff, n
        self._bases: TangentBases | None = None

    @property
    def bases(self) -> TangentBases:
        """The 3D frames of the vertex tangent bases (:func:`ddgkit.vertex_tangent_bases`)."""
        if self._bases is None:
            self._bases = bases_unchecked(self._V, self._F, self._ts.reference)
        return self._bases

    def __repr__(self) -> str:
        return f"GeodesicTracer(n={self._n}, m={self._F.shape[0]})"

    def _layout_dir(self, f: int, k: int, alpha: float) -> FloatArray:
        """Unit direction at angle ``alpha`` (counter-clockwise) from edge ``k -> k+1`` of ``f``."""
        l = self._l[f]
        a, b, c = l
        cos0 = np.clip((b * b + c * c - a * a) / (2 * b * c), -1.0, 1.0)
        P = np.array([[0.0, 0.0], [c, 0.0], [b * cos0, b * np.sqrt(max(0.0, 1 - cos0**2))]])
        e = P[(k + 1) % 3] - P[k]
        e = e / np.linalg.norm(e)
        ca, sa = np.cos(alpha), np.sin(alpha)
        return np.array([ca * e[0] - sa * e[1], sa * e[0] + ca * e[1]])

    def _from_vertex(
        self, v: int, direction: ArrayLike
    ) -> tuple[int, FloatArray, FloatArray, float]:
        a = np.asarray(direction)
        if a.ndim == 0 and a.dtype.kind in "biufc":
            z = complex(a)
        elif a.shape == (3,) and a.dtype.kind in "biuf":
            z = complex(tangent_to_complex_unchecked(
                self.bases, a.astype(np.float64)[None, :], _TANGENT_RTOL, "direction",
                np.array([v]))[0])
        else:
            raise ParameterError(
                "`direction` must be a complex number (in the vertex's tangent basis) or a "
                f"3D tangent vector, got {a.dtype} of shape {a.shape}",
                parameter="direction",
            )
        if not np.isfinite(z):
            raise ParameterError("`direction` is not finite", parameter="direction")
        ts = self._ts
        if ts.reference[v] < 0:
            raise ParameterError(f"`start` is vertex {v}, which no face uses",
                                 parameter="start", vertex=v)
        full = np.pi if ts.boundary[v] else 2 * np.pi
        psi = float(np.mod(np.angle(z), 2 * np.pi)) if z != 0 else 0.0
        if ts.boundary[v] and psi > np.pi:
            raise ParameterError(
                f"`direction` points out of the surface at boundary vertex {v} (angle "
                f"{psi:.4g} in its tangent basis, which spans [0, pi])",
                parameter="direction", vertex=v,
            )
        psi = min(psi, full)
        fs, ks = np.nonzero(self._F == v)
        lo = ts.angles[fs, ks]
        wedge = ts.corner_angles[fs, ks]
        inside = np.flatnonzero((psi >= lo - 1e-15) & (psi <= lo + wedge + 1e-15))
        i = int(inside[0]) if inside.size else int(np.argmin(np.abs(lo - psi)))
        f, k = int(fs[i]), int(ks[i])
        alpha = (psi - float(lo[i])) / float(ts.scale[v])
        b = np.zeros(3)
        b[k] = 1.0
        return f, b, self._layout_dir(f, k, alpha), abs(z)

    def _from_face(
        self, f: int, barycentric: ArrayLike, direction: ArrayLike
    ) -> tuple[int, FloatArray, FloatArray, float]:
        b = np.asarray(barycentric, dtype=np.float64)
        if b.shape != (3,) or not np.isfinite(b).all() or (b < -1e-12).any() or abs(
            b.sum() - 1
        ) > 1e-9:
            raise ParameterError(
                "`barycentric` must be 3 non-negative numbers that sum to 1, got "
                f"{np.asarray(barycentric).tolist()}",
                parameter="barycentric",
            )
        b = np.maximum(b, 0.0) / np.maximum(b, 0.0).sum()
        d = np.asarray(direction)
        if d.shape != (3,) or d.dtype.kind not in "biuf" or not np.isfinite(d).all():
            raise ParameterError(
                "`direction` must be a finite 3D vector in the plane of the start face",
                parameter="direction",
            )
        d = d.astype(np.float64)
        P = self._V[self._F[f]]
        x = P[1] - P[0]
        nrm = np.cross(x, P[2] - P[0])
        x /= np.linalg.norm(x)
        nrm /= np.linalg.norm(nrm)
        size = float(np.linalg.norm(d))
        if abs(d @ nrm) > _TANGENT_RTOL * size:
            raise ParameterError(
                f"`direction` is not in the plane of face {f}: its normal component "
                f"{abs(d @ nrm):.3g} is more than {_TANGENT_RTOL:g} times its length",
                parameter="direction", face=f,
            )
        y = np.cross(nrm, x)
        u = np.array([d @ x, d @ y])
        un = float(np.linalg.norm(u))
        u = u / un if un > 0 else np.array([1.0, 0.0])
        return f, b, u, size

    def trace(
        self, start: int, direction: ArrayLike, *, barycentric: ArrayLike | None = None
    ) -> GeodesicTrace:
        r"""The straightest geodesic from ``start`` along ``direction``: :math:`\exp_x(v)`.

        Parameters
        ----------
        start : int
            A vertex; or, with ``barycentric``, a face.
        direction : complex or (3,) array_like of float
            The tangent vector ``v`` (its length is the length walked, in
            units of ``V``). From a vertex: a complex number in the vertex's
            tangent basis (:func:`ddgkit.vertex_tangent_spaces`) or a 3D
            vector tangent to it (:func:`ddgkit.vertex_tangent_bases`). From a
            face: a 3D vector in the face's plane.
        barycentric : (3,) array_like of float, optional
            Barycentric coordinates of the start point in face ``start``
            (non-negative, summing to 1).

        Returns
        -------
        GeodesicTrace
            The polyline (``points`` (k, 3), ``faces``, ``barycentric``) and
            the end point (``end_face``, ``end_barycentric``, ``end_point``),
            the length walked and whether a boundary stopped it.

        Raises
        ------
        ParameterError
            If ``start`` is out of range (names it), ``barycentric`` is not a
            point of the face, ``direction`` has the wrong shape, is not
            finite or not tangent, or points out of the surface at a boundary
            vertex.

        Examples
        --------
        On a flat grid the geodesic is the straight line:

        >>> import ddgkit as ddg
        >>> V, F = ddg.grid(11, 11)
        >>> t = GeodesicTracer(V, F).trace(0, [0.3, 0.0, 0.0], barycentric=[1, 0, 0])
        >>> np.round(t.end_point, 12).tolist(), t.hit_boundary
        ([0.3, 0.0, 0.0], False)
        """
        if barycentric is None:
            v = int(as_indices(start, self._n, name="start")[0])
            if np.ndim(start) != 0:
                raise ParameterError("`start` must be one vertex index", parameter="start")
            f, b, u, L = self._from_vertex(v, direction)
        else:
            if np.ndim(start) != 0:
                raise ParameterError("`start` must be one face index", parameter="start")
            f = int(as_indices(start, self._F.shape[0], name="start", element="face")[0])
            f, b, u, L = self._from_face(f, barycentric, direction)
        from .._kernels.tracing import trace_faces

        cap = self._max
        faces = np.zeros(cap + 2, dtype=np.int64)
        bary = np.zeros((cap + 2, 3))
        k, status, walked = trace_faces(
            self._l, self._T, f, b, u, L / self._s, cap, faces, bary
        )
        faces, bary = faces[:k].copy(), bary[:k].copy()
        pts = np.einsum("ki,kij->kj", bary, self._V[self._F[faces]])
        return GeodesicTrace(
            pts, faces, bary, int(faces[-1]), bary[-1].copy(), pts[-1].copy(),
            float(walked) * self._s, bool(status == 1),
        )


@mesh_function
def trace_geodesic(
    V: ArrayLike,
    F: ArrayLike,
    start: int,
    direction: ArrayLike,
    *,
    barycentric: ArrayLike | None = None,
    max_steps: int = 1_000_000,
) -> GeodesicTrace:
    r"""The straightest geodesic from a surface point along a tangent vector, one-off.

    :math:`\exp_x(v)` by :class:`GeodesicTracer` (see there for the method,
    boundary behaviour and cost).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles, consistently oriented and manifold.
    start : int
        A vertex; or, with ``barycentric``, a face.
    direction : complex or (3,) array_like of float
        The tangent vector (complex in the vertex's basis, or 3D).
    barycentric : (3,) array_like of float, optional
        The start point in face ``start``.
    max_steps : int
        Most edge crossings.

    Returns
    -------
    GeodesicTrace
        Path and end point (barycentric and Cartesian).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        On a bad start point or direction.

    See Also
    --------
    GeodesicTracer

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(11, 11)
    >>> t = trace_geodesic(V, F, 0, [2.0, 0.5, 0.0], barycentric=[1, 0, 0])
    >>> t.hit_boundary, np.round(t.end_point, 12).tolist()
    (True, [1.0, 0.25, 0.0])
    """
    return GeodesicTracer(V, F, max_steps=max_steps).trace(
        start, direction, barycentric=barycentric
    )

