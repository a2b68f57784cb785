r"""Laplace-Beltrami spectrum, spectral filters and the heat kernels (SCOPE A3, A7).

The eigenpairs solve the generalised problem

.. math:: W \phi_j = \lambda_j A \phi_j, \qquad \Phi^T A \Phi = I,
          \qquad 0 = \lambda_0 \le \lambda_1 \le \dots

(thesis Sec. 4.1.2, "Spectral smoothing"). A per-vertex field ``u`` has
spectral coefficients :math:`\beta = \Phi^T A u`, and a *filter* with
response :math:`h(\lambda)` returns :math:`\Phi\, h(\Lambda)\, \beta`.

The smallest eigenpairs are found by shift-invert Lanczos
(:func:`scipy.sparse.linalg.eigsh`) around a small negative shift
:math:`\sigma`, where ``W - sigma A`` is positive definite; its
factorisation is an :class:`~ddgkit.solvers.SPDSolver`, passed to ARPACK as
``OPinv`` and kept by :class:`LaplacianEigenpairsSolver`, so asking for more
modes later does not refactorise. With a lumped mass ARPACK works on the
equivalent standard problem of :math:`A^{-1/2} W A^{-1/2}` (no products
with ``A``). Small problems (``n <= 400`` or more than
a third of the spectrum) use a dense LAPACK solver instead.

The heat kernel :math:`k_t(x, y) = \sum_j e^{-\lambda_j t} \phi_j(x) \phi_j(y)`
is a function of the eigenpairs, so its three uses live here:
:func:`heat_kernel_filter` (a field diffused for one time),
:func:`spectral_heat` (the same as a time series) and
:func:`heat_kernel_signature` (the diagonal :math:`k_t(x, x)`). Each costs one
eigensolve plus O(n k) per time and column.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal, NamedTuple

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import LinearOperator, eigsh

from ._mesh import Mesh, mesh_input
from ._typing import ArrayLike, FloatArray
from ._validate import as_count, as_mesh, as_option, as_vertex_values, mesh_function
from .errors import ParameterError
from .operators.laplacian import cotan_laplacian
from .operators.lumped import LAPLACIANS, LaplacianKind, laplacian_operators
from .operators.mass import mass_matrix
from .solvers import Backend, SPDSolver

__all__ = [
    "Eigenpairs",
    "LaplacianEigenpairsSolver",
    "LaplacianEigensolver",
    "laplacian_eigenpairs",
    "spectral_filter",
    "low_pass_filter",
    "spectral_reconstruction",
    "heat_kernel_filter",
    "spectral_heat",
    "heat_kernel_signature",
    "point_cloud_eigenpairs",
]

SpectralMass = Literal["voronoi", "barycentric", "consistent"]
_MASSES = ("voronoi", "barycentric", "consistent")
_METHODS = ("auto", "sparse", "dense")


class Eigenpairs(NamedTuple):
    """The first ``k`` eigenpairs of ``W phi = lambda A phi``."""

    values: FloatArray
    """(k,) eigenvalues in increasing order (units 1 / length^2 for cotan)."""
    vectors: FloatArray
    """(n, k) A-orthonormal eigenvectors, one per column."""


def _as_times(times: ArrayLike, name: str = "times") -> FloatArray:
    a = np.asarray(times)
    if a.dtype.kind not in "iuf":  # text such as "0.1", bools, objects: not times
        raise ParameterError(f"`{name}` must be a number or a list of numbers, got {times!r}",
                             parameter=name)
    t = np.atleast_1d(a.astype(np.float64))
    if t.ndim != 1 or t.size == 0:
        raise ParameterError(f"`{name}` must be a number or a non-empty 1-D list", parameter=name)
    if not np.isfinite(t).all() or (t < 0).any():
        bad = t[~(np.isfinite(t) & (t >= 0))][0]
        raise ParameterError(f"`{name}` must be finite and non-negative, got {bad}", parameter=name)
    return t


def _has_repeated(lam: FloatArray) -> bool:
    """Whether two of the sorted eigenvalues ``lam`` agree to 1e-8 of the largest."""
    scale = float(np.abs(lam).max()) if lam.size else 0.0
    return bool((np.diff(lam) <= 1e-8 * scale).any())


def _dense_eigh(W: sp.csr_array, A: sp.csr_array, k: int) -> tuple[FloatArray, FloatArray]:
    """``k`` smallest pairs of ``W x = lambda A x`` by LAPACK, via a symmetric standard problem.

    ``C^{-1} W C^{-T} y = lambda y`` with ``A = C C^T`` (``C = sqrt(A)`` for a
    lumped mass), then ``x = C^{-T} y``; the MRRR driver (``evr``) with an
    index subset is several times faster than the generalised ``gvx`` route.
    """
    Wd = W.toarray()
    a = A.diagonal()
    Ac = A.tocoo()
    if not (Ac.data[Ac.row != Ac.col] != 0).any():  # diagonal (lumped) mass
        r = 1.0 / np.sqrt(a)
        S = Wd * r[:, None] * r[None, :]
        lam, y = sla.eigh(S, subset_by_index=[0, k - 1], driver="evr", check_finite=False)
        return lam, y * r[:, None]
    C = np.linalg.cholesky(A.toarray())
    S = sla.solve_triangular(C, sla.solve_triangular(C, Wd, lower=True).T, lower=True)
    lam, y = sla.eigh(0.5 * (S + S.T), subset_by_index=[0, k - 1], driver="evr", check_finite=False)
    return lam, sla.solve_triangular(C, y, lower=True, trans="T")


class LaplacianEigenpairsSolver:
    r"""Smallest eigenpairs of ``W phi = lambda A phi``, with the shift-invert factorisation kept.

    ``LaplacianEigensolver`` is the same class under its older name.

    The constructor builds ``W`` and ``A`` and factorises
    :math:`W - \sigma A` once; :meth:`eigenpairs` then runs shift-invert
    Lanczos with that factorisation, and the filters reuse the largest set
    of eigenpairs computed so far.

    Parameters
    ----------
    V : Mesh or (n, 3) array_like of float
        A :class:`~ddgkit.Mesh` (then ``F`` is omitted, and its validated
        arrays and cached operators are used), or vertex positions.
    F : (m, 3) array_like of int, optional
        Triangles (with positions ``V``).
    sigma : float, optional
        Shift, ``< 0`` (default ``-1e-8`` times the mean of
        ``diag(W) / diag(A)``, i.e. tiny against the spectrum's scale).
    laplacian : {"cotan", "uniform"}
        Stiffness matrix (uniform: graph Laplacian with degree "mass").
    mass : {"voronoi", "barycentric", "consistent"}
        Mass matrix of the cotan problem. The consistent (Galerkin) mass gives
        the P1 finite-element eigenvalues, which lie above the sphere's
        ``l (l + 1)``; the lumped masses (diagonal ``A``) lie below, with
        errors of the same second order and a smaller size (unit icosphere
        of 642 vertices, l <= 3: +0.6 to +2.1 % consistent, -0.0 to -1.6 %
        Voronoi).
    method : {"auto", "sparse", "dense"}
        Force the sparse (ARPACK) or dense (LAPACK) path; ``"auto"`` uses
        dense when ``n <= 400`` or ``k > n / 3``.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend (of each piece, on a mesh of several pieces).

    Attributes
    ----------
    W, A : scipy.sparse.csr_array
        The matrices of the problem.
    sigma : float
        The shift used.
    solver : SPDSolver
        Factorisation of ``W - sigma A`` on the used vertices.
    n : int
        Number of vertices.

    Raises
    ------
    ParameterError
        On an unknown option or a ``sigma`` that is not negative.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    laplacian_eigenpairs : One-off version.

    Notes
    -----
    Erratum: for the implicit (backward-Euler) step the thesis writes the
    spectral coefficients as :math:`\beta_j / (1 + \lambda_j)`; the correct
    ones are :math:`\beta_j / (1 + t \lambda_j)`, as eq. 4.5 implies. Use
    ``filter(u, lambda lam: 1 / (1 + t * lam))``.

    Eigenvectors are defined up to sign (and, in a degenerate eigenspace, up
    to rotation); ddgkit makes each positive at the first vertex where its
    magnitude exceeds 1e-3 of its maximum.

    Vertices no face uses. The problem is solved on the ``n_used`` vertices
    some face uses (so ``k <= n_used``): an unused vertex has no stiffness
    and would add a spurious zero eigenpair. Eigenvectors are 0 at unused
    vertices (so is the heat kernel signature), and :meth:`filter` (with the
    filters built on it) returns the input unchanged there. ``W`` and ``A``
    keep all ``n`` rows; ``A`` has unit mass at unused vertices.

    Dense path: with a lumped (diagonal) ``A`` the symmetric problem
    :math:`A^{-1/2} W A^{-1/2} y = \lambda y` is solved (Cholesky factor of
    ``A`` for the consistent mass) by LAPACK's MRRR driver on the wanted
    index range.

    Sparse path: ARPACK (tolerance 1e-12, ``ncv = 2k + 1``) is asked for
    exactly ``k`` pairs; with a lumped ``A`` it runs on the same standard
    problem, with operator :math:`S (W - \sigma A)^{-1} S`,
    :math:`S = A^{1/2}`, so it needs no products with ``A``. A final
    Rayleigh-Ritz step in the span gives the eigenvalues as Rayleigh
    quotients. Repeated eigenvalues: single-vector Lanczos can miss a copy of
    an exactly repeated eigenvalue, and on a connected mesh those exist only
    with exact symmetries (the icosphere). When two computed values agree to
    1e-8 of the largest, the query is repeated with ``k + max(8, k // 5)``
    pairs and a larger Krylov space, which makes a miss very unlikely; a
    generic mesh pays for one run only. Cost: one sparse factorisation of
    ``W - sigma A``, then ARPACK's O(ncv) solves and O(n ncv^2)
    orthogonalisation.

    Several connected pieces (of the joint pattern of ``W`` and ``A``): the
    problem is block diagonal, so each piece is factorised and solved on its
    own (pieces of at most 400 vertices densely) and the ``k`` smallest of
    the union are kept; every eigenvector lives on one piece. This is exact
    and has none of the union's repeated eigenvalues (one zero per piece,
    every eigenvalue of two congruent pieces twice). The largest piece (by
    area) is asked for ``k`` pairs, every other one only for its eigenvalues
    below the ``k``-th smallest found so far (Weyl's law sizes the request;
    it is repeated with twice as many while that bound is not reached), so
    the work grows with ``k`` and not with the number of pieces.
    :attr:`solver` is then made at first access.

    References
    ----------
    .. [1] B. Vallet, B. Levy. Spectral geometry processing with manifold
           harmonics. Computer Graphics Forum 27(2), 2008.

    Examples
    --------
    On a unit sphere the eigenvalues approach ``l (l + 1)``: 0, then 2
    three times.

    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    >>> es = LaplacianEigenpairsSolver(V, F)
    >>> es.eigenpairs(4).values.round(2).tolist()
    [0.0, 2.0, 2.0, 2.0]
    """

    def __init__(
        self,
        V: ArrayLike | Mesh,
        F: ArrayLike | None = None,
        *,
        sigma: float | None = None,
        laplacian: LaplacianKind = "cotan",
        mass: SpectralMass = "voronoi",
        method: Literal["auto", "sparse", "dense"] = "auto",
        backend: Backend = "auto",
    ) -> None:
        as_option(laplacian, LAPLACIANS, "laplacian")
        as_option(mass, _MASSES, "mass")
        as_option(method, _METHODS, "method")
        mesh, V, F = mesh_input(V, F)
        Vv, Ff = as_mesh(V, F)
        n = Vv.shape[0]
        if laplacian == "uniform":
            W, deg = laplacian_operators(Vv, Ff, laplacian="uniform")
            A = sp.diags_array(deg, format="csr")
        elif mesh is not None:  # the view's cached operators
            W = mesh.cotan_laplacian
            A = mesh.mass_matrix if mass == "voronoi" else mass_matrix(Vv, Ff, kind=mass)
        else:
            W = cotan_laplacian(Vv, Ff)
            A = mass_matrix(Vv, Ff, kind=mass)
            d = A.diagonal()
            if (d <= 0).any():  # unreferenced vertices: unit mass, zero stiffness
                A = sp.csr_array(A + sp.diags_array(np.where(d > 0, 0.0, 1.0), format="csr"))
        # solve on the vertices some face uses: an unused vertex (zero stiffness)
        # would add a spurious zero eigenpair; its eigenvector entries are 0
        used = np.zeros(n, dtype=bool)
        used[Ff.ravel()] = True
        self._used = None if used.all() or not used.any() else np.flatnonzero(used)
        Wu, Au = W, A
        if self._used is not None:
            Wu = sp.csr_array(W[self._used][:, self._used])
            Au = sp.csr_array(A[self._used][:, self._used])
        a = Au.diagonal()
        if sigma is None:
            sigma = -1e-8 * float(np.mean(Wu.diagonal() / a)) if Wu.nnz else -1e-8
        else:
            try:
                sg = float(sigma)
            except (TypeError, ValueError):
                sg = np.nan
            if not (np.isfinite(sg) and sg < 0):
                raise ParameterError(
                    f"`sigma` must be a negative number (W - sigma A must be positive "
                    f"definite), got {sigma!r}",
                    parameter="sigma",
                )
            sigma = sg
        self._W, self._A, self._sigma, self._n = W, A, float(sigma), n
        self._Wu, self._Au = Wu, Au
        self._nu = Wu.shape[0]
        self._method = method
        self._backend = backend
        Ac = Au.tocoo()
        lumped = not (Ac.data[Ac.row != Ac.col] != 0).any()
        self._lumped = np.sqrt(a) if lumped else None
        self._cache: Eigenpairs | None = None
        # the problem decouples over the connected pieces of the pattern of W and A
        ncomp, lab = connected_components(abs(Wu) + abs(Au), directed=False)
        self._ncomp = int(ncomp)
        self._pieces: _Pieces | None = None
        self._solver: SPDSolver | None = None
        if self._ncomp > 1:
            self._pieces = _Pieces(Wu, Au, lab, self._ncomp, self._sigma, backend)
        else:
            self._whole_solver()

    def _whole_solver(self) -> SPDSolver:
        """The factorisation of ``W - sigma A`` on the used vertices (made once)."""
        if self._solver is None:
            # symmetric positive definite by construction (W PSD, sigma < 0)
            self._solver = SPDSolver(
                sp.csr_array(self._Wu - self._sigma * self._Au), backend=self._backend
            )
        return self._solver

    W = property(lambda self: self._W, doc="Stiffness matrix.")
    A = property(lambda self: self._A, doc="Mass matrix.")
    sigma = property(lambda self: self._sigma, doc="Shift of the shift-invert factorisation.")
    solver = property(
        lambda self: self._whole_solver(),
        doc="SPDSolver of ``W - sigma A`` on the used vertices (on a mesh of several pieces "
        "made at first access: the eigenpairs use one factorisation per piece).",
    )
    n = property(lambda self: self._n, doc="Number of vertices.")

    def __repr__(self) -> str:
        return f"LaplacianEigenpairsSolver(n={self._n}, sigma={self._sigma:.3g})"

    def eigenpairs(self, k: int) -> Eigenpairs:
        """The ``k`` smallest eigenpairs.

        Parameters
        ----------
        k : int
            Number of pairs, ``1 <= k <= n_used``.

        Returns
        -------
        Eigenpairs
            ``values`` (k,) increasing and ``vectors`` (n, k) with
            ``vectors.T @ A @ vectors == I``.

        Raises
        ------
        ParameterError
            If ``k < 1`` or ``k > n``.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
        >>> LaplacianEigenpairsSolver(V, F).eigenpairs(2).vectors.shape
        (42, 2)
        """
        k = as_count(k, "k", minimum=1)
        nu = self._nu
        if k > nu:
            what = "vertices" if nu == self._n else "vertices used by a face"
            raise ParameterError(
                f"`k` = {k} is larger than the number of {what}, {nu}", parameter="k"
            )
        c = self._cache
        if c is not None and c.values.size >= k:
            return Eigenpairs(c.values[:k].copy(), c.vectors[:, :k].copy())
        Wm, Am = self._Wu, self._Au
        dense = self._method == "dense" or (self._method == "auto" and (nu <= 400 or 3 * k > nu))
        if self._pieces is not None and self._method != "dense":
            # piece by piece (each piece small or asked for many pairs is solved densely)
            lam, phi = self._pieces.eigenpairs(k, self._lumped, self._method)
        elif dense or k >= nu - 1:  # ARPACK needs k < n - 1 in shift-invert mode
            lam, phi = _dense_eigh(Wm, Am, k)
        else:
            solve = self._whole_solver().solve
            lam, phi = _sparse_pairs(Wm, Am, solve, self._lumped, self._sigma, k)
        # sign convention: the first vertex where |phi| exceeds 1e-3 of its
        # maximum is positive (robust to ties on symmetric meshes, unlike argmax)
        mag = np.abs(phi)
        first = np.argmax(mag > 1e-3 * mag.max(axis=0, keepdims=True), axis=0)
        sgn = np.sign(phi[first, np.arange(phi.shape[1])])
        phi = phi * np.where(sgn == 0, 1.0, sgn)
        lam = np.maximum(lam, 0.0) if Wm.nnz else lam
        if self._used is not None:  # zeros at the vertices no face uses
            full = np.zeros((self._n, phi.shape[1]))
            full[self._used] = phi
            phi = full
        out = Eigenpairs(np.ascontiguousarray(lam, dtype=np.float64), np.ascontiguousarray(phi))
        self._cache = out
        return Eigenpairs(out.values.copy(), out.vectors.copy())

    def coefficients(self, U: ArrayLike, k: int) -> FloatArray:
        r"""Spectral coefficients :math:`\beta = \Phi^T A u` of a field on the first ``k`` modes.

        Parameters
        ----------
        U : (n,) or (n, c) array_like of float
            The field.
        k : int
            Number of modes.

        Returns
        -------
        beta : (k,) or (k, c) numpy.ndarray of float64

        Raises
        ------
        ParameterError
            If ``U`` has the wrong length or ``k`` is out of range.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
        >>> es = LaplacianEigenpairsSolver(V, F)
        >>> beta = es.coefficients(np.ones(len(V)), 3)     # only the constant mode
        >>> np.round(np.abs(beta), 6).tolist()[1:]
        [0.0, 0.0]
        """
        u = as_vertex_values(U, self._n, name="U")
        ep = self.eigenpairs(k)
        return ep.vectors.T @ (self._A @ u)

    def filter(
        self, U: ArrayLike, response: Callable[[FloatArray], ArrayLike], *, k: int
    ) -> FloatArray:
        r"""Filtered field :math:`\Phi\, h(\Lambda)\, \Phi^T A u` on the first ``k`` modes.

        Parameters
        ----------
        U : (n,) or (n, c) array_like of float
            The field (for geometry: ``V``).
        response : callable
            ``h(lambda) -> weights``, called once with the ``(k,)`` eigenvalues.
        k : int
            Number of modes.

        Returns
        -------
        U_filtered : (n,) or (n, c) numpy.ndarray of float64

        Raises
        ------
        ParameterError
            If ``U`` or ``k`` is invalid, or ``response`` does not return
            ``k`` finite weights.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
        >>> es = LaplacianEigenpairsSolver(V, F)
        >>> u = es.filter(V[:, 2], lambda lam: np.exp(-0.1 * lam), k=4)
        >>> bool(np.abs(u).max() < np.abs(V[:, 2]).max())
        True
        """
        u = as_vertex_values(U, self._n, name="U")
        ep = self.eigenpairs(k)
        h = np.asarray(response(ep.values.copy()), dtype=np.float64)
        if h.shape != (ep.values.size,) or not np.isfinite(h).all():
            raise ParameterError(
                f"`response` must return {ep.values.size} finite weights, got shape {h.shape}",
                parameter="response",
            )
        beta = ep.vectors.T @ (self._A @ u)
        beta = h * beta if beta.ndim == 1 else h[:, None] * beta
        out = ep.vectors @ beta
        if self._used is not None:  # vertices no face uses keep their values
            keep = np.ones(self._n, dtype=bool)
            keep[self._used] = False
            out[keep] = u[keep]
        return out

    def heat_kernel_signature(self, times: ArrayLike, *, k: int) -> FloatArray:
        r"""Heat kernel signature :math:`\sum_j e^{-\lambda_j t} \phi_j(x)^2` (pointwise, 1/area).

        Parameters
        ----------
        times : float or (T,) array_like of float
            Diffusion times, ``>= 0``.
        k : int
            Number of modes in the truncated sum.

        Returns
        -------
        hks : (n, T) numpy.ndarray of float64

        Raises
        ------
        ParameterError
            If a time is negative or ``k`` out of range.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
        >>> LaplacianEigenpairsSolver(V, F).heat_kernel_signature([0.1, 1.0], k=10).shape
        (42, 2)
        """
        t = _as_times(times)
        ep = self.eigenpairs(k)
        return (ep.vectors**2) @ np.exp(-np.outer(ep.values, t))


def _lanczos(
    Wm: sp.csr_array,
    Am: sp.csr_array,
    solve: Callable[[FloatArray], FloatArray],
    lumped: FloatArray | None,
    sigma: float,
    kk: int,
) -> tuple[FloatArray, FloatArray]:
    """``kk`` smallest pairs by shift-invert ARPACK, A-orthonormal, increasing.

    ``solve``: ``(W - sigma A)^{-1}``; ``lumped``: ``sqrt(diag A)`` for a
    diagonal ``A``, else ``None``.
    """
    nu = Wm.shape[0]
    v0 = np.random.default_rng(0).standard_normal(nu)
    ncv = min(nu, max(2 * kk + 1, 24))
    if lumped is not None:
        # diagonal A: the standard problem of C = A^-1/2 W A^-1/2, whose
        # shift-invert operator is s (W - sigma A)^-1 s with s = sqrt(diag A);
        # ARPACK then needs no A-products or A-inner products
        s = lumped

        def opinv(b: FloatArray) -> FloatArray:
            x = solve(b.reshape(-1) * s)
            x *= s
            return x

        op = LinearOperator((nu, nu), matvec=opinv, dtype=np.float64)
        lam, y = eigsh(op, k=kk, sigma=sigma, which="LM", OPinv=op, v0=v0, ncv=ncv, tol=1e-12)
        phi = y / s[:, None]
        orthonormal = True  # ARPACK's Ritz vectors y are orthonormal (DGKS)
    else:
        op = LinearOperator((nu, nu), matvec=solve, dtype=np.float64)
        lam, phi = eigsh(
            Wm, k=kk, M=Am, sigma=sigma, which="LM", OPinv=op, v0=v0, ncv=ncv, tol=1e-12
        )
        orthonormal = False
    order = np.argsort(lam)
    lam, phi = lam[order], phi[:, order]
    if not orthonormal:
        # A-orthonormalise (the A-inner products of the generalised mode lose
        # a little orthogonality in clusters)
        G = phi.T @ (Am @ phi)
        Lc = np.linalg.cholesky(0.5 * (G + G.T))
        phi = sla.solve_triangular(Lc, phi.T, lower=True).T
    # Rayleigh-Ritz in the span, to split clusters consistently
    H = phi.T @ (Wm @ phi)
    lam, R = np.linalg.eigh(0.5 * (H + H.T))
    return lam, phi @ R


def _sparse_pairs(
    Wm: sp.csr_array,
    Am: sp.csr_array,
    solve: Callable[[FloatArray], FloatArray],
    lumped: FloatArray | None,
    sigma: float,
    k: int,
) -> tuple[FloatArray, FloatArray]:
    """``k`` smallest pairs of one connected problem (ARPACK; needs ``k <= n - 2``).

    Single-vector Lanczos can miss a copy of a repeated eigenvalue, which on
    a connected mesh only exists when the mesh has exact symmetries (a
    sphere's spectrum is full of them). A (numerically) repeated value in the
    result reveals such a spectrum; the query is then repeated with a margin
    of extra pairs and a larger Krylov space, which makes a miss very
    unlikely. Generic meshes have simple eigenvalues and take the first run
    only.
    """
    nu = Wm.shape[0]
    kk = min(nu - 2, k)
    big = min(nu - 2, k + max(8, k // 5))
    lam, phi = _lanczos(Wm, Am, solve, lumped, sigma, kk)
    if big > kk and _has_repeated(lam):
        lam, phi = _lanczos(Wm, Am, solve, lumped, sigma, big)
    return lam[:k], phi[:, :k]


#: pieces of at most this many vertices are solved densely (and not factorised)
_DENSE_PIECE = 400


def _weyl_guess(area: float, lam: float) -> int:
    """Pairs to ask a piece of ``area`` for, to reach its eigenvalues below ``lam``.

    Weyl's law: a surface of area ``a`` has about ``a lam / (4 pi)``
    eigenvalues below ``lam``; asked for 1.5 times that plus 4 (the caller
    asks again with more if the largest computed one is still below ``lam``).
    """
    return int(np.ceil(1.5 * area * lam / (4.0 * np.pi))) + 4


class _Pieces:
    """The eigenproblem of a mesh of several connected pieces, piece by piece.

    ``W`` and ``A`` are block diagonal over the connected pieces of their
    joint pattern, so the spectrum is the union of the pieces' spectra, each
    eigenvector living on one piece. Solving the pieces apart is exact and
    removes the repeated eigenvalues a union has (the zero eigenvalue once
    per piece, every eigenvalue of two congruent pieces twice) that
    single-vector Lanczos on the whole could miss. The pieces go largest
    area first. The first takes ``k`` pairs; each later one needs only its
    eigenvalues below ``lam_k``, the ``k``-th smallest found so far, whose
    number Weyl's law estimates as ``area * lam_k / (4 pi)``: it is asked
    for 1.5 times that plus 4, and asked again with twice as many while its
    largest computed eigenvalue is still below ``lam_k`` (so none below is
    missed). Once ``lam_k`` is 0 (``k`` pieces' constant modes), the other
    pieces can only tie and are skipped.
    """

    def __init__(
        self,
        W: sp.csr_array,
        A: sp.csr_array,
        lab: np.ndarray,
        ncomp: int,
        sigma: float,
        backend: Backend,
    ) -> None:
        order = np.argsort(lab, kind="stable")  # vertices grouped piece by piece
        self.order = order
        counts = np.bincount(lab, minlength=ncomp)
        self.start = np.concatenate(([0], np.cumsum(counts)))
        self.W = sp.csr_array(W[order][:, order])  # block diagonal, blocks contiguous
        self.A = sp.csr_array(A[order][:, order])
        area = np.bincount(lab, weights=np.asarray(A.sum(axis=1)).ravel(), minlength=ncomp)
        self.area = area
        self.by_area = np.argsort(-area, kind="stable")
        self.sigma = sigma
        # a constant mode's computed eigenvalue is rounding of the operator's scale
        # (about 1e-16 of diag W / diag A); 1e-12 of the mean of that ratio is far above
        # it and far below any non-zero eigenvalue of a piece
        d = A.diagonal()
        self.zero = 1e-12 * float(np.mean(W.diagonal() / np.where(d > 0, d, 1.0)))
        self.backend = backend
        self.blocks: dict[int, tuple[sp.csr_array, sp.csr_array]] = {}
        # a piece's factorisation is made when it is first asked for sparse pairs (the
        # pieces skipped once lam_k is a constant mode are never factorised)
        self.solvers: dict[int, SPDSolver] = {}

    def block(self, c: int) -> tuple[sp.csr_array, sp.csr_array]:
        """``W`` and ``A`` of piece ``c`` (sliced once: a piece asked again reuses them)."""
        if c not in self.blocks:
            s, e = self.start[c], self.start[c + 1]
            self.blocks[c] = (sp.csr_array(self.W[s:e, s:e]), sp.csr_array(self.A[s:e, s:e]))
        return self.blocks[c]

    def pairs(
        self, c: int, kc: int, lumped: FloatArray | None, method: str
    ) -> tuple[FloatArray, FloatArray]:
        """``kc`` smallest pairs of piece ``c`` (dense for a small piece)."""
        Wc, Ac = self.block(c)
        nc = Wc.shape[0]
        dense = method == "dense" or nc <= _DENSE_PIECE or 3 * kc > nc or kc >= nc - 1
        if dense:
            return _dense_eigh(Wc, Ac, kc)
        if c not in self.solvers:  # W - sigma A: positive definite (W PSD, sigma < 0)
            self.solvers[c] = SPDSolver(sp.csr_array(Wc - self.sigma * Ac), backend=self.backend)
        s = None if lumped is None else lumped[self.order[self.start[c] : self.start[c + 1]]]
        return _sparse_pairs(Wc, Ac, self.solvers[c].solve, s, self.sigma, kc)

    def eigenpairs(
        self, k: int, lumped: FloatArray | None, method: str
    ) -> tuple[FloatArray, FloatArray]:
        """The ``k`` smallest pairs of the union, increasing; vectors in the input order.

        Keeps the ``k`` smallest values found so far (value, piece, column), so
        the work per piece is ``O(k)`` however many pieces there are; stops once
        the ``k``-th is a constant mode (below ``zero``, far under any non-zero
        eigenvalue and far above the constant modes' rounding).
        """
        best = np.empty(0)
        src = np.empty((0, 2), dtype=np.int64)  # (index into vecs, column)
        vecs: list[tuple[int, FloatArray]] = []
        lam_k = np.inf
        for c in self.by_area.tolist():
            if lam_k <= self.zero:
                break  # every other piece can only add ties at zero
            nc = int(self.start[c + 1] - self.start[c])
            cap = min(k, nc)
            kc = cap
            if np.isfinite(lam_k):
                kc = min(cap, _weyl_guess(float(self.area[c]), lam_k))
            while True:
                lam_c, phi_c = self.pairs(c, kc, lumped, method)
                if kc >= cap or lam_c[-1] >= lam_k:
                    break
                kc = min(cap, 2 * kc)
            lam_c = np.maximum(lam_c, 0.0)
            cols = np.stack([np.full(lam_c.size, len(vecs)), np.arange(lam_c.size)], axis=1)
            vecs.append((c, phi_c))
            vals = np.concatenate([best, lam_c])
            keep = np.argsort(vals, kind="stable")[:k]
            best, src = vals[keep], np.concatenate([src, cols])[keep]
            if best.size >= k:
                lam_k = float(best[-1])
        phi = np.zeros((self.order.shape[0], k))
        for j, (o, col) in enumerate(src.tolist()):
            c, v = vecs[o]
            phi[self.order[self.start[c] : self.start[c + 1]], j] = v[:, col]
        return best, phi


@mesh_function
def laplacian_eigenpairs(
    V: ArrayLike,
    F: ArrayLike,
    k: int,
    *,
    sigma: float | None = None,
    laplacian: LaplacianKind = "cotan",
    mass: SpectralMass = "voronoi",
) -> Eigenpairs:
    r"""The ``k`` smallest eigenpairs of ``W phi = lambda A phi`` (one-off).

    .. math:: W \phi_j = \lambda_j A \phi_j, \qquad \Phi^T A \Phi = I.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    k : int
        Number of eigenpairs, ``1 <= k <= n_used``.
    sigma : float, optional
        Negative shift (see :class:`LaplacianEigenpairsSolver`).
    laplacian : {"cotan", "uniform"}
        Stiffness matrix.
    mass : {"voronoi", "barycentric", "consistent"}
        Mass matrix.

    Returns
    -------
    Eigenpairs
        ``values`` (k,) increasing, in 1 / length^2 for cotan (``lambda_0 = 0``
        up to rounding on each connected component), and ``vectors`` (n, k),
        A-orthonormal (pointwise values).

    Raises
    ------
    ParameterError
        If ``k < 1``, ``k > n`` or an option is unknown.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    LaplacianEigenpairsSolver : Keeps the factorisation for further queries.

    Notes
    -----
    Sign: eigenvalues are non-negative because ``W`` is PSD (libigl's
    ``cotmatrix`` gives ``-W`` and negative eigenvalues).

    Thesis: Sec. 4.1.2, "Spectral smoothing"; Algorithm 6.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=2.0, subdivisions=3)
    >>> laplacian_eigenpairs(V, F, 2).values.round(2).tolist()   # 2 / r^2
    [0.0, 0.5]
    """
    return LaplacianEigenpairsSolver(
        V, F, sigma=sigma, laplacian=laplacian, mass=mass
    ).eigenpairs(k)


#: The older name of :class:`LaplacianEigenpairsSolver` (the same class).
LaplacianEigensolver = LaplacianEigenpairsSolver


@mesh_function
def spectral_filter(
    V: ArrayLike,
    F: ArrayLike,
    U: ArrayLike,
    response: Callable[[FloatArray], ArrayLike],
    *,
    k: int,
    laplacian: LaplacianKind = "cotan",
) -> FloatArray:
    r"""A per-vertex field filtered in the Laplace-Beltrami eigenbasis.

    .. math:: u_h = \sum_{j < k} h(\lambda_j)\, \beta_j\, \phi_j, \qquad
              \beta = \Phi^T A u .

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    U : (n,) or (n, c) array_like of float
        The field (``V`` itself to filter the geometry).
    response : callable
        ``h(lambda)``, called with the ``(k,)`` eigenvalues.
    k : int
        Number of modes, ``1 <= k <= n_used``.
    laplacian : {"cotan", "uniform"}
        Stiffness matrix.

    Returns
    -------
    U_filtered : (n,) or (n, c) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        If ``k`` is out of range, ``U`` has the wrong length, or ``response``
        misbehaves.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    low_pass_filter, heat_kernel_filter, LaplacianEigenpairsSolver.filter

    Notes
    -----
    Erratum: the implicit step :math:`(A + tW) u_t = A u_0` has spectral
    coefficients :math:`\beta_j / (1 + t\lambda_j)`, not
    :math:`\beta_j / (1 + \lambda_j)` as the thesis writes; with all ``n``
    modes, ``response = lambda lam: 1 / (1 + t * lam)`` reproduces one
    backward-Euler step exactly.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    >>> U = spectral_filter(V, F, V, lambda lam: 1.0 / (1.0 + 0.1 * lam), k=len(V))
    >>> U.shape
    (42, 3)
    """
    return LaplacianEigenpairsSolver(V, F, laplacian=laplacian).filter(U, response, k=k)


@mesh_function
def low_pass_filter(
    V: ArrayLike,
    F: ArrayLike,
    U: ArrayLike,
    *,
    k: int,
    cutoff: float | None = None,
) -> FloatArray:
    r"""A per-vertex field with every frequency above a cutoff removed (ideal low-pass).

    .. math:: u_{\text{low}} = \sum_{j < k,\ \lambda_j \le c} \beta_j \phi_j.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    U : (n,) or (n, c) array_like of float
        The field.
    k : int
        Number of modes computed.
    cutoff : float, optional
        Keep only modes with ``lambda <= cutoff`` (default: all ``k``).

    Returns
    -------
    U_low : (n,) or (n, c) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        If ``k`` is out of range or ``cutoff`` is negative.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    spectral_reconstruction, spectral_filter

    Examples
    --------
    A constant field passes unchanged:

    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    >>> np.round(low_pass_filter(V, F, np.full(len(V), 3.0), k=1), 12).max()
    np.float64(3.0)
    """
    if cutoff is None:

        def h(lam: FloatArray) -> FloatArray:
            return np.ones_like(lam)
    else:
        c = float(_as_times(cutoff, "cutoff")[0])

        def h(lam: FloatArray) -> FloatArray:
            return (lam <= c).astype(np.float64)

    return LaplacianEigenpairsSolver(V, F).filter(U, h, k=k)


@mesh_function
def spectral_reconstruction(V: ArrayLike, F: ArrayLike, *, k: int) -> FloatArray:
    r"""Vertex positions rebuilt from the first ``k`` manifold harmonics.

    .. math:: V_k = \Phi_k \Phi_k^T A V.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    k : int
        Number of modes, ``1 <= k <= n_used`` (vertices used by a face);
        ``k = n_used`` returns ``V`` exactly (to rounding).

    Returns
    -------
    V_k : (n, 3) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        If ``k`` is out of range.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    low_pass_filter

    References
    ----------
    .. [1] B. Levy. Laplace-Beltrami eigenfunctions towards an algorithm that
           "understands" geometry. Shape Modeling International, 2006.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    >>> bool(np.allclose(spectral_reconstruction(V, F, k=len(V)), V, atol=1e-10))
    True
    """
    Vv, Ff = as_mesh(V, F)
    return LaplacianEigenpairsSolver(Vv, Ff).filter(Vv, np.ones_like, k=k)


# -- heat kernels: functions of the eigenpairs ----------------------------------------


@mesh_function
def heat_kernel_filter(V: ArrayLike, F: ArrayLike, U: ArrayLike, *, t: float, k: int) -> FloatArray:
    r"""A per-vertex field diffused for time ``t`` by the truncated heat kernel.

    .. math:: u_t = \sum_{j < k} e^{-t \lambda_j} \beta_j \phi_j,

    the exact solution of :math:`\partial_t u = \Delta u` restricted to the
    first ``k`` modes (thesis Algorithm 6).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    U : (n,) or (n, c) array_like of float
        The field at time 0.
    t : float
        Diffusion time, ``>= 0`` (length squared).
    k : int
        Number of modes.

    Returns
    -------
    U_t : (n,) or (n, c) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        If ``t < 0`` or ``k`` is out of range.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    spectral_heat : The same as a time series.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    >>> Ut = heat_kernel_filter(V, F, V, t=0.1, k=4)   # sphere radius e^{-2t}
    >>> round(float(np.linalg.norm(Ut, axis=1).mean()), 3), round(float(np.exp(-0.2)), 3)
    (0.819, 0.819)
    """
    tt = float(_as_times(t, "t")[0])
    return LaplacianEigenpairsSolver(V, F).filter(U, lambda lam: np.exp(-tt * lam), k=k)


@mesh_function
def spectral_heat(
    V: ArrayLike,
    F: ArrayLike,
    u0: ArrayLike,
    *,
    times: ArrayLike,
    k: int,
    laplacian: LaplacianKind = "cotan",
) -> FloatArray:
    r"""Time series of the heat equation solved on the first ``k`` eigenmodes.

    .. math:: u(t) = \sum_{j < k} e^{-\lambda_j t}\, \beta_j\, \phi_j, \qquad
              \beta = \Phi^T A u_0,

    the exact solution of the semi-discrete equation :math:`A \dot u = -W u`
    when ``k = n`` (thesis Sec. 4.1.2, Algorithm 6).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    u0 : (n,) or (n, c) array_like of float
        Initial temperatures.
    times : float or (T,) array_like of float
        Times ``>= 0``.
    k : int
        Number of modes, ``1 <= k <= n_used`` (vertices used by a face).
    laplacian : {"cotan", "uniform"}
        Which operator.

    Returns
    -------
    series : (T, n) or (T, n, c) numpy.ndarray of float64
        A vertex no face uses keeps its ``u0`` (no heat flows to or from it).

    Raises
    ------
    ParameterError
        If a time is negative, ``k`` out of range, or ``u0`` the wrong length.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    heat_diffusion, heat_kernel_filter

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    >>> spectral_heat(V, F, V[:, 2], times=[0.0, 0.1], k=10).shape
    (2, 42)
    """
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    u = as_vertex_values(u0, n, name="u0")
    tt = _as_times(times)
    es = LaplacianEigenpairsSolver(Vv, Ff, laplacian=laplacian)
    ep = es.eigenpairs(k)
    beta = ep.vectors.T @ (es.A @ u)
    decay = np.exp(-np.outer(tt, ep.values))  # (T, k)
    if u.ndim == 1:
        out = (decay * beta[None, :]) @ ep.vectors.T
    else:
        out = np.einsum("tk,kc,nk->tnc", decay, beta, ep.vectors)
    unused = np.ones(n, dtype=bool)
    unused[Ff.ravel()] = False
    if unused.any() and Ff.shape[0]:  # no face, no flow: these keep u0
        out[:, unused] = u[unused]
    return out


@mesh_function
def heat_kernel_signature(
    V: ArrayLike,
    F: ArrayLike,
    times: ArrayLike,
    *,
    k: int = 100,
    laplacian: LaplacianKind = "cotan",
) -> FloatArray:
    r"""Heat kernel signature of every vertex (pointwise: units 1 / area).

    .. math:: \mathrm{HKS}(x, t) = k_t(x, x) = \sum_{j < k} e^{-\lambda_j t}\, \phi_j(x)^2,

    the heat that stays at ``x`` after time ``t`` when a unit of heat starts
    there (Sun, Ovsjanikov and Guibas 2009). Small ``t`` reflects local
    curvature (:math:`\approx 1/(4\pi t) + K/(12\pi)`), large ``t`` tends to
    ``1 / area``.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    times : float or (T,) array_like of float
        Diffusion times ``>= 0``.
    k : int
        Number of modes (capped at ``n``).
    laplacian : {"cotan", "uniform"}
        Stiffness matrix.

    Returns
    -------
    hks : (n, T) numpy.ndarray of float64
        Positive; invariant under rigid motions; scales as
        ``hks(s V, s^2 t) = hks(V, t) / s^2``.

    Raises
    ------
    ParameterError
        If a time is negative or ``k < 1``.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    LaplacianEigenpairsSolver.heat_kernel_signature

    Notes
    -----
    Truncation: end ``k`` after a complete eigenvalue cluster (or use all
    modes on small meshes). A sum cut inside a repeated eigenvalue depends
    on the basis ARPACK picked in that eigenspace, and so is not exactly
    invariant under rigid motions. The truncation error at time ``t`` is
    at most about :math:`e^{-\lambda_k t}` times the remaining modes, so
    small times need many modes.

    References
    ----------
    .. [1] J. Sun, M. Ovsjanikov, L. Guibas. A concise and provably
           informative multi-scale signature based on heat diffusion.
           Computer Graphics Forum 28(5), 2009.

    Examples
    --------
    At a long time only the constant mode is left, ``1 / area``:

    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    >>> h = heat_kernel_signature(V, F, [100.0], k=10)
    >>> round(float(h.max() * ddg.total_area(V, F)), 6)
    1.0
    """
    Vv, Ff = as_mesh(V, F)
    k = min(as_count(k, "k", minimum=1), Vv.shape[0])
    if k == 0:  # a mesh without vertices: no rows
        return np.zeros((0, _as_times(times).size))
    return LaplacianEigenpairsSolver(Vv, Ff, laplacian=laplacian).heat_kernel_signature(times, k=k)


def point_cloud_eigenpairs(
    P: ArrayLike,
    k: int,
    *,
    n_neighbors: int = 30,
    mollify_factor: float = 1e-5,
    sigma: float | None = None,
) -> Eigenpairs:
    r"""The ``k`` smallest eigenpairs of a point cloud's Laplacian (SCOPE P3).

    .. math:: W \phi_j = \lambda_j A \phi_j, \qquad \Phi^T A \Phi = I,

    with ``W``, ``A`` of :func:`ddgkit.pointcloud.point_cloud_laplacian`
    (Sharp and Crane's tufted local-Delaunay operator), solved as
    :func:`laplacian_eigenpairs` solves a mesh's: shift-invert Lanczos with
    one sparse factorisation of ``W - sigma A`` (LAPACK for ``n <= 400``).

    Parameters
    ----------
    P : (n, 3) array_like of float
        Points (finite, distinct).
    k : int
        Number of eigenpairs, ``1 <= k <= n``.
    n_neighbors : int
        Neighbours of the local triangulations (the point not counted).
    mollify_factor : float
        Intrinsic mollification, relative to the mean edge length.
    sigma : float, optional
        Negative shift (default ``-1e-8`` times the mean of ``diag(W) / diag(A)``).

    Returns
    -------
    Eigenpairs
        ``values`` (k,) increasing, in 1 / length^2 (``lambda_0 = 0`` to
        rounding on each connected piece), ``vectors`` (n, k) A-orthonormal
        (pointwise values), each positive at the first point where its
        magnitude exceeds 1e-3 of its maximum.

    Raises
    ------
    MeshError
        On invalid points (NaN, duplicates named), or a point in no local triangle.
    ParameterError
        If ``k`` is out of range, or on a bad option.

    See Also
    --------
    laplacian_eigenpairs, ddgkit.pointcloud.point_cloud_laplacian

    Notes
    -----
    On the unit sphere the eigenvalues approach :math:`l (l + 1)` (with
    multiplicity ``2 l + 1``); measured on Fibonacci points, the first 25
    are within 0.27 % at 10k points and 0.025 % at 100k
    (``tests/test_pointcloud_heat.py``). Cost: the operator, one sparse
    factorisation and ``O(k)`` Lanczos solves.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, _ = ddg.icosphere(radius=2.0, subdivisions=3)
    >>> point_cloud_eigenpairs(V, 2, n_neighbors=12).values.round(2).tolist()  # 2 / r^2
    [0.0, 0.5]
    """
    from .pointcloud.laplacian import point_cloud_laplacian

    W, A = point_cloud_laplacian(P, n_neighbors=n_neighbors, mollify_factor=mollify_factor)
    n = W.shape[0]
    kk = as_count(k, "k", minimum=1)
    if kk > n:
        raise ParameterError(f"`k`={kk} exceeds the number of points {n}", parameter="k")
    a = A.diagonal()
    if not (a > 0).all():
        from .errors import DegenerateError

        i = int(np.flatnonzero(~(a > 0))[0])
        raise DegenerateError(f"point {i} is in no local triangle (no area)", vertex=i)
    if sigma is None:
        sg = -1e-8 * float(np.mean(W.diagonal() / a))
    else:
        sg = float(sigma)
        if not sg < 0:
            raise ParameterError(f"`sigma` must be negative, got {sigma!r}", parameter="sigma")
    if n <= 400 or kk >= n - 1:
        lam, phi = _dense_eigh(W, A, kk)
    else:
        solver = SPDSolver(sp.csr_array(W - sg * A), symmetry_rtol=np.inf)
        lam, phi = _sparse_pairs(W, A, solver.solve, np.sqrt(a), sg, kk)
    mag = np.abs(phi)
    first = np.argmax(mag > 1e-3 * mag.max(axis=0, keepdims=True), axis=0)
    sgn = np.sign(phi[first, np.arange(phi.shape[1])])
    phi = phi * np.where(sgn == 0, 1.0, sgn)
    return Eigenpairs(np.ascontiguousarray(np.maximum(lam, 0.0)), np.ascontiguousarray(phi))
