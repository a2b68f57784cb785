r"""Surface smoothing by Laplacian flows and energy fairing (SCOPE A2, A6; thesis Sec. 4.1.2).

Every method here moves the vertices ``V`` (or smooths any per-vertex field)
with the stiffness matrix ``W`` and a lumped mass ``A``:

* :func:`explicit_smoothing` -- forward Euler ``u <- u - dt A^{-1} W u``;
* :class:`ImplicitSmoothingSolver` / :func:`implicit_smoothing` -- backward
  Euler ``(A + dt W) u_{k+1} = A u_k`` with one factorisation reused;
* :func:`mean_curvature_flow` -- the same step with the operators rebuilt
  from the current surface every step (Desbrun et al. 1999), or the
  conformalised variant of Kazhdan, Solomon and Ben-Chen 2012 (``W`` frozen,
  only ``A`` rebuilt);
* :class:`FairingSolver` / :func:`fairing` -- the minimiser of
  :math:`\|L u\|_A^2 + w \|u - u_0\|_A^2`;
* :func:`constrained_fairing` -- the bi-Laplacian energy minimised inside a
  region with everything outside it held fixed.

Two Laplacians are offered, ``laplacian="cotan"`` (``W`` from
:func:`~ddgkit.cotan_laplacian`, ``A`` the mixed-Voronoi lumped mass) and
``laplacian="uniform"`` (``W = D - Adj`` the graph Laplacian of the edge
graph, ``A = D`` the vertex degrees, so ``A^{-1} W u`` is ``u`` minus the
mean of its neighbours, the "umbrella" operator). With the cotan Laplacian
``dt`` has units of length squared; with the uniform one it is dimensionless.

Vertices that no face uses are not part of the surface: every function and
solver here returns their rows exactly as given. Only the vertices that faces
use must be finite (as :func:`~ddgkit._validate.as_mesh` checks), so a NaN or
inf in an unused row is the caller's own data and comes back unchanged; it
never reaches a solver or another row.
"""

from __future__ import annotations

import math
import threading
from typing import Literal

import numpy as np
import scipy.sparse as sp

from ._typing import ArrayLike, FloatArray, IndexArray
from ._validate import as_count, as_indices, as_mesh, as_option, as_positive, as_vertex_values
from .errors import DDGError, DegenerateError, MeshError, ParameterError
from .mesh.edges import _edge_topology
from .operators.laplacian import cotan_laplacian
from .operators.mass import mass_matrix
from .operators.uniform import uniform_laplacian
from .solvers import _FEW_SOLVES, Backend, DirichletSPDSolver, SPDSolver, _resolve_backend

__all__ = [
    "LaplacianKind",
    "explicit_smoothing",
    "explicit_time_step_limit",
    "ImplicitSmoothingSolver",
    "implicit_smoothing",
    "mean_curvature_flow",
    "FairingSolver",
    "fairing",
    "constrained_fairing",
    "enclosed_volume",
]

LaplacianKind = Literal["cotan", "uniform"]
_LAPLACIANS = ("cotan", "uniform")


# -- shared internal helpers (also used by denoise, spectral, heat) ----------------


def _uniform_operators(F: IndexArray, n: int) -> tuple[sp.csr_array, FloatArray]:
    """Graph Laplacian ``D - Adj`` of the edge graph and the degrees ``D``."""
    W = uniform_laplacian(F, n_vertices=n)
    return W, W.diagonal().astype(np.float64)


def _operators(V: FloatArray, F: IndexArray, laplacian: str) -> tuple[sp.csr_array, FloatArray]:
    """(W, a) for validated input: stiffness matrix and lumped mass diagonal.

    Unreferenced vertices have a zero row in ``W``; they get mass 1 so the
    systems stay definite (their values never change).
    """
    n = V.shape[0]
    if laplacian == "uniform":
        W, a = _uniform_operators(F, n)
    else:
        W = cotan_laplacian(V, F)
        a = mass_matrix(V, F).diagonal()
    a = np.where(a > 0, a, 1.0)
    return W, a


def _diag(a: FloatArray) -> sp.csr_array:
    return sp.diags_array(a, offsets=0, shape=(a.size, a.size), format="csr", dtype=np.float64)


def _volume_frexp(V: FloatArray, F: IndexArray) -> tuple[float, int]:
    """Signed volume as ``(v, e)`` with volume ``v * 2**(3 e)``, free of over/underflow.

    The corners are scaled by an exact power of two to magnitude below one and
    taken relative to the first corner (exact on meshes far from the origin
    whose coordinate differences are representable), so the result depends
    neither on the units nor on the position of the mesh.
    """
    if F.shape[0] == 0:
        return 0.0, 0
    P = V[F]
    amax = float(np.abs(P).max())
    if amax == 0.0:
        return 0.0, 0
    e = int(np.frexp(amax)[1])
    Q = np.ldexp(P, -e)
    Q = Q - Q[0, 0]
    return float(np.einsum("ij,ij->i", Q[:, 0], np.cross(Q[:, 1], Q[:, 2])).sum() / 6.0), e


def _signed_volume(V: FloatArray, F: IndexArray) -> float:
    v, e = _volume_frexp(V, F)
    try:
        return math.ldexp(v, 3 * e)
    except OverflowError:
        return math.copysign(math.inf, v)


def _require_closed(F: IndexArray, n: int, what: str) -> None:
    counts = _edge_topology(F, n).edge_face_count
    if F.shape[0] == 0 or (counts != 2).any():
        e = int(np.flatnonzero(counts != 2)[0]) if F.shape[0] else 0
        raise MeshError(
            f"{what} needs a closed mesh (every edge in two faces); edge {e} is in "
            f"{int(counts[e]) if F.shape[0] else 0} face(s)",
            edge=e,
        )


def _volume_rescale(U: FloatArray, F: IndexArray, a: FloatArray, target: float) -> FloatArray:
    """Scale ``U`` about its mass-weighted centroid to enclose ``target`` volume."""
    vol = _signed_volume(U, F)
    if vol == 0.0 or not math.isfinite(vol * target) or np.sign(vol) != np.sign(target):
        return U
    w = np.where(np.bincount(F.ravel(), minlength=U.shape[0]) > 0, a, 0.0)
    c = (w[:, None] * U).sum(axis=0) / w.sum()
    s = (target / vol) ** (1.0 / 3.0)
    return c + s * (U - c)


def _as_field(U: ArrayLike, n: int, name: str, unused: IndexArray | None = None) -> FloatArray:
    """Validated field; non-finite values are allowed in the rows ``unused`` only."""
    try:
        return as_vertex_values(U, n, name=name)
    except ParameterError as exc:
        v = getattr(exc, "vertex", None)
        if unused is None or v is None or not np.isin(v, unused):
            raise
    u = np.array(U, dtype=np.float64, order="C")  # length and dtype are already checked
    bad = ~(np.isfinite(u) if u.ndim == 1 else np.isfinite(u).all(axis=1))
    bad[unused] = False
    if bad.any():
        v = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"`{name}` at vertex {v} is not finite", parameter=name, vertex=v)
    return u


def _finite_sum(U: FloatArray) -> bool:
    """Cheap sufficient test that every entry is finite: their sum is (NaN and inf propagate).

    A finite array whose sum overflows fails the test; callers then validate
    the slow way.
    """
    with np.errstate(all="ignore"):
        return bool(np.isfinite(U.sum()))


def _unused_rows(F: IndexArray, n: int) -> IndexArray:
    """Vertices no face uses (their rows pass through every smoothing unchanged)."""
    return np.flatnonzero(np.bincount(F.ravel(), minlength=n) == 0)


def _park(U: FloatArray, unused: IndexArray) -> tuple[FloatArray, FloatArray]:
    """``U`` with the unused rows zeroed (solver-safe even if NaN), and their values."""
    kept = U[unused].copy()
    if unused.size:
        U = U.copy()
        U[unused] = 0.0
    return U, kept


def _unpark(U: FloatArray, unused: IndexArray, kept: FloatArray) -> FloatArray:
    if unused.size:
        U[unused] = kept
    return U


def _lambda_max(W: sp.csr_array, a: FloatArray) -> float:
    """Largest eigenvalue of ``A^{-1} W`` (Lanczos on ``A^{-1/2} W A^{-1/2}``)."""
    from scipy.sparse.linalg import ArpackNoConvergence, eigsh

    n = a.size
    g = _gershgorin(W, a) if n else 0.0
    if g <= 0.0:
        return 0.0
    if n <= 3:
        s = 1.0 / np.sqrt(a)
        return float(np.linalg.eigvalsh((s[:, None] * W.toarray()) * s[None, :]).max())
    d = _diag(1.0 / np.sqrt(a))
    S = sp.csr_array(d @ W @ d)
    try:
        lam = eigsh(
            S,
            k=1,
            which="LA",
            tol=1e-4,
            maxiter=max(200, n),
            return_eigenvectors=False,
            v0=np.ones(n) / np.sqrt(n) + np.linspace(0.0, 1e-3, n),
        )
        return float(lam[0])
    except ArpackNoConvergence:  # pragma: no cover - fall back to the safe bound
        return g


def _gershgorin(W: sp.csr_array, a: FloatArray) -> float:
    return float(np.max((abs(W) @ np.ones(a.size)) / a))


def _heat_solver(
    a: FloatArray, W: sp.csr_array, dt: float, *, trusted: bool = False, **kw: object
) -> SPDSolver:
    """SPDSolver of ``A + dt W``; a failure caused by a huge ``dt`` names ``dt``.

    ``trusted``: ``W`` is a symmetric PSD Laplacian ddgkit assembled itself, so
    the symmetry check is skipped, and so is CHOLMOD's residual probe when
    ``(max a + dt |W|_inf) / min a``, a bound on the condition number of
    ``A + dt W``, is below 1e10 (the matrix cannot then be numerically singular;
    ``|W|_inf`` is bounded by the largest entry times the longest row).
    """
    K = sp.csr_array(_diag(a) + dt * W)
    try:
        if trusted:
            wmax = float(np.abs(W.data).max()) * float(np.diff(W.indptr).max()) if W.nnz else 0.0
            probe = not (a.max() + dt * wmax <= 1e10 * a.min()) if a.size else True
            return SPDSolver._trusted(K, probe=probe, **kw)  # type: ignore[arg-type]
        return SPDSolver(K, **kw)  # type: ignore[arg-type]
    except ParameterError:
        raise
    except DDGError:
        ratio = dt * _gershgorin(W, a) if a.size else 0.0
        if not ratio > 1e12:
            raise
        raise ParameterError(
            f"`dt` = {dt:g} is far too large for this mesh: dt * lambda_max(A^-1 W) is about "
            f"{ratio:.2g}, so A + dt W is numerically singular; dt scales with the squared "
            f"edge length (use dt below about {1e10 * dt / ratio:.2g})",
            parameter="dt",
        ) from None


# -- explicit --------------------------------------------------------------------------


def explicit_time_step_limit(
    V: ArrayLike, F: ArrayLike, *, laplacian: LaplacianKind = "cotan"
) -> float:
    r"""Largest stable forward-Euler step ``2 / lambda_max(A^{-1} W)`` (length\ :sup:`2` for cotan).

    Forward Euler multiplies the component of ``u`` along the eigenvector
    of eigenvalue :math:`\lambda` by :math:`1 - dt\,\lambda`, so it is stable
    (no mode grows) exactly when

    .. math:: dt \le \frac{2}{\lambda_{\max}(A^{-1} W)}.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    laplacian : {"cotan", "uniform"}
        Which operator (see the module notes).

    Returns
    -------
    dt_max : float
        The limit, with :math:`\lambda_{\max}` computed by a few Lanczos
        iterations (relative accuracy about 1e-4). For the uniform
        Laplacian it is at least 1. Units: length squared (cotan) or
        dimensionless (uniform).

    Raises
    ------
    MeshError
        If the mesh is malformed.
    DegenerateError
        If ``A^{-1} W`` has no positive eigenvalue (no faces, or every face
        of zero area): the limit would be infinite, which ddgkit never
        returns.
    ParameterError
        On an unknown ``laplacian``.

    See Also
    --------
    explicit_smoothing

    Notes
    -----
    The cheap Gershgorin bound :math:`\lambda_{\max} \le \max_i \sum_j
    |W_{ij}| / A_i` is at most twice the true value on a Delaunay mesh;
    ddgkit uses the Lanczos value so that steps between the two limits are
    not refused.

    Examples
    --------
    On a unit icosphere with 2 subdivisions ``lambda_max`` is about 73.8:

    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    >>> round(explicit_time_step_limit(V, F), 4)
    0.0271
    """
    as_option(laplacian, _LAPLACIANS, "laplacian")
    Vv, Ff = as_mesh(V, F)
    W, a = _operators(Vv, Ff, laplacian)
    lam = _lambda_max(W, a)
    if not lam > 0.0:
        if Ff.shape[0] == 0:
            raise DegenerateError(
                "the mesh has no faces: the Laplacian is zero and every "
                "time step is stable, so there is no finite limit"
            )
        raise DegenerateError(
            f"every face of the mesh has zero area (face 0 included): the {laplacian} "
            "Laplacian is zero and there is no finite time-step limit",
            face=0,
        )
    return 2.0 / lam


def explicit_smoothing(
    V: ArrayLike,
    F: ArrayLike,
    *,
    dt: float,
    steps: int = 1,
    laplacian: LaplacianKind = "cotan",
    rebuild: bool = False,
    preserve_volume: bool = False,
    allow_unstable: bool = False,
) -> FloatArray:
    r"""Vertex positions after ``steps`` forward-Euler steps of Laplacian flow.

    .. math:: V^{k+1} = V^k - dt\, A^{-1} W\, V^k,

    the explicit discretisation of :math:`\partial_t x = \Delta x = -2 H N`
    (thesis eq. 4.3; in ddgkit's PSD convention :math:`\Delta = -A^{-1} W`).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    dt : float
        Time step, ``> 0``; length squared for the cotan Laplacian.
    steps : int
        Number of steps, ``>= 1``.
    laplacian : {"cotan", "uniform"}
        Which operator.
    rebuild : bool
        Rebuild ``W`` and ``A`` from the current positions every step
        (explicit mean-curvature flow) instead of using those of ``V``.
    preserve_volume : bool
        After every step rescale about the centroid to the initial enclosed
        volume (closed meshes only).
    allow_unstable : bool
        Skip the stability check below.

    Returns
    -------
    U : (n, 3) numpy.ndarray of float64
        The smoothed positions (a new array; ``V`` is not modified).
        Rows of vertices no face uses equal the input (see the module notes).

    Raises
    ------
    ParameterError
        If ``dt <= 0``, ``steps < 1``, on an unknown ``laplacian``, or if
        ``dt`` exceeds the stability limit ``2 / lambda_max(A^{-1} W)`` of
        the initial mesh and ``allow_unstable`` is false.
    MeshError
        If the mesh is malformed, or ``preserve_volume`` is set on an open
        mesh (names a boundary edge).

    See Also
    --------
    explicit_time_step_limit, implicit_smoothing

    Notes
    -----
    Stability: the check uses the operator of the initial mesh; with
    ``rebuild=True`` the limit can shrink as the surface shrinks, so later
    steps are not checked. Forward Euler needs many small steps; the
    implicit solver is unconditionally stable and usually cheaper.

    Sign: thesis eq. 4.3 reads ``u_t = (I + dt A^{-1} W) u_0`` with its
    ``W`` built from ``(u_j - u_i)``, i.e. ``-W`` in ddgkit's positive
    semi-definite convention; it is the same step. (The same sign mix-up
    makes eq. 4.4 read ``A - dt W``; see :class:`ImplicitSmoothingSolver`.)

    Thesis: Sec. 4.1.2, eq. 4.3.

    References
    ----------
    .. [1] M. Desbrun, M. Meyer, P. Schroeder, A. H. Barr. Implicit fairing of
           irregular meshes using diffusion and curvature flow. SIGGRAPH 1999.

    Examples
    --------
    A noisy flat grid becomes flatter:

    >>> import numpy as np, ddgkit as ddg
    >>> V, F = ddg.grid(8, 8)
    >>> V[:, 2] = np.random.default_rng(0).normal(scale=0.01, size=len(V))
    >>> U = explicit_smoothing(V, F, dt=0.2, steps=5, laplacian="uniform")
    >>> bool(U[:, 2].std() < V[:, 2].std())
    True
    """
    as_option(laplacian, _LAPLACIANS, "laplacian")
    dt = as_positive(dt, "dt")
    steps = as_count(steps, "steps", minimum=1)
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    unused = _unused_rows(Ff, n)
    Vv, kept = _park(Vv, unused)
    W, a = _operators(Vv, Ff, laplacian)
    if not allow_unstable:
        g = _gershgorin(W, a) if a.size else 0.0
        if g > 0 and dt > 2.0 / g:  # only then is the Lanczos estimate needed
            limit = 2.0 / _lambda_max(W, a)
            if dt > limit:
                raise ParameterError(
                    f"`dt` = {dt:g} exceeds the forward-Euler stability limit {limit:.4g} "
                    "(2 / lambda_max of A^-1 W); use a smaller dt, implicit_smoothing, or "
                    "allow_unstable=True",
                    parameter="dt",
                )
    if preserve_volume:
        _require_closed(Ff, n, "preserve_volume")
        vol0 = _signed_volume(Vv, Ff)
    U = Vv.copy()
    for k in range(steps):
        if rebuild and k > 0:
            W, a = _operators(U, Ff, laplacian)
        U = U - dt * (W @ U) / a[:, None]
        if preserve_volume:
            U = _volume_rescale(U, Ff, a, vol0)
    return _unpark(U, unused, kept)


# -- implicit --------------------------------------------------------------------------


class ImplicitSmoothingSolver:
    r"""Backward-Euler Laplacian smoothing with ``A + dt W`` factorised once.

    Each step solves

    .. math:: (A + dt\, W)\, u^{k+1} = A\, u^k

    for any per-vertex field ``u`` (positions ``(n, 3)``, or scalars), with
    ``W`` and ``A`` those of the mesh given to the constructor (the linear
    "implicit fairing" of Desbrun et al. 1999). The step is unconditionally
    stable; it damps the eigenmode of eigenvalue :math:`\lambda` by
    :math:`1 / (1 + dt\,\lambda)`.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions defining the operators.
    F : (m, 3) array_like of int
        Triangles.
    dt : float
        Time step ``> 0`` (length squared for the cotan Laplacian).
    laplacian : {"cotan", "uniform"}
        Which operator (ignored when ``W`` and ``A`` are given).
    W, A : (n, n) sparse matrix, optional
        Prebuilt stiffness (positive semi-definite: pass ``-L`` for libigl's
        ``cotmatrix`` ``L``) and *diagonal* mass matrices to use instead.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend (:class:`~ddgkit.solvers.SPDSolver`). ``"auto"``
        takes ``"cholmod"`` (the CHOLMOD cholespy bundles) when it imports: a
        solver object is built to be reused, and its solves are the fastest,
        while its factorisation (a nested-dissection ordering) is the
        slowest. With it, a step forms ``A u`` while copying ``u`` into
        CHOLMOD's column layout. ``"cvxopt"`` factorises 2-3x faster and
        solves three columns about 1.1-1.4x slower (measured on nefertiti,
        49,971 vertices: 129 ms against 306 ms, one step 6.3 ms against
        5.4 ms, medians of one benchmark run): the better choice for fewer
        than about 100 steps, which is what :func:`implicit_smoothing` takes.

    Attributes
    ----------
    V, F : numpy.ndarray
        Read-only copies of the mesh.
    W, A : scipy.sparse.csr_array
        The operators used.
    dt : float
        The time step.
    laplacian : str
        ``"cotan"``, ``"uniform"`` or ``"given"``.
    solver : SPDSolver
        The factorisation of ``A + dt W``.

    Raises
    ------
    ParameterError
        If ``dt <= 0``, on an unknown option, or if ``W``/``A`` have the
        wrong shape, ``W`` has a negative diagonal (the libigl sign), or
        ``A`` is not diagonal and positive, or if ``dt`` is so large for the
        mesh (``dt * lambda_max(A^{-1} W)`` above about 1e12, e.g. a unit
        ``dt`` on a mesh 1e-10 across) that ``A + dt W`` is numerically
        singular.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    implicit_smoothing : One-off version.
    mean_curvature_flow : With the operators rebuilt every step.
    HeatSolver : The same step for heat diffusion, with time series.

    Notes
    -----
    Erratum: thesis eq. 4.4 writes ``(A - dt W) u = A u0``; with ``W``
    positive semi-definite the backward-Euler step is ``(A + dt W) u = A u0``
    (which the thesis itself uses later, Sec. 4.2). ddgkit implements the
    latter.

    Cost (nefertiti, 49,971 vertices, two busy cores): the constructor takes
    0.35-0.40 s, nine tenths of it CHOLMOD's factorisation; a 3-column step
    5-7 ms, essentially one CHOLMOD solve. The step keeps one ``(n, c)``
    right-hand-side buffer between calls (a fresh temporary costs page
    faults worth about 10 % of the solve).

    Thesis: Sec. 4.1.2, eq. 4.4 (corrected).

    References
    ----------
    .. [1] M. Desbrun, M. Meyer, P. Schroeder, A. H. Barr. Implicit fairing of
           irregular meshes using diffusion and curvature flow. SIGGRAPH 1999.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    >>> smoother = ImplicitSmoothingSolver(V, F, dt=1e-2)
    >>> U = smoother.step(V, steps=3)
    >>> bool(np.linalg.norm(U, axis=1).max() < 1.0)   # the sphere shrinks
    True
    """

    def __init__(
        self,
        V: ArrayLike,
        F: ArrayLike,
        *,
        dt: float,
        laplacian: LaplacianKind = "cotan",
        W: sp.sparray | None = None,
        A: sp.sparray | None = None,
        backend: Backend = "auto",
    ) -> None:
        as_option(laplacian, _LAPLACIANS, "laplacian")
        self._dt = as_positive(dt, "dt")
        Vv, Ff, Wm, a, self._laplacian = _step_operators(V, F, laplacian, W, A)
        n = Vv.shape[0]
        self._a = a
        self._W = Wm
        self._A = _diag(a)
        self._solver = _heat_solver(a, Wm, self._dt, trusted=W is None, backend=backend)
        self._unused = _unused_rows(Ff, n)
        # right-hand side buffer reused by step(): a fresh (n, c) temporary per step
        # costs page faults comparable to 10 % of the solve at 50k vertices
        self._rhs: FloatArray | None = None
        self._rhs_lock = threading.Lock()
        # the mass repeated per column of the last (n, c) field: A u as one flat product
        # (the broadcast a[:, None] * u runs about 5x slower on three columns)
        self._a_rep: FloatArray | None = None
        # keep read-only copies: freezing arrays shared with the caller would change
        # the caller's arrays (and the compiled kernels' signatures on their next call)
        if np.may_share_memory(Vv, V):
            Vv = Vv.copy()
        if np.may_share_memory(Ff, F):
            Ff = Ff.copy()
        Vv.flags.writeable = False
        Ff.flags.writeable = False
        self._V, self._F = Vv, Ff

    V = property(lambda self: self._V, doc="Vertex positions the operators came from (read-only).")
    F = property(lambda self: self._F, doc="Triangles (read-only).")
    W = property(lambda self: self._W, doc="Stiffness matrix used.")
    A = property(lambda self: self._A, doc="Lumped (diagonal) mass matrix used.")
    dt = property(lambda self: self._dt, doc="Time step.")
    laplacian = property(lambda self: self._laplacian, doc="Which operator.")
    solver = property(lambda self: self._solver, doc="The SPDSolver of ``A + dt W``.")

    def __repr__(self) -> str:
        return (
            f"ImplicitSmoothingSolver(n={self._V.shape[0]}, dt={self._dt:g}, "
            f"laplacian={self._laplacian!r})"
        )

    def step(self, U: ArrayLike, steps: int = 1, *, preserve_volume: bool = False) -> FloatArray:
        """Field after ``steps`` backward-Euler steps.

        Parameters
        ----------
        U : (n,) or (n, c) array_like of float
            The field to smooth (often the positions ``V``).
        steps : int
            Number of steps, ``>= 1``.
        preserve_volume : bool
            Treat ``U`` as positions ``(n, 3)`` and rescale about the centroid
            to the volume ``U`` enclosed before the first step (closed mesh).

        Returns
        -------
        U : (n,) or (n, c) numpy.ndarray of float64
            A new array.

        Raises
        ------
        ParameterError
            If ``U`` has the wrong length, ``steps < 1``, or
            ``preserve_volume`` is used with a field that is not ``(n, 3)``.
        MeshError
            If ``preserve_volume`` is set on an open mesh.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
        >>> s = ImplicitSmoothingSolver(V, F, dt=0.1)
        >>> U = s.step(V, steps=2, preserve_volume=True)
        >>> bool(abs(enclosed_volume(U, F) - enclosed_volume(V, F)) < 1e-12)
        True
        """
        steps = as_count(steps, "steps", minimum=1)
        n = self._V.shape[0]
        unused = self._unused
        fast = (
            unused.size == 0
            and type(U) is np.ndarray
            and U.dtype == np.float64
            and U.ndim in (1, 2)
            and U.shape[0] == n
        )
        if fast and not preserve_volume and self._solver._fused_scaling:
            # fast path: U is only read; the first solve forms A U and tests that
            # it is finite in one pass (no separate validation pass)
            u = self._solver._solve_scaled(self._a, U)
            if u is None:
                _as_field(U, n, "U", unused)  # raises, naming the first bad row
                raise ParameterError("`U` is too large: A U overflows", parameter="U")
            for _ in range(steps - 1):
                u = self._backward_euler(u)
            return u
        if fast and _finite_sum(U):
            # fast path: U is only read (every step writes a new array), so it
            # needs no validated copy
            u, kept = U, U[:0]
        else:
            u, kept = _park(_as_field(U, n, "U", unused), unused)
        if preserve_volume:
            if u.shape != (n, 3):
                raise ParameterError(
                    "`preserve_volume` needs positions of shape (n, 3)", parameter="preserve_volume"
                )
            _require_closed(self._F, n, "preserve_volume")
            vol0 = _signed_volume(u, self._F)
        for _ in range(steps):
            u = self._backward_euler(u)
            if preserve_volume:
                u = _volume_rescale(u, self._F, self._a, vol0)
        return _unpark(u, unused, kept)

    def _backward_euler(self, u: FloatArray) -> FloatArray:
        """One step ``(A + dt W)^{-1} A u`` for validated ``u``; a new array."""
        if self._solver._fused_scaling:  # A u formed inside the solve
            x = self._solver._solve_scaled(self._a, u)
            if x is None:
                raise DDGError("a backward-Euler step overflowed: A u is not finite")
            return x
        a = self._a if u.ndim == 1 else self._a[:, None]
        if not self._rhs_lock.acquire(blocking=False):  # another thread holds the buffer
            return self._solver._solve(a * u)
        try:
            b = self._rhs
            if b is None or b.shape != u.shape:
                b = self._rhs = np.empty(u.shape)
            if u.ndim == 2 and u.flags.c_contiguous:
                ar = self._a_rep
                if ar is None or ar.size != u.size:
                    ar = self._a_rep = np.repeat(self._a, u.shape[1])
                np.multiply(ar, u.reshape(-1), out=b.reshape(-1))
            else:
                np.multiply(a, u, out=b)
            return self._solver._solve(b)  # the solvers return a new array
        finally:
            self._rhs_lock.release()


def _step_operators(
    V: ArrayLike, F: ArrayLike, laplacian: str, W: object, A: object
) -> tuple[FloatArray, IndexArray, sp.csr_array, FloatArray, str]:
    """``(V, F, W, a, kind)`` of a backward-Euler solver: the caller's ``W`` and
    ``A`` (both or neither, checked) or the ``laplacian`` operators of the mesh;
    ``kind`` is ``"given"`` or ``laplacian``. Shared by the smoothing and heat solvers."""
    Vv, Ff = as_mesh(V, F)
    if (W is None) != (A is None):
        raise ParameterError(
            "give both `W` and `A` or neither", parameter="W" if W is None else "A"
        )
    if W is not None:
        Wm, a = _given_operators(W, A, Vv.shape[0])
        return Vv, Ff, Wm, a, "given"
    Wm, a = _operators(Vv, Ff, laplacian)
    return Vv, Ff, Wm, a, laplacian


def _given_operators(W: object, A: object, n: int) -> tuple[sp.csr_array, FloatArray]:
    Wm = sp.csr_array(W, dtype=np.float64) if sp.issparse(W) else sp.csr_array(np.asarray(W, float))
    Am = sp.csr_array(A, dtype=np.float64) if sp.issparse(A) else sp.csr_array(np.asarray(A, float))
    if Wm.shape != (n, n):
        raise ParameterError(f"`W` must be ({n}, {n}), got {Wm.shape}", parameter="W")
    if Am.shape != (n, n):
        raise ParameterError(f"`A` must be ({n}, {n}), got {Am.shape}", parameter="A")
    wd = Wm.diagonal()
    if (wd < 0).any():
        r = int(np.flatnonzero(wd < 0)[0])
        raise ParameterError(
            f"`W` has a negative diagonal entry (row {r}): ddgkit's stiffness matrix is "
            "positive semi-definite; libigl's cotmatrix and PMP's laplace_matrix are -W",
            parameter="W",
            index=r,
        )
    a = Am.diagonal()
    if abs(Am - _diag(a)).max() if Am.nnz else 0.0:
        raise ParameterError("`A` must be a lumped (diagonal) mass matrix", parameter="A")
    if not (np.isfinite(a).all() and (a > 0).all()):
        raise ParameterError("`A` must have a positive finite diagonal", parameter="A")
    return Wm, a


def implicit_smoothing(
    V: ArrayLike,
    F: ArrayLike,
    *,
    dt: float,
    steps: int = 1,
    laplacian: LaplacianKind = "cotan",
    preserve_volume: bool = False,
    rebuild: bool = False,
) -> FloatArray:
    r"""Vertex positions after backward-Euler Laplacian smoothing (one-off).

    .. math:: (A + dt\, W)\, V^{k+1} = A\, V^k,

    with ``W`` and ``A`` of the input mesh, factorised once. See
    :class:`ImplicitSmoothingSolver`, which this builds and discards. With
    ``rebuild=True`` the operators are rebuilt from :math:`V^k` every step
    instead, which is :func:`mean_curvature_flow`.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    dt : float
        Time step ``> 0``.
    steps : int
        Number of steps ``>= 1``.
    laplacian : {"cotan", "uniform"}
        Which operator.
    preserve_volume : bool
        Rescale to the initial enclosed volume after each step (closed mesh).
    rebuild : bool
        Rebuild ``W`` and ``A`` every step (mean-curvature flow; the matrix
        is then factorised ``steps`` times).

    Returns
    -------
    U : (n, 3) numpy.ndarray of float64
        The smoothed positions.
        Rows of vertices no face uses equal the input (see the module notes).

    Raises
    ------
    ParameterError
        If ``dt <= 0``, ``steps < 1`` or an option is unknown, or if ``dt``
        is so large for the mesh that ``A + dt W`` is numerically singular
        (``dt`` scales with the squared edge length).
    MeshError
        If the mesh is malformed (or open with ``preserve_volume``).

    See Also
    --------
    ImplicitSmoothingSolver, mean_curvature_flow, explicit_smoothing

    Notes
    -----
    Erratum: thesis eq. 4.4 has ``A - dt W``; the correct step (``W``
    positive semi-definite) is ``A + dt W``.

    Backend: up to 100 steps the factorisation is CHOLMOD through cvxopt
    (when it imports), which factorises 3-4 times faster and solves about
    1.6 times slower than the solver object's default; from 101 steps the
    solver object's default (:mod:`ddgkit.solvers`). Same result to rounding.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    >>> U = implicit_smoothing(V, F, dt=0.1, steps=2)
    >>> U.shape
    (42, 3)
    """
    if rebuild:
        return mean_curvature_flow(
            V, F, dt=dt, steps=steps, laplacian=laplacian, preserve_volume=preserve_volume
        )
    steps = as_count(steps, "steps", minimum=1)
    # a few solves per factorisation: cvxopt's faster factorisation wins (ddgkit.solvers)
    backend = _resolve_backend("auto", few_solves=steps <= _FEW_SOLVES)
    solver = ImplicitSmoothingSolver(V, F, dt=dt, laplacian=laplacian, backend=backend)
    return solver.step(solver.V, steps=steps, preserve_volume=preserve_volume)


def mean_curvature_flow(
    V: ArrayLike,
    F: ArrayLike,
    *,
    dt: float,
    steps: int = 1,
    laplacian: LaplacianKind = "cotan",
    conformalized: bool = False,
    preserve_volume: bool = False,
    backend: Backend = "auto",
) -> FloatArray:
    r"""Vertex positions after semi-implicit mean-curvature flow.

    Every step solves

    .. math:: (A^k + dt\, W^k)\, V^{k+1} = A^k\, V^k,

    with :math:`W^k, A^k` rebuilt from the current positions :math:`V^k`, a
    discretisation of :math:`\partial_t x = -2 H N` (Desbrun et al. 1999).
    With ``conformalized=True`` the stiffness matrix stays that of the input
    mesh and only the mass is rebuilt (Kazhdan, Solomon and Ben-Chen 2012),

    .. math:: (A^k + dt\, W^0)\, V^{k+1} = A^k\, V^k,

    which avoids the neck pinches and degenerate triangles of the plain
    flow. (Kazhdan et al. also rescale to unit area after every step for
    display; ddgkit does not, so the surface shrinks as in the plain flow,
    unless ``preserve_volume`` is set.)

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    dt : float
        Time step ``> 0`` (length squared for cotan).
    steps : int
        Number of steps ``>= 1``.
    laplacian : {"cotan", "uniform"}
        Which operator. The uniform ``W`` and its degree mass do not depend
        on the positions, so with ``"uniform"`` the flow is exactly
        :func:`implicit_smoothing` (conformalised or not): use cotan for a
        true mean-curvature flow.
    conformalized : bool
        Freeze ``W`` (cMCF).
    preserve_volume : bool
        Rescale to the initial enclosed volume after each step (closed mesh).
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend. ``"auto"`` takes ``"cvxopt"`` when it imports:
        every factorisation serves one solve, where its faster factorisation
        wins (:mod:`ddgkit.solvers`).

    Returns
    -------
    U : (n, 3) numpy.ndarray of float64
        The positions after the flow.
        Rows of vertices no face uses equal the input (see the module notes).

    Raises
    ------
    ParameterError
        If ``dt <= 0``, ``steps < 1`` or an option is unknown, or if ``dt``
        is so large for the mesh that ``A + dt W`` is numerically singular
        (``dt`` scales with the squared edge length).
    MeshError
        If the mesh is malformed (or open with ``preserve_volume``).

    See Also
    --------
    implicit_smoothing : The same step with fixed operators.

    Notes
    -----
    The matrix changes every step, so it is factorised ``steps`` times; its
    sparsity pattern does not, so the fill-reducing order of the first
    factorisation is reused (SuperLU and cvxopt backends). Measured on
    nefertiti (49,971 vertices), 5 steps: 0.49 s with ``"cvxopt"`` against
    1.78 s with ``"cholmod"``. A sphere of radius ``r`` stays a sphere and shrinks by
    :math:`r^2(t) = r_0^2 - 4t`, up to discretisation error.

    References
    ----------
    .. [1] M. Desbrun, M. Meyer, P. Schroeder, A. H. Barr. Implicit fairing of
           irregular meshes using diffusion and curvature flow. SIGGRAPH 1999.
    .. [2] M. Kazhdan, J. Solomon, M. Ben-Chen. Can mean-curvature flow be
           modified to be non-singular? Computer Graphics Forum 31(5), 2012.

    Examples
    --------
    The radius of a unit sphere after time ``t = 0.05`` is close to
    ``sqrt(1 - 4 t) = 0.8944`` (backward Euler lags by ``O(dt)``):

    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    >>> U = mean_curvature_flow(V, F, dt=0.001, steps=50)
    >>> round(float(np.linalg.norm(U, axis=1).mean()), 3)
    0.895
    """
    as_option(laplacian, _LAPLACIANS, "laplacian")
    dt = as_positive(dt, "dt")
    steps = as_count(steps, "steps", minimum=1)
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    unused = _unused_rows(Ff, n)
    Vv, kept = _park(Vv, unused)
    if preserve_volume:
        _require_closed(Ff, n, "preserve_volume")
        vol0 = _signed_volume(Vv, Ff)
    W0, a = _operators(Vv, Ff, laplacian)
    U = Vv.copy()
    backend = _resolve_backend(backend, few_solves=True)  # one solve per factorisation
    ordering = None
    for k in range(steps):
        if k > 0:
            W, a = _operators(U, Ff, laplacian)
            if conformalized:
                W = W0
        else:
            W = W0
        s = _heat_solver(a, W, dt, trusted=True, backend=backend, ordering=ordering)
        if ordering is None:
            ordering = s.ordering  # None only through cholespy's own interface
        U = s._solve(a[:, None] * U)
        if preserve_volume:
            U = _volume_rescale(U, Ff, a, vol0)
    return _unpark(U, unused, kept)


def enclosed_volume(V: ArrayLike, F: ArrayLike) -> float:
    r"""Signed volume enclosed by a closed, consistently oriented mesh.

    .. math:: \mathrm{vol} = \frac16 \sum_{f=(i,j,k)} x_i \cdot (x_j \times x_k),

    positive when the faces are oriented outward (counter-clockwise seen
    from outside).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles of a closed mesh.

    Returns
    -------
    volume : float
        In units of length cubed. The sum is taken in an exactly rescaled
        frame relative to a vertex of the mesh (the first corner of face 0), so
        it neither overflows nor loses digits far from the origin. On an open
        mesh the sum depends on that reference point and is not a volume (no
        check is made here).

    Raises
    ------
    MeshError
        If the mesh is malformed.
    DDGError
        If the volume is too large for float64 (e.g. coordinates near 1e150).

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> F = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    >>> round(enclosed_volume(V, F), 12)
    0.166666666667
    """
    Vv, Ff = as_mesh(V, F)
    v, e = _volume_frexp(Vv, Ff)
    try:
        return math.ldexp(v, 3 * e)
    except OverflowError:
        raise DDGError(
            f"the enclosed volume {v:.6g} x 2^{3 * e} exceeds the float64 range; "
            "rescale the mesh (e.g. divide V by a power of two) first"
        ) from None


# -- fairing ---------------------------------------------------------------------------


def _bilaplacian(W: sp.csr_array, a: FloatArray) -> sp.csr_array:
    B = sp.csr_array(W @ _diag(1.0 / a) @ W)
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

        A = _diag(a)
        K = sp.block_array([[w * A, W], [W, -A]], format="csc", dtype=np.float64)
        self._n = a.size
        try:
            self._lu = splu(K)
        except RuntimeError as exc:  # exactly singular: cannot happen with a > 0
            raise DDGError(f"the fairing system is singular ({exc})") from None

    def _solve(self, b: FloatArray) -> FloatArray:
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
    backend : {"auto", "superlu", "cholmod"}
        Factorisation backend.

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

    def __init__(
        self,
        V: ArrayLike,
        F: ArrayLike,
        *,
        weight: float,
        laplacian: LaplacianKind = "cotan",
        backend: Backend = "auto",
    ) -> None:
        as_option(laplacian, _LAPLACIANS, "laplacian")
        self._w = as_positive(weight, "weight")
        Vv, Ff = as_mesh(V, F)
        W, a = _operators(Vv, Ff, laplacian)
        self._W, self._a, self._A = W, a, _diag(a)
        self._solver: SPDSolver | _MixedFairing
        try:
            self._solver = SPDSolver(
                sp.csr_array(_bilaplacian(W, a) + self._w * self._A), backend=backend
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
        return _unpark(self._solver._solve(self._w * a * u0), unused, kept)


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

    Backend: one solve, so the factorisation is CHOLMOD through cvxopt when it
    imports (the fastest to factorise; :mod:`ddgkit.solvers`).

    Examples
    --------
    A flat grid is left exactly where it is (``L V`` vanishes inside):

    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(5, 5)
    >>> bool(np.abs(fairing(V, F, weight=1.0)[:, 2]).max() == 0)
    True
    """
    # one solve: cvxopt's faster factorisation wins when it imports (ddgkit.solvers)
    backend = _resolve_backend("auto", few_solves=True)
    solver = FairingSolver(V, F, weight=weight, laplacian=laplacian, backend=backend)
    return solver.solve(as_mesh(V, F)[0])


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
    the factorisation is CHOLMOD through cvxopt when it imports
    (:mod:`ddgkit.solvers`).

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
    as_option(laplacian, _LAPLACIANS, "laplacian")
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
    W, a = _operators(Vv, Ff, laplacian)
    solver = DirichletSPDSolver(
        _bilaplacian(W, a), idx, backend=_resolve_backend("auto", few_solves=True)
    )
    return _unpark(solver.solve(np.zeros((n, 3)), Vv[solver.fixed]), unused, kept)
