r"""Feature-preserving mesh denoising: bilateral filtering and L0 minimisation (SCOPE A4, A5).

* :func:`bilateral_denoise` moves every vertex along its normal by a
  bilateral average of its neighbours' heights over its tangent plane
  (Fleishman, Drori and Cohen-Or 2003). Heights that differ a lot (across a
  sharp crease) get little weight, so creases survive.
* :func:`l0_denoise` minimises the number of non-flat edges (an L0 norm of
  an edge-based discrete Laplacian) plus the distance to the input, by
  alternating minimisation with an increasing penalty (He and Schaefer
  2013). It flattens smooth regions completely and keeps sharp edges.

Both are vectorised over vertices and edges (sparse matrices, no Python
loop over the mesh); L0 takes one sparse SPD solve per penalty level.

Vertices that no face uses are returned exactly as given, like in
:mod:`ddgkit.smoothing`: they may even hold NaN (only the vertices that faces
use must be finite), which is then the caller's own data, passed through.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from ._frame import scale_back, unit_frame
from ._typing import ArrayLike, FloatArray, IndexArray
from ._validate import as_count, as_flag, as_mesh, as_positive, mesh_function
from .errors import NonManifoldError, ParameterError
from .geometry.metric import mean_edge_length, rescale
from .geometry.normals import unit_vectors, vertex_normals
from .mesh.edges import edge_topology
from .solvers import Backend, SPDSolver, choose_backend

__all__ = ["bilateral_denoise", "l0_denoise", "L0Schedule"]


# -- local geometry (kept here so the module depends only on the core) ---------------


def _park_unused(V: FloatArray, F: IndexArray) -> tuple[FloatArray, IndexArray, FloatArray]:
    """``V`` with the rows no face uses zeroed, those rows, and their input values.

    Unused vertices are not part of the surface: they are taken out of the
    computation (so a NaN there cannot reach a solver) and put back unchanged.
    """
    unused = np.flatnonzero(np.bincount(F.ravel(), minlength=V.shape[0]) == 0)
    kept = V[unused].copy()
    if unused.size:
        V = V.copy()
        V[unused] = 0.0
    return V, unused, kept


def _ring_pairs(F: IndexArray, n: int, rings: int) -> tuple[IndexArray, IndexArray]:
    """(i, j) pairs, i != j, with j within ``rings`` edges of i (both directions)."""
    E = edge_topology(F, n_vertices=n).E
    ones = np.ones(E.shape[0], dtype=np.float64)
    Adj = sp.coo_array(
        (
            np.concatenate([ones, ones]),
            (np.concatenate([E[:, 0], E[:, 1]]), np.concatenate([E[:, 1], E[:, 0]])),
        ),
        shape=(n, n),
    ).tocsr()
    R = Adj.copy()
    step = sp.csr_array(Adj + sp.eye_array(n, format="csr"))
    for _ in range(rings - 1):
        R = sp.csr_array(R @ step)
    R = R.tocoo()
    keep = R.row != R.col
    return R.row[keep].astype(np.int64), R.col[keep].astype(np.int64)


# -- bilateral ------------------------------------------------------------------------


@mesh_function
def bilateral_denoise(
    V: ArrayLike,
    F: ArrayLike,
    *,
    iterations: int = 3,
    sigma_c: float | None = None,
    sigma_s: float | None = None,
    rings: int = 1,
) -> FloatArray:
    r"""Vertex positions after bilateral mesh denoising (Fleishman, Drori and Cohen-Or 2003).

    Each iteration moves every vertex ``v`` with unit normal ``n`` along
    ``n``: with :math:`t_j = \|q_j - v\|` and :math:`h_j = n \cdot (q_j - v)`
    for its neighbours :math:`q_j`,

    .. math::

        v \leftarrow v + n\, \frac{\sum_j w_c(t_j)\, w_s(h_j)\, h_j}
                                   {\sum_j w_c(t_j)\, w_s(h_j)}, \qquad
        w_c(t) = e^{-t^2 / 2\sigma_c^2}, \quad w_s(h) = e^{-h^2 / 2\sigma_s^2}.

    ``w_c`` is the spatial (closeness) kernel and ``w_s`` the similarity
    (influence) kernel that down-weights neighbours on the far side of a
    crease. All vertices are updated at once (Jacobi style).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    iterations : int
        Number of passes, ``>= 1``; normals are recomputed before each.
    sigma_c : float, optional
        Spatial scale (length; default the mean edge length). Neighbours
        further than ``2 sigma_c`` are ignored, as in the paper.
    sigma_s : float, optional
        Height scale (length). Default: per vertex, the standard deviation
        of the neighbours' heights (the paper's choice), floored at
        ``1e-3 sigma_c``.
    rings : int
        Neighbourhood = vertices within this many edges, ``>= 1``.

    Returns
    -------
    U : (n, 3) numpy.ndarray of float64
        Denoised positions (same connectivity).
        Rows of vertices no face uses equal the input (see the module notes).

    Raises
    ------
    ParameterError
        If ``iterations`` or ``rings`` is below 1 or a sigma is not positive.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    l0_denoise, implicit_smoothing

    Notes
    -----
    Normals are area-weighted vertex normals of the current mesh. Vertices
    only move along their normals, so the filter does not drift
    tangentially, but it shrinks slightly, like every local smoothing.

    Choosing ``sigma_s``: the paper's adaptive default blurs creases when
    the noise is strong. On fandisk with normal noise of 0.2 mean edge
    lengths (``benchmarks/denoise_fandisk.py``) the adaptive default with 3
    passes gave a mean face-normal error of 7.3 degrees (18.8 on faces at
    sharp edges); ``sigma_s = 0.1 l`` with 5 passes and one ring gave 4.3
    (11.8). More passes or a second ring made it worse. With weak noise
    (0.05 l) the adaptive default even blurred the creases: 13.9 degrees on
    sharp-edge faces against 4.4 for the noisy input and 4.0 with
    ``sigma_s = 0.1 l``, which ``ddgkit smooth --method bilateral`` uses
    unless told otherwise.

    References
    ----------
    .. [1] S. Fleishman, I. Drori, D. Cohen-Or. Bilateral mesh denoising.
           ACM Transactions on Graphics 22(3) (SIGGRAPH), 2003.

    Examples
    --------
    Noise on a flat grid is reduced:

    >>> import numpy as np, ddgkit as ddg
    >>> V, F = ddg.grid(10, 10)
    >>> V[:, 2] = 0.01 * np.random.default_rng(0).normal(size=len(V))
    >>> U = bilateral_denoise(V, F, iterations=2)
    >>> bool(np.abs(U[:, 2]).mean() < 0.6 * np.abs(V[:, 2]).mean())
    True
    """
    iterations = as_count(iterations, "iterations", minimum=1)
    rings = as_count(rings, "rings", minimum=1)
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    if Ff.shape[0] == 0:
        return Vv
    Vv, unused, kept = _park_unused(Vv, Ff)
    # in a unit-size frame (an exact power-of-two scale s): squared lengths and
    # heights cannot overflow or underflow at coordinates near 1e308 or 1e-300
    Vv, s = unit_frame(Vv, Ff)
    sc = mean_edge_length(Vv, Ff) if sigma_c is None else as_positive(sigma_c, "sigma_c") / s
    ss = None if sigma_s is None else as_positive(sigma_s, "sigma_s") / s
    i, j = _ring_pairs(Ff, n, rings)
    U = Vv.copy()
    for _ in range(iterations):
        N = vertex_normals(U, Ff, weighting="area")
        d = U[j] - U[i]
        t = np.linalg.norm(d, axis=1)
        h = np.einsum("pk,pk->p", d, N[i])
        near = t < 2.0 * sc
        ii, tt, hh = i[near], t[near], h[near]
        if ss is None:
            cnt = np.bincount(ii, minlength=n)
            m1 = np.bincount(ii, weights=hh, minlength=n) / np.maximum(cnt, 1)
            m2 = np.bincount(ii, weights=hh * hh, minlength=n) / np.maximum(cnt, 1)
            s_v = np.sqrt(np.maximum(m2 - m1 * m1, 0.0))
            s_v = np.maximum(s_v, 1e-3 * sc)
            s_pair = s_v[ii]
        else:
            s_pair = ss
        w = np.exp(-0.5 * (tt / sc) ** 2) * np.exp(-0.5 * (hh / s_pair) ** 2)
        num = np.bincount(ii, weights=w * hh, minlength=n)
        den = np.bincount(ii, weights=w, minlength=n)
        off = np.divide(num, den, out=np.zeros(n), where=den > 0)
        U = U + off[:, None] * N
    U = scale_back(U, s, "positions")
    U[unused] = kept
    return U


# -- L0 -----------------------------------------------------------------------------------


class L0Schedule(NamedTuple):
    """The parameters an :func:`l0_denoise` run used (for reporting)."""

    lam: float
    """Weight of the L0 term (units of length squared)."""
    alpha0: float
    """Initial weight of the regulariser (halved every iteration)."""
    beta0: float
    """Initial penalty weight."""
    beta_max: float
    """The run stops when beta exceeds this."""
    mu: float
    """Growth factor of beta per iteration."""
    iterations: int
    """Number of alternating steps (= sparse solves) taken."""


def _interior_edge_quads(F: IndexArray, n: int) -> IndexArray:
    """(e', 4) vertex quadruples (p1, p2, p3, p4) for interior edges p1-p3.

    ``p2`` and ``p4`` are the vertices opposite the edge in its two faces.
    """
    t = edge_topology(F, n_vertices=n)
    if (t.edge_face_count > 2).any():
        e = int(np.flatnonzero(t.edge_face_count > 2)[0])
        raise NonManifoldError(
            f"l0_denoise needs a manifold mesh; edge {e} is in {int(t.edge_face_count[e])} faces",
            edge=e,
        )
    he_edge = t.FE.ravel()
    he_opp = F.ravel()  # corner k is opposite edge FE[f, k]
    order = np.argsort(he_edge, kind="stable")
    se, so = he_edge[order], he_opp[order]
    first = np.flatnonzero(np.r_[True, se[1:] != se[:-1]])
    counts = np.diff(np.r_[first, se.size])
    two = first[counts == 2]
    e = se[two]
    p1, p3 = t.E[e, 0], t.E[e, 1]
    return np.stack([p1, so[two], p3, so[two + 1]], axis=1).astype(np.int64)


#: an edge shorter than this fraction of the longest side of its two faces is
#: left out of D: its coefficients grow like (side / edge) and would make
#: I + beta D^T D numerically singular (a needle triangle)
_SHORT_EDGE = 1e-4


def _edge_operator(V: FloatArray, Q: IndexArray, n: int) -> sp.csr_array:
    """He-Schaefer edge-based Laplacian ``D`` (e', n) at positions ``V``.

    ``(D V)_e`` vanishes when the two faces at edge ``e`` are coplanar. Rows
    of edges with no area or with a relative length below ``_SHORT_EDGE``
    are zero.
    """
    p1, p2, p3, p4 = (V[Q[:, k]] for k in range(4))
    S123 = 0.5 * np.linalg.norm(np.cross(p2 - p1, p2 - p3), axis=1)
    S134 = 0.5 * np.linalg.norm(np.cross(p4 - p1, p4 - p3), axis=1)
    l2 = np.einsum("ij,ij->i", p1 - p3, p1 - p3)
    S = S123 + S134
    denom = np.where(l2 * S > 0, l2 * S, 1.0)
    c1 = (
        S123 * np.einsum("ij,ij->i", p4 - p3, p3 - p1)
        + S134 * np.einsum("ij,ij->i", p1 - p3, p3 - p2)
    ) / denom
    c3 = (
        S123 * np.einsum("ij,ij->i", p3 - p1, p1 - p4)
        + S134 * np.einsum("ij,ij->i", p2 - p1, p1 - p3)
    ) / denom
    Ss = np.where(S > 0, S, 1.0)
    c2 = S134 / Ss
    c4 = S123 / Ss
    side2 = np.max(
        [np.einsum("ij,ij->i", x - y, x - y) for x, y in ((p2, p1), (p2, p3), (p4, p1), (p4, p3))],
        axis=0,
    )
    bad = ~(S > 0) | ~(l2 > 0) | ~(l2 > _SHORT_EDGE**2 * side2)
    coef = np.stack([c1, c2, c3, c4], axis=1)
    coef[bad] = 0.0
    rows = np.repeat(np.arange(Q.shape[0]), 4)
    return sp.coo_array((coef.ravel(), (rows, Q.ravel())), shape=(Q.shape[0], n)).tocsr()


def _regulariser(Q: IndexArray, n: int) -> sp.csr_array:
    """``R`` (e', n): ``(R p)_e = p1 - p2 + p3 - p4``, the area-free edge operator."""
    vals = np.tile([1.0, -1.0, 1.0, -1.0], Q.shape[0])
    rows = np.repeat(np.arange(Q.shape[0]), 4)
    return sp.coo_array((vals, (rows, Q.ravel())), shape=(Q.shape[0], n)).tocsr()


def _mean_dihedral(V: FloatArray, F: IndexArray, Q: IndexArray) -> float:
    """Mean angle between the normals of the two faces at each interior edge (radians)."""
    p1, p2, p3, p4 = (V[Q[:, k]] for k in range(4))
    na = unit_vectors(np.cross(p2 - p1, p3 - p1))
    nb = unit_vectors(np.cross(p3 - p1, p4 - p1))
    c = np.clip(np.einsum("ij,ij->i", na, nb), -1.0, 1.0)
    return float(np.arccos(c).mean()) if c.size else 0.0


def _paper_lambda(V: ArrayLike, F: ArrayLike) -> float:
    """He and Schaefer's default ``lambda = 0.02 lbar^2 gamma_bar`` of a mesh (validated)."""
    Vv, Ff = as_mesh(V, F)
    Q = _interior_edge_quads(Ff, Vv.shape[0])
    lbar = mean_edge_length(Vv, Ff)
    return 0.02 * lbar * lbar * _mean_dihedral(Vv, Ff, Q)


@mesh_function
def l0_denoise(
    V: ArrayLike,
    F: ArrayLike,
    *,
    lam: float | None = None,
    beta0: float = 1e-3,
    beta_max: float = 1e3,
    mu: float = np.sqrt(2.0),
    alpha0: float | None = None,
    backend: Backend = "auto",
    return_schedule: bool = False,
) -> FloatArray | tuple[FloatArray, L0Schedule]:
    r"""Vertex positions after L0 denoising with the edge-based operator (He and Schaefer 2013).

    Minimises, over positions :math:`p` and auxiliary edge vectors
    :math:`\delta`,

    .. math::

        \|p - p^*\|^2 + \alpha\, \|R p\|^2 + \beta\, \|D p - \delta\|^2
        + \lambda\, \#\{e : \delta_e \ne 0\},

    where :math:`p^*` is the input, :math:`D` the edge-based Laplacian (for
    the interior edge :math:`p_1 p_3` with opposite vertices :math:`p_2,
    p_4`, :math:`(Dp)_e` vanishes exactly when the two triangles are
    coplanar) and :math:`R` its area-free version. Alternating minimisation:

    1. :math:`\delta_e = (Dp)_e` if :math:`|(Dp)_e|^2 \ge \lambda / \beta`,
       else :math:`0` (hard thresholding);
    2. :math:`(I + \alpha R^T R + \beta D^T D)\, p = p^* + \beta D^T \delta`
       (one sparse SPD solve for the three coordinates);
    3. :math:`\beta \leftarrow \mu \beta`, :math:`\alpha \leftarrow \alpha / 2`,
       until :math:`\beta > \beta_{\max}`.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Noisy vertex positions :math:`p^*`.
    F : (m, 3) array_like of int
        Triangles of a manifold mesh.
    lam : float, optional
        L0 weight :math:`\lambda` (length squared). Default, as in the paper,
        :math:`0.02\, \bar l^2\, \bar\gamma` with :math:`\bar l` the mean edge
        length and :math:`\bar\gamma` the mean dihedral angle of the input.
        Larger values flatten more.
    beta0, beta_max, mu : float
        Penalty schedule (paper: 1e-3, 1e3, sqrt 2, i.e. 40 solves).
    alpha0 : float, optional
        Initial regulariser weight (default :math:`0.1\, \bar\gamma`).
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend. The matrix changes every iteration and each
        factorisation serves one solve, so ``"auto"`` takes ``"cvxopt"``, the
        fastest to factorise (:func:`~ddgkit.solvers.choose_backend`);
        the fill-reducing order of the first iteration is reused by the others.
    return_schedule : bool
        Also return the :class:`L0Schedule` used.

    Returns
    -------
    U : (n, 3) numpy.ndarray of float64
        Denoised positions.
        Rows of vertices no face uses equal the input (see the module notes).
    schedule : L0Schedule
        Only with ``return_schedule=True``.

    Raises
    ------
    ParameterError
        If a parameter is not positive, ``mu <= 1`` or ``beta_max < beta0``.
    MeshError
        If the mesh is malformed.
    NonManifoldError
        If an edge is in more than two faces (a :class:`MeshError`).

    See Also
    --------
    bilateral_denoise

    Notes
    -----
    ``D`` depends on the positions through the triangle areas; ddgkit
    rebuilds it from the current estimate every iteration (the paper's
    linearisation), so the matrix changes each step and is factorised each
    step: ``iterations = ceil(log(beta_max / beta0) / log(mu))`` sparse
    factorisations of an ``n x n`` SPD matrix with the 2-ring pattern. With
    SuperLU the fill-reducing order of the first one is reused. Boundary
    edges do not enter ``D``, nor do edges shorter than 1e-4 of the longest
    side of their two triangles (needles): their coefficients grow like the
    inverse relative length and would make the system numerically singular.

    Choosing ``lam``: the paper's default is a starting point. On fandisk
    with Gaussian noise of 0.2 mean edge lengths along the normals
    (``benchmarks/denoise_fandisk.py``; 6,475 vertices, 40 solves, almost
    all of the time in the factorisations) the mean
    face-normal error against the clean mesh was 15.6 degrees with the
    default, 1.9 with 4x, 1.7 with 8x and 2.2 with 16x (noisy input: 20.6);
    on faces next to sharp edges 13.7, 2.5, 2.0 and 2.6. At noise 0.05 /
    0.1 / 0.3 mean edge lengths the default gave 0.80 / 2.95 / 25.3 degrees
    and 8x 1.14 / 1.36 / 2.4, so the paper's value only suits weak noise;
    ``ddgkit smooth --method l0`` uses 8x unless told otherwise.

    References
    ----------
    .. [1] L. He, S. Schaefer. Mesh denoising via L0 minimization. ACM
           Transactions on Graphics 32(4) (SIGGRAPH), 2013.

    Examples
    --------
    A noisy cube comes back with flat faces:

    >>> import numpy as np, ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    >>> C = V / np.abs(V).max(axis=1, keepdims=True)     # project onto a cube
    >>> noisy = C + 0.02 * np.random.default_rng(0).normal(size=C.shape)
    >>> U = l0_denoise(noisy, F)
    >>> bool(np.abs(U - C).mean() < np.abs(noisy - C).mean())
    True
    """
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    b0 = as_positive(beta0, "beta0")
    bmax = as_positive(beta_max, "beta_max")
    m = as_positive(mu, "mu")
    if m <= 1.0:
        raise ParameterError(f"`mu` must be greater than 1, got {m}", parameter="mu")
    if bmax < b0:
        raise ParameterError(
            f"`beta_max` ({bmax}) must be at least `beta0` ({b0})", parameter="beta_max"
        )
    Vv, unused, kept = _park_unused(Vv, Ff)
    # in a unit-size frame (an exact power-of-two scale s, lam scaling as s^2): the
    # squared edge vectors cannot overflow or underflow at extreme coordinates
    Vv, scale = unit_frame(Vv, Ff)
    Q = _interior_edge_quads(Ff, n)
    lbar = mean_edge_length(Vv, Ff)
    gbar = _mean_dihedral(Vv, Ff, Q)
    lam_v = 0.02 * lbar * lbar * gbar if lam is None else as_positive(lam, "lam") / scale / scale
    a0 = 0.1 * gbar if alpha0 is None else float(alpha0)
    if alpha0 is not None and not (np.isfinite(a0) and a0 >= 0):
        raise ParameterError(f"`alpha0` must be non-negative, got {alpha0}", parameter="alpha0")
    R = _regulariser(Q, n)
    RtR = sp.csr_array(R.T @ R)
    Id = sp.eye_array(n, format="csr", dtype=np.float64)
    p = Vv.copy()
    beta, alpha = b0, a0
    backend = choose_backend(backend, few_solves=True)  # one solve per factorisation
    ordering = None
    its = 0
    while beta <= bmax * (1 + 1e-12):
        D = _edge_operator(p, Q, n)
        y = D @ p
        delta = np.where((np.einsum("ij,ij->i", y, y) >= lam_v / beta)[:, None], y, 0.0)
        K = sp.csr_array(Id + alpha * RtR + beta * (D.T @ D))
        s = SPDSolver(K, backend=backend, ordering=ordering)
        if ordering is None:
            ordering = s.ordering  # same pattern every iteration (None: cholespy interface)
        p = s.solve(Vv + beta * (D.T @ delta))
        beta *= m
        alpha *= 0.5
        its += 1
    p = scale_back(p, scale, "positions")
    p[unused] = kept
    if as_flag(return_schedule, "return_schedule"):
        lam_out = float(rescale(np.array(lam_v), scale, 2, "the L0 weight lam"))
        return p, L0Schedule(lam_out, a0, b0, bmax, m, its)
    return p
