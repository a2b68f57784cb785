"""Implicit (backward-Euler) Laplacian smoothing, ``(A + dt W) u_{k+1} = A u_k`` (Sec. 4.1.2).

The step is :class:`~ddgkit.backward_euler.BackwardEulerStepper`: one
factorisation of ``A + dt W``, then one O(n) product and one solve per step.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._mesh import Mesh
from .._typing import ArrayLike, FloatArray
from .._validate import as_count, as_flag, as_option, as_positive, mesh_function
from ..backward_euler import BackwardEulerStepper, mesh_operators
from ..errors import ParameterError
from ..operators.lumped import LAPLACIANS, LaplacianKind
from ..solvers import FEW_SOLVES, Backend, choose_backend
from ._common import (
    _as_field,
    _finite_sum,
    _park,
    _require_closed,
    _signed_volume,
    _unpark,
    _unused_rows,
    _volume_rescale,
)
from .flow import mean_curvature_flow

__all__ = ["ImplicitSmoothingSolver", "implicit_smoothing"]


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
    V : Mesh or (n, 3) array_like of float
        A :class:`~ddgkit.Mesh` (then ``F`` is omitted, and its validated
        arrays and cached operators are used), or the vertex positions
        defining the operators.
    F : (m, 3) array_like of int, optional
        Triangles (with positions ``V``).
    dt : float
        Time step ``> 0`` (length squared for the cotan Laplacian).
    laplacian : {"cotan", "uniform"}
        Which operator (ignored when ``W`` and ``A`` are given).
    W, A : (n, n) sparse matrix, optional
        Prebuilt stiffness (positive semi-definite: pass ``-L`` for libigl's
        ``cotmatrix`` ``L``) and *diagonal* mass matrices to use instead.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend (:class:`~ddgkit.solvers.SPDSolver`). ``"auto"``
        is the solver's default, chosen for many solves (a solver object is
        built to be reused); ``"cvxopt"`` factorises faster and solves more
        slowly, the better choice for fewer than about
        :data:`~ddgkit.solvers.FEW_SOLVES` steps, which is what
        :func:`implicit_smoothing` takes.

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
    stepper : BackwardEulerStepper
        The step itself (shared with :class:`HeatSolver`).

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

    Cost: the constructor is one sparse Cholesky factorisation of
    ``A + dt W`` (:class:`~ddgkit.backward_euler.BackwardEulerStepper`); a
    step is an O(n c) product and one solve with the factor per column.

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
        V: ArrayLike | Mesh,
        F: ArrayLike | None = None,
        *,
        dt: float,
        laplacian: LaplacianKind = "cotan",
        W: sp.sparray | None = None,
        A: sp.sparray | None = None,
        backend: Backend = "auto",
    ) -> None:
        as_option(laplacian, LAPLACIANS, "laplacian")
        dt = as_positive(dt, "dt")
        Vv, Ff, Wm, Am, self._laplacian = mesh_operators(V, F, laplacian, W, A)
        self._stepper = BackwardEulerStepper(Wm, Am, dt=dt, backend=backend)
        self._A = self._stepper.A
        self._unused = _unused_rows(Ff, Vv.shape[0])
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
    W = property(lambda self: self._stepper.W, doc="Stiffness matrix used.")
    A = property(lambda self: self._A, doc="Lumped (diagonal) mass matrix used.")
    dt = property(lambda self: self._stepper.dt, doc="Time step.")
    laplacian = property(lambda self: self._laplacian, doc="Which operator.")
    solver = property(lambda self: self._stepper.solver, doc="The SPDSolver of ``A + dt W``.")
    stepper = property(lambda self: self._stepper, doc="The backward-Euler stepper.")

    def __repr__(self) -> str:
        return (
            f"ImplicitSmoothingSolver(n={self._V.shape[0]}, dt={self.dt:g}, "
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
        >>> bool(abs(ddg.enclosed_volume(U, F) - ddg.enclosed_volume(V, F)) < 1e-12)
        True
        """
        steps = as_count(steps, "steps", minimum=1)
        preserve_volume = as_flag(preserve_volume, "preserve_volume")
        n = self._V.shape[0]
        unused = self._unused
        if (
            unused.size == 0
            and type(U) is np.ndarray
            and U.dtype == np.float64
            and U.ndim in (1, 2)
            and U.shape[0] == n
            and _finite_sum(U)
        ):
            # U is only read (every step writes a new array): no validated copy
            u, kept = U, U[:0]
        else:
            u, kept = _park(_as_field(U, n, "U", unused), unused)
        if not preserve_volume:
            return _unpark(self._stepper.step(u, steps, name="U"), unused, kept)
        if u.shape != (n, 3):
            raise ParameterError(
                "`preserve_volume` needs positions of shape (n, 3)", parameter="preserve_volume"
            )
        _require_closed(self._F, n, "preserve_volume")
        vol0 = _signed_volume(u, self._F)
        for _ in range(steps):
            u = _volume_rescale(self._stepper.step(u, name="U"), self._F, self._stepper.a, vol0)
        return _unpark(u, unused, kept)


@mesh_function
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

    Backend: up to :data:`~ddgkit.solvers.FEW_SOLVES` steps the
    factorisation is cvxopt's CHOLMOD (the faster factorisation, slower
    solves); from there on the solver object's default
    (:func:`~ddgkit.solvers.choose_backend`). Same result to rounding.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    >>> U = implicit_smoothing(V, F, dt=0.1, steps=2)
    >>> U.shape
    (42, 3)
    """
    if as_flag(rebuild, "rebuild"):
        return mean_curvature_flow(
            V, F, dt=dt, steps=steps, laplacian=laplacian, preserve_volume=preserve_volume
        )
    steps = as_count(steps, "steps", minimum=1)
    backend = choose_backend("auto", few_solves=steps <= FEW_SOLVES)
    solver = ImplicitSmoothingSolver(V, F, dt=dt, laplacian=laplacian, backend=backend)
    return solver.step(solver.V, steps=steps, preserve_volume=preserve_volume)
