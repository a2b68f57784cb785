r"""Energy fairing: minimisers of the Laplacian energy ``||L u||_A^2`` (thesis Sec. 4.1.2, A6).

:class:`FairingSolver` / :func:`fairing` add a fidelity term
``w ||u - u0||_A^2`` and factorise ``W A^{-1} W + w A`` once;
:func:`constrained_fairing` holds vertices fixed instead
(:class:`~ddgkit.solvers.DirichletSPDSolver`). Building the bi-Laplacian
``W A^{-1} W`` costs one sparse product, O(nnz(W) d) with ``d`` the largest
vertex degree; then one factorisation and one solve per field.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike, FloatArray
from .._validate import as_indices, as_mesh, as_option, as_positive, mesh_function
from ..errors import DDGError, ParameterError
from ..operators.lumped import LAPLACIANS, LaplacianKind, laplacian_operators
from ..solvers import Backend, DirichletSPDSolver, SPDSolver, choose_backend
from ._common import _as_field, _park, _unpark, _unused_rows

__all__ = ["FairingSolver", "fairing", "constrained_fairing"]


def _bilaplacian(W: sp.csr_array, a: FloatArray) -> sp.csr_array:
    B = sp.csr_array(W @ sp.diags_array(1.0 / a, format="csr") @ W)
    B = sp.csr_array(0.5 * (B + B.T))
    B.sum_duplicates()
    return B


class _MixedFairing:
    """LU of the mixed form ``[[w A, W], [W, -A]] [u; v] = [w A u0; 0]`` (``v = A^-1 W u``).

    Used when the Cholesky factorisation of ``W A^-1 W + w A`` fails: squaring
    ``W`` squares its condition number, the mixed form does not.
    """

    def __init__(self, W: sp.csr_array, a: FloatArray, w: float) -> None:
        from scipy.sparse.linalg import splu

        A = sp.diags_array(a, format="csr")
        K = sp.block_array([[w * A, W], [W, -A]], format="csc", dtype=np.float64)
        self._n = a.size
        self._K = K  # kept for pickling: SuperLU objects do not pickle
        try:
            self._lu = splu(K)
        except RuntimeError as exc:  # exactly singular: cannot happen with a > 0
            raise DDGError(f"the fairing system is singular ({exc})") from None

    def __getstate__(self) -> dict[str, Any]:
        """The matrix without its LU (refactorised by :meth:`__setstate__`)."""
        return {"_n": self._n, "_K": self._K}

    def __setstate__(self, state: dict[str, Any]) -> None:
        from scipy.sparse.linalg import splu

        self.__dict__.update(state)
        self._lu = splu(self._K)

    def solve(self, b: FloatArray) -> FloatArray:
        rhs = np.zeros((2 * self._n,) + b.shape[1:])
        rhs[: self._n] = b
        return np.ascontiguousarray(self._lu.solve(rhs)[: self._n])


class FairingSolver:
    r"""Energy fairing: the minimiser of ``||L u||_A^2 + w ||u - u0||_A^2``, factorised once.

    With ``L = A^{-1} W`` and lumped ``A`` the energy

    .. math:: E(u) = u^T W A^{-1} W u + w\,(u - u_0)^T A\, (u - u_0)

    is minimised by the solution of

    .. math:: (W A^{-1} W + w A)\, u = w A\, u_0,

    whose matrix is factorised in the constructor.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions defining the operators.
    F : (m, 3) array_like of int
        Triangles.
    weight : float
        Fidelity weight ``w > 0`` (units 1/length^4 for cotan: large ``w``
        keeps ``u`` close to ``u0``).
    laplacian : {"cotan", "uniform"}
        Which operator.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend; ``"auto"`` takes ``"cvxopt"``, which reports a
        failed factorisation of the (often ill-conditioned) bilaplacian without
        printing, before the mixed form takes over.

    Attributes
    ----------
    W, A : scipy.sparse.csr_array
        Operators used.
    weight : float
        The fidelity weight.
    solver : SPDSolver
        Factorisation of ``W A^{-1} W + w A``.

    Raises
    ------
    ParameterError
        If ``weight <= 0`` or an option is unknown.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    fairing : One-off version.
    constrained_fairing : Hard constraints instead of the fidelity term.

    Notes
    -----
    The thesis (Sec. 4.1.2, eqs. 4.7-4.9) writes the normal equations as
    ``L^T M L u + w M (u - u0) = 0``; with ``L = A^{-1} W`` and ``M = A``
    this is the system above. The mode of eigenvalue :math:`\lambda` is
    multiplied by :math:`w / (w + \lambda^2)`.

    Squaring ``W`` squares its condition number: on a mesh with collapsed
    (zero-area) triangles the matrix is definite but numerically singular and
    its Cholesky factorisation fails. The solver then factorises the
    equivalent mixed system ``[[w A, W], [W, -A]] [u; v] = [w A u0; 0]``
    (with ``v = A^{-1} W u``) by sparse LU instead, which gives finite results.

    Examples
    --------
    On a unit sphere the coordinates are eigenfunctions with
    :math:`\lambda \approx 2`, so fairing scales the sphere by about
    ``w / (w + 4)``:

    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    >>> U = FairingSolver(V, F, weight=100.0).solve(V)
    >>> round(float(np.linalg.norm(U, axis=1).mean()), 3), round(100 / 104, 3)
    (0.962, 0.962)
    """

    @mesh_function
    def __init__(
        self,
        V: ArrayLike,
        F: ArrayLike,
        *,
        weight: float,
        laplacian: LaplacianKind = "cotan",
        backend: Backend = "auto",
    ) -> None:
        as_option(laplacian, LAPLACIANS, "laplacian")
        self._w = as_positive(weight, "weight")
        Vv, Ff = as_mesh(V, F)
        W, a = laplacian_operators(Vv, Ff, laplacian=laplacian)
        self._W, self._a, self._A = W, a, sp.diags_array(a, format="csr")
        self._solver: SPDSolver | _MixedFairing
        try:
            # few_solves: "auto" takes cvxopt, whose CHOLMOD reports a failed factorisation
            # (common here: W A^-1 W squares the condition number) by an exception only,
            # where cholespy's also prints a warning; a fairing serves a few solves anyway
            self._solver = SPDSolver(
                sp.csr_array(_bilaplacian(W, a) + self._w * self._A), backend=backend,
                few_solves=True,
            )
        except ParameterError:  # e.g. an unknown backend
            raise
        except DDGError:
            # degenerate triangles (huge cotans, tiny masses) make W A^-1 W + w A
            # numerically singular although it is definite; the mixed form is not
            self._solver = _MixedFairing(W, a, self._w)
        self._n = Vv.shape[0]
        self._F = Ff

    W = property(lambda self: self._W, doc="Stiffness matrix used.")
    A = property(lambda self: self._A, doc="Lumped mass matrix used.")
    weight = property(lambda self: self._w, doc="Fidelity weight.")
    solver = property(
        lambda self: self._solver,
        doc="SPDSolver of the fairing matrix "
        "(an internal LU of the mixed form on meshes with degenerate triangles).",
    )

    def solve(self, U0: ArrayLike) -> FloatArray:
        """Faired field for the data ``U0``.

        Parameters
        ----------
        U0 : (n,) or (n, c) array_like of float
            The data (positions or any per-vertex field).

        Returns
        -------
        U : (n,) or (n, c) numpy.ndarray of float64

        Raises
        ------
        ParameterError
            If ``U0`` has the wrong length.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
        >>> FairingSolver(V, F, weight=1.0).solve(np.ones(len(V))).round(12).max()
        np.float64(1.0)
        """
        unused = _unused_rows(self._F, self._n)
        u0, kept = _park(_as_field(U0, self._n, "U0", unused), unused)
        a = self._a if u0.ndim == 1 else self._a[:, None]
        return _unpark(self._solver.solve(self._w * a * u0), unused, kept)


@mesh_function
def fairing(
    V: ArrayLike,
    F: ArrayLike,
    *,
    weight: float,
    laplacian: LaplacianKind = "cotan",
) -> FloatArray:
    r"""Vertex positions minimising ``||L V||_A^2 + w ||V - V0||_A^2`` (one-off).

    Solves :math:`(W A^{-1} W + w A)\, U = w A\, V` once (see
    :class:`FairingSolver`).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions (the data ``V0``).
    F : (m, 3) array_like of int
        Triangles.
    weight : float
        Fidelity weight ``w > 0``.
    laplacian : {"cotan", "uniform"}
        Which operator.

    Returns
    -------
    U : (n, 3) numpy.ndarray of float64
        The faired positions.
        Rows of vertices no face uses equal the input (see the module notes).

    Raises
    ------
    ParameterError
        If ``weight <= 0`` or an option is unknown.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    FairingSolver, constrained_fairing

    Notes
    -----
    Thesis: Sec. 4.1.2, eqs. 4.6-4.9 (SCOPE A6).

    Backend: one solve, so the factorisation is cvxopt's CHOLMOD, the fastest
    to factorise (:func:`~ddgkit.solvers.choose_backend`).

    Examples
    --------
    A flat grid is left exactly where it is (``L V`` vanishes inside):

    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(5, 5)
    >>> bool(np.abs(fairing(V, F, weight=1.0)[:, 2]).max() == 0)
    True
    """
    backend = choose_backend("auto", few_solves=True)  # one solve: the faster factorisation wins
    solver = FairingSolver(V, F, weight=weight, laplacian=laplacian, backend=backend)
    return solver.solve(as_mesh(V, F)[0])


@mesh_function
def constrained_fairing(
    V: ArrayLike,
    F: ArrayLike,
    *,
    region: ArrayLike | None = None,
    fixed: ArrayLike | None = None,
    laplacian: LaplacianKind = "cotan",
) -> FloatArray:
    r"""Vertex positions minimising the bi-Laplacian energy with vertices held fixed.

    Minimises the thin-plate energy

    .. math:: E(U) = \|L U\|_A^2 = U^T W A^{-1} W U

    over the free vertices with the others held at their positions, i.e.
    solves :math:`(W A^{-1} W)_{ff}\, U_f = -(W A^{-1} W)_{fc}\, V_c`. The
    result is a discrete biharmonic patch that joins the fixed part with
    continuous position and (because two rings are held) tangent plane.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    region : (n,) array_like of bool, optional
        Vertices to re-fair; all others are fixed.
    fixed : int or (c,) array_like of int, optional
        Alternatively, the indices of the fixed vertices. Give exactly one
        of ``region`` and ``fixed``.
    laplacian : {"cotan", "uniform"}
        Which operator (of the input mesh).

    Returns
    -------
    U : (n, 3) numpy.ndarray of float64
        Positions; ``U[fixed] == V[fixed]`` exactly.
        Rows of vertices no face uses equal the input (see the module notes).

    Raises
    ------
    ParameterError
        If neither or both of ``region`` and ``fixed`` are given, if
        ``region`` is not a boolean mask of length ``n``, if ``fixed`` holds
        an index out of range, or if every vertex is fixed.
    DDGError
        If some connected component has no fixed vertex (the energy then
        has a null space).
    MeshError
        If the mesh is malformed.

    See Also
    --------
    fairing, DirichletSPDSolver

    Notes
    -----
    A plane is reproduced exactly when the free vertices stay at least two
    rings away from the mesh boundary (linear precision of ``W``). Vertices
    used by no face have no energy and are always held fixed. One solve, so
    the factorisation is cvxopt's CHOLMOD
    (:func:`~ddgkit.solvers.choose_backend`).

    References
    ----------
    .. [1] M. Botsch, L. Kobbelt. An intuitive framework for real-time
           freeform modeling. SIGGRAPH 2004.

    Examples
    --------
    A bump in the middle of a flat grid is faired away:

    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(9, 9)
    >>> region = np.hypot(V[:, 0] - 0.5, V[:, 1] - 0.5) < 0.25
    >>> V[region, 2] = 0.1
    >>> U = constrained_fairing(V, F, region=region)
    >>> float(np.abs(U[:, 2]).max().round(12))
    0.0
    """
    as_option(laplacian, LAPLACIANS, "laplacian")
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    if (region is None) == (fixed is None):
        raise ParameterError("give exactly one of `region` and `fixed`", parameter="region")
    if region is not None:
        r = np.asarray(region)
        if r.shape != (n,) or r.dtype != np.bool_:
            raise ParameterError(
                f"`region` must be a boolean mask of shape ({n},)", parameter="region"
            )
        idx = np.flatnonzero(~r)
        if idx.size == 0:
            raise ParameterError(
                "`region` covers every vertex; nothing is held fixed", parameter="region"
            )
    else:
        assert fixed is not None
        idx = as_indices(fixed, n, name="fixed")
    # vertices used by no face have no energy: they stay where they are
    used = np.zeros(n, dtype=bool)
    used[Ff.ravel()] = True
    unused = np.flatnonzero(~used)
    idx = np.union1d(idx, unused)
    Vv, kept = _park(Vv, unused)
    W, a = laplacian_operators(Vv, Ff, laplacian=laplacian)
    solver = DirichletSPDSolver(
        _bilaplacian(W, a), idx, backend=choose_backend("auto", few_solves=True)
    )
    return _unpark(solver.solve(np.zeros((n, 3)), Vv[solver.fixed]), unused, kept)
