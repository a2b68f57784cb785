"""Interior (corner) angles, dihedral angles and signed bending angles (SCOPE S7).

Corner angles depend only on the metric (edge lengths). Dihedral and bending
angles are extrinsic: they compare the normals of the two faces that share
an edge, and are stored per unique edge in the order of :func:`ddgkit.edges`.
They are computed with ``atan2`` of the sine and cosine of the angle, which
is accurate for all angles (the thesis's ``asin`` cannot tell a fold of 30
degrees from one of 150, and ``acos`` loses half the digits near 0).
"""

from __future__ import annotations

import numpy as np

from .._frame import pow2_scale
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_lengths, as_mesh, as_option, mesh_function
from ..errors import NonManifoldError
from ..mesh.edges import EdgeTopology, edge_topology_unchecked
from .metric import (
    DEGENERATE_CHOICES,
    Degenerate,
    Metric,
    metric_intrinsic_unchecked,
    metric_unchecked,
)
from .normals import face_normals_unchecked

__all__ = ["corner_angles", "corner_angles_intrinsic", "dihedral_angles", "bending_angles"]


def corner_angles_of(m: Metric) -> FloatArray:
    """Corner angles (m, 3) of a metric (unit-frame lengths, kept faces), one compiled pass, O(m).

    Per face, with sides a <= b <= c: the law of cosines numerators of the
    two smaller angles, b^2 + c^2 - a^2 and a^2 + c^2 - b^2, are written as
    sums of non-negative terms, b^2 + (c - a)(c + a) and a^2 + (c - b)(c + b),
    so they keep full relative accuracy even for needles and caps (plain
    l1^2 + l2^2 - l0^2 cancels catastrophically when b ~ c >> a). The largest
    angle is pi minus the other two, so every face's angles sum to pi to one
    rounding and Gauss-Bonnet stays exact on degenerate meshes too. Dropped
    faces get angles 0.
    """
    from .._kernels.topology import corner_angles_lengths

    return corner_angles_lengths(m.lengths, m.keep)


@mesh_function
def corner_angles(V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify") -> FloatArray:
    r"""Interior angle at every corner of every triangle, in radians.

    .. math:: \theta_k = \operatorname{atan2}\bigl(4 A_f,\; l_{k+1}^2 + l_{k+2}^2 - l_k^2\bigr)

    (the law of cosines written with ``atan2``, accurate for angles near 0
    and pi, where ``arccos`` loses digits). The two smaller angles of a face
    are evaluated with the numerator rearranged into non-negative terms,
    which keeps full accuracy on needles and caps, and the largest is pi
    minus the other two, so the three angles of a face sum to pi to
    rounding (and Gauss-Bonnet holds to rounding on degenerate meshes).
    ``atan2`` is a vectorised one within 1 ulp of ``np.arctan2``. One
    compiled pass over the faces, O(m).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces; dropped faces get angles 0.

    Returns
    -------
    theta : (m, 3) numpy.ndarray of float64
        Column ``k`` is the angle at corner ``k``, in ``[0, pi]``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``.

    See Also
    --------
    corner_angles_intrinsic

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    >>> np.degrees(corner_angles(V, [[0, 1, 2]])).round(9).tolist()
    [[90.0, 45.0, 45.0]]
    """
    Vv, Ff = as_mesh(V, F)
    return corner_angles_of(metric_unchecked(Vv, Ff, degenerate))


def corner_angles_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> FloatArray:
    """Corner angles from side lengths (law of cosines via ``atan2``).

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.

    Returns
    -------
    theta : (m, 3) numpy.ndarray of float64
        Radians in ``[0, pi]``, column ``k`` at corner ``k``; each row sums
        to pi. Dimensionless (invariant under scaling of the lengths).

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.

    Examples
    --------
    >>> theta = corner_angles_intrinsic([[1, 1, 1]], [[0, 1, 2]], n_vertices=3)
    >>> np.degrees(theta).round(9).tolist()
    [[60.0, 60.0, 60.0]]
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    return corner_angles_of(metric_intrinsic_unchecked(l, degenerate, Ff, n))


# -- dihedral and bending angles -------------------------------------------------------


def _interior_edge_faces(
    F: IndexArray, t: EdgeTopology
) -> tuple[IndexArray, IndexArray, IndexArray]:
    """For every edge with two faces: (edges, face_plus, face_minus).

    ``face_plus`` traverses the edge from its low to its high vertex,
    ``face_minus`` from high to low. Raises NonManifoldError on an edge with
    three or more faces, or with two faces that traverse it the same way.
    """
    c = t.edge_face_count
    many = np.flatnonzero(c > 2)
    if many.size:
        e = int(many[0])
        raise NonManifoldError(
            f"edge {e} {t.E[e].tolist()} is shared by {int(c[e])} faces; dihedral and "
            "bending angles need every edge in at most two faces",
            edge=e,
        )
    two = np.flatnonzero(c == 2)
    from .._kernels.topology import edge_face_slots

    # the two slots of each edge in face order, one compiled pass
    ne = t.E.shape[0]
    face, sgn = np.empty((2, ne), dtype=np.int64), np.empty((2, ne), dtype=np.int64)
    edge_face_slots(
        np.ascontiguousarray(t.FE, dtype=np.int64),
        np.ascontiguousarray(t.FE_sign, dtype=np.int64), ne, face, sgn,
    )
    fa, fb, sa, sb = face[0, two], face[1, two], sgn[0, two], sgn[1, two]
    same = sa == sb
    if same.any():
        e = int(two[np.flatnonzero(same)[0]])
        f1, f2 = int(fa[same][0]), int(fb[same][0])
        raise NonManifoldError(
            f"edge {e} {t.E[e].tolist()} is traversed in the same direction by faces "
            f"{f1} and {f2}: the mesh is not consistently oriented there",
            edge=e,
            face=f1,
        )
    plus = np.where(sa > 0, fa, fb)
    minus = np.where(sa > 0, fb, fa)
    return two, plus, minus


def bending_unchecked(
    V: FloatArray, F: IndexArray, degenerate: str
) -> tuple[FloatArray, FloatArray]:
    """Per-edge (sin, cos) of the signed bending angle of a validated mesh (not user API).

    Per interior edge ``e`` with unit direction ``e_hat`` and face normals
    ``n1`` (the face traversing it low to high), ``n2``: ``sin = (n1 x n2) . e_hat``,
    ``cos = n1 . n2``; a zero normal or zero-length edge gives (0, 1).

    Parameters
    ----------
    V : (n, 3) numpy.ndarray of float64
        Validated vertex positions (``ddgkit._validate.as_mesh``).
    F : (m, 3) numpy.ndarray of int64
        Validated triangles; not checked here.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (their normals).

    Returns
    -------
    sin, cos : (e,) numpy.ndarray of float64
        In the edge order of :func:`ddgkit.edges`; boundary and non-manifold
        edges get (0, 1). The edge table O(m + n), then one compiled pass
        over the edges, O(e).
    """
    from .._kernels.geometry import bending_sin_cos, edge_max_abs_difference

    N = face_normals_unchecked(V, F, degenerate)
    t = edge_topology_unchecked(F, V.shape[0])
    ne = t.E.shape[0]
    sin = np.zeros(ne)
    cos = np.ones(ne)
    if ne == 0:
        return sin, cos
    two, plus, minus = _interior_edge_faces(F, t)
    args = (
        np.ascontiguousarray(V, dtype=np.float64),
        np.ascontiguousarray(t.E, dtype=np.int64),
        np.ascontiguousarray(two, dtype=np.int64),
    )
    s = pow2_scale(edge_max_abs_difference(*args)) if two.size else 1.0
    bending_sin_cos(*args, plus, minus, np.ascontiguousarray(N), s, sin, cos)
    return sin, cos


@mesh_function
def dihedral_angles(
    V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify"
) -> FloatArray:
    r"""Unsigned angle between the normals of the two faces at each edge, in radians.

    .. math:: \phi_e = \operatorname{atan2}\bigl(\lVert N_1 \times N_2 \rVert,\; N_1 \cdot N_2\bigr)
              \in [0, \pi]

    This is the thesis's dihedral angle :math:`\arccos \langle N_{ijk}, N_{lkj} \rangle`:
    0 where the two faces are coplanar. The *interior* angle between the two
    faces (measured through the solid) is ``pi - phi`` on a convex edge.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Consistently oriented triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces: under ``"mollify"`` and ``"drop"`` they
        have no normal and their edges get angle 0; ``"raise"`` raises.

    Returns
    -------
    phi : (e,) numpy.ndarray of float64
        One angle per edge of :func:`ddgkit.edges`, in ``[0, pi]``;
        ``abs(bending_angles(V, F))``. Boundary edges get 0. Dimensionless,
        invariant under rigid motion and scaling.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    NonManifoldError
        If an edge is shared by three or more faces, or two faces traverse
        their shared edge in the same direction (inconsistent orientation);
        the message names the edge (``.edge``).
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.

    See Also
    --------
    bending_angles : The signed version (convex positive).
    face_normals

    Notes
    -----
    Thesis: Def. 3.4.5. ``atan2`` is used instead of ``acos``, which loses
    about half the significant digits for angles near 0 (SCOPE S7).

    Examples
    --------
    Two faces of a unit cube folded at a right angle along edge (0, 1):

    >>> V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 1]]
    >>> F = [[0, 2, 1], [0, 1, 3]]
    >>> np.degrees(dihedral_angles(V, F)).round(9).tolist()   # edge (0, 1) is interior
    [90.0, 0.0, 0.0, 0.0, 0.0]
    """
    Vv, Ff = as_mesh(V, F)
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    sin, cos = bending_unchecked(Vv, Ff, degenerate)
    return np.arctan2(np.abs(sin), cos)


@mesh_function
def bending_angles(V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify") -> FloatArray:
    r"""Signed bending angle at each edge (the turn of the normal across it), in radians.

    For an edge ``e`` shared by face :math:`f_1`, which traverses it from
    ``p_a`` to ``p_b``, and face :math:`f_2`, which traverses it from ``p_b``
    to ``p_a``,

    .. math::

        \phi_e = \operatorname{atan2}\bigl( (N_1 \times N_2) \cdot \hat e,\;
                 N_1 \cdot N_2 \bigr), \qquad
        \hat e = \frac{p_b - p_a}{\lVert p_b - p_a \rVert},

    in ``(-pi, pi]``. The value does not depend on which face is called
    :math:`f_1`. With outward normals it is **positive where the surface is
    convex** (bends toward the inside, as on a sphere) and negative where it
    is concave; 0 where the faces are coplanar.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Consistently oriented triangles (outward normals for the sign above).
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces: under ``"mollify"`` and ``"drop"`` they
        have no normal and their edges get angle 0; ``"raise"`` raises.

    Returns
    -------
    phi : (e,) numpy.ndarray of float64
        One angle per edge of :func:`ddgkit.edges`. Boundary edges get 0.
        Dimensionless; invariant under rigid motion and scaling; negated
        when the orientation of every face is reversed.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    NonManifoldError
        If an edge is shared by three or more faces, or two faces traverse
        their shared edge in the same direction; the message names the edge.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.

    See Also
    --------
    dihedral_angles : ``abs`` of this.
    integrated_mean_curvature : :math:`\tfrac14 \sum_j l_{ij} \phi_{ij}`.

    Notes
    -----
    Thesis: Def. 3.4.5 writes the bending angle as
    :math:`\arcsin \langle \hat f_{jk}, N_{ijk} \times N_{lkj} \rangle`.
    ``arcsin`` only returns angles in ``[-pi/2, pi/2]``, so a fold sharper
    than a right angle comes out wrong (a 120 degree bend reads as 60);
    ddgkit uses ``atan2`` of the sine and the cosine, as SCOPE S7 asks.

    Examples
    --------
    The cube corner of :func:`dihedral_angles` is convex (outward normals):

    >>> V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 1]]
    >>> F = [[0, 2, 1], [0, 1, 3]]
    >>> np.degrees(bending_angles(V, F)).round(9).tolist()
    [90.0, 0.0, 0.0, 0.0, 0.0]
    >>> np.degrees(bending_angles(V, [[0, 1, 2], [0, 3, 1]])).round(9).tolist()
    [-90.0, 0.0, 0.0, 0.0, 0.0]
    """
    Vv, Ff = as_mesh(V, F)
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    sin, cos = bending_unchecked(Vv, Ff, degenerate)
    return np.arctan2(sin, cos)
