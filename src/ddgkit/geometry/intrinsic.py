"""The intrinsic layer of a triangle mesh: its edge topology and its edge lengths.

Intrinsic geometry (areas, angles, cotangents, the cotan Laplacian, angle
defects, geodesic distance) depends on a mesh only through which triangles
share which edges and how long the edges are. :class:`IntrinsicMesh` holds
exactly that, measured once: the :class:`~ddgkit.EdgeTopology` of ``F``
(connectivity, no positions) and one length per unique edge. A
:class:`ddgkit.Mesh` caches one (``Mesh.intrinsic``), keeping the topology
part across :meth:`ddgkit.Mesh.with_vertices`.

Numbering (``docs/conventions.md``): edge ``e`` is ``E[e] = (lo, hi)`` with
``lo < hi``, edges sorted lexicographically, so the numbering depends on
``F`` only; ``FE[f, k]`` is the edge opposite corner ``k`` of face ``f``,
joining ``F[f, k+1]`` and ``F[f, k+2]`` (mod 3). Per-face lengths
``face_edge_lengths[f, k] = edge_lengths[FE[f, k]]`` are in that column order,
which is the input of every ``*_intrinsic`` function.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_mesh, mesh_function
from ..errors import MeshError, ParameterError
from ..mesh.edges import EdgeTopology, edge_topology
from .metric import rescale, unit_scale_norms

__all__ = ["IntrinsicMesh", "intrinsic_mesh"]


class IntrinsicMesh(NamedTuple):
    """A triangle mesh as connectivity plus edge lengths (no positions).

    Build one with :func:`intrinsic_mesh` (or take ``Mesh(V, F).intrinsic``);
    the fields are read as given, not validated.

    Attributes
    ----------
    F : (m, 3) numpy.ndarray of int64
        Triangles, indices in ``[0, n_vertices)``.
    n_vertices : int
        Number of vertices ``n`` (``V.shape[0]``; never inferred from ``F``).
    topology : EdgeTopology
        ``edge_topology(F, n_vertices=n)``: ``E`` (e, 2), ``FE`` (m, 3),
        ``FE_sign`` (m, 3) and ``edge_face_count`` (e,).
    edge_lengths : (e,) numpy.ndarray of float64
        Length of edge ``e`` (units of ``V``), in the order of ``topology.E``.

    See Also
    --------
    intrinsic_mesh : Measure one from positions.
    ddgkit.Mesh.intrinsic : The cached one of a mesh view.

    Notes
    -----
    One length per edge makes the two per-face copies of an interior edge
    equal by construction, so :attr:`face_edge_lengths` is always a
    consistent discrete metric wherever the triangle inequalities hold.
    The derived attributes cost ``O(m)`` (``euler_characteristic``
    ``O(n + m)``) and are recomputed on each access.

    Examples
    --------
    >>> im = intrinsic_mesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]],
    ...                     [[0, 1, 2], [0, 2, 3]])
    >>> im.E.tolist()
    [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]
    >>> im.edge_lengths.round(6).tolist()   # the diagonal (0, 2) is sqrt(2)
    [1.0, 1.414214, 1.0, 1.0, 1.0]
    >>> im.n_vertices - im.n_edges + im.n_faces
    1
    """

    F: IndexArray
    n_vertices: int
    topology: EdgeTopology
    edge_lengths: FloatArray

    @property
    def E(self) -> IndexArray:
        """(e, 2) edges ``(lo, hi)``, ``lo < hi``, lexicographic order."""
        return self.topology.E

    @property
    def FE(self) -> IndexArray:
        """(m, 3) index of the edge opposite each corner."""
        return self.topology.FE

    @property
    def n_edges(self) -> int:
        """Number of unique edges ``e``."""
        return int(self.topology.E.shape[0])

    @property
    def n_faces(self) -> int:
        """Number of triangles ``m``."""
        return int(self.F.shape[0])

    @property
    def face_edge_lengths(self) -> FloatArray:
        """(m, 3) lengths, column ``k`` the side opposite corner ``k`` (``O(m)``).

        Equal, bit for bit, to :func:`ddgkit.face_edge_lengths` of the
        positions the lengths were measured from.
        """
        return self.edge_lengths[self.topology.FE]

    @property
    def euler_characteristic(self) -> int:
        """``n' - e + m`` over the ``n'`` vertices some face uses (``O(n + m)``).

        The same count as :func:`ddgkit.euler_characteristic`.
        """
        used = np.zeros(self.n_vertices, dtype=bool)
        used[self.F.ravel()] = True
        return int(used.sum()) - self.n_edges + self.n_faces


def _measure(V: FloatArray, E: IndexArray) -> FloatArray:
    """Edge lengths of validated positions, in the unit frame of ``metric``.

    The same arithmetic as :func:`ddgkit.edge_lengths`, so the two agree bitwise.
    """
    if E.shape[0] == 0:
        return np.zeros(0)
    VT = np.ascontiguousarray(V.T)
    with np.errstate(over="ignore"):
        D = np.take(VT, E[:, 1], axis=1) - np.take(VT, E[:, 0], axis=1)
    if not np.isfinite(D).all():
        e = int(np.flatnonzero(~np.isfinite(D).all(axis=0))[0])
        raise MeshError(
            f"edge {e} {E[e].tolist()} joins vertices whose coordinates differ by more than "
            "float64 can hold (1.8e308); rescale the coordinates towards 1",
            edge=e,
        )
    l, s = unit_scale_norms(D)
    return rescale(l, s, 1, "edge lengths")


@mesh_function
def intrinsic_mesh(
    V: ArrayLike, F: ArrayLike, *, topology: EdgeTopology | None = None
) -> IntrinsicMesh:
    """Edge topology and edge lengths of a triangle mesh, measured once.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    topology : EdgeTopology, optional
        ``edge_topology(F, n_vertices=n)`` when it is at hand already (a
        :class:`ddgkit.Mesh` passes its cached one, so new positions reuse
        the connectivity); it must belong to this ``F``, and only its shapes
        are checked. Computed when omitted.

    Returns
    -------
    IntrinsicMesh
        ``F`` (validated, int64), ``n_vertices``, ``topology`` and
        ``edge_lengths`` (e,), in units of ``V``. The lengths equal
        :func:`ddgkit.edge_lengths` bit for bit.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed (names the face or vertex).
    ParameterError
        If ``topology`` does not have the shapes of ``F``'s edge topology.

    Notes
    -----
    Cost: ``O(m log m)`` for the topology (one sort of the ``3m`` half-edge
    keys) when it is not given, plus ``O(n + e)`` for the lengths; memory
    ``O(n + m)``.

    Examples
    --------
    >>> z = np.sqrt(2.0) / 4   # a regular tetrahedron with unit edges
    >>> V = [[0.5, 0, -z], [-0.5, 0, -z], [0, 0.5, z], [0, -0.5, z]]
    >>> F = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]]
    >>> im = intrinsic_mesh(V, F)
    >>> im.edge_lengths.round(12).tolist()
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    >>> im.euler_characteristic
    2
    """
    Vv, Ff = as_mesh(V, F)
    n = int(Vv.shape[0])
    if topology is None:
        topology = edge_topology(Ff, n_vertices=n)
    else:
        e = np.shape(topology.E)[0] if np.ndim(topology.E) == 2 else -1
        ok = (
            np.shape(topology.E) == (e, 2)
            and np.shape(topology.FE) == Ff.shape
            and np.shape(topology.FE_sign) == Ff.shape
            and np.shape(topology.edge_face_count) == (e,)
        )
        if not ok:
            raise ParameterError(
                f"`topology` does not fit `F` ({Ff.shape[0]} faces): pass "
                "edge_topology(F, n_vertices=n) of the same F",
                parameter="topology",
            )
    return IntrinsicMesh(Ff, n, topology, _measure(Vv, topology.E))
