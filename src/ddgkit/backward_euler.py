r"""The implicit (backward-Euler) step of a Laplacian flow, ``(A + dt W) u_{k+1} = A u_k``.

One class, :class:`BackwardEulerStepper`, serves heat diffusion
(:class:`~ddgkit.HeatSolver`), implicit smoothing
(:class:`~ddgkit.ImplicitSmoothingSolver`) and mean-curvature flow
(:func:`~ddgkit.mean_curvature_flow`, one stepper per step). It factorises
``A + dt W`` once (an :class:`~ddgkit.solvers.SPDSolver`, O(fill) memory and
the cost of one sparse Cholesky factorisation) and then each step costs one
O(n) product ``A u`` and one pair of triangular solves, O(fill) per column.

The step damps the eigenmode of ``W phi = lambda A phi`` by
:math:`1 / (1 + dt\,\lambda)`: it is unconditionally stable and first order
in ``dt``. Erratum: thesis eq. 4.4 writes ``A - dt W``; with ``W`` positive
semi-definite (ddgkit's sign) the backward-Euler matrix is ``A + dt W``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp

from ._mesh import Mesh, mesh_input
from ._typing import ArrayLike, FloatArray, IndexArray
from ._validate import as_count, as_mesh, as_option, as_positive, as_vertex_values
from .errors import DDGError, ParameterError
from .operators.lumped import LAPLACIANS, LaplacianKind, laplacian_operators
from .solvers import Backend, SPDSolver, abs_row_sums, add_diagonal

__all__ = ["BackwardEulerStepper"]

def _as_operators(W: Any, A: Any) -> tuple[sp.csr_array, FloatArray]:
    """Validated ``(W, a)``: ``W`` square with a non-negative diagonal, ``A`` diagonal positive."""
    Wm = sp.csr_array(W, dtype=np.float64) if sp.issparse(W) else sp.csr_array(np.asarray(W, float))
    n = Wm.shape[0]
    if Wm.shape != (n, n):
        raise ParameterError(f"`W` must be ({n}, {n}), got {Wm.shape}", parameter="W")
    if not sp.issparse(A) and np.ndim(A) == 1:  # the diagonal itself
        a = np.asarray(A, dtype=np.float64)
        if a.shape != (n,):
            raise ParameterError(f"`A` must be ({n}, {n}) or ({n},), got {a.shape}", parameter="A")
    else:
        Am = sp.csr_array(A, dtype=np.float64) if sp.issparse(A) else sp.csr_array(
            np.asarray(A, float)
        )
        if Am.shape != (n, n):
            raise ParameterError(f"`A` must be ({n}, {n}), got {Am.shape}", parameter="A")
        a = Am.diagonal()
        if abs(Am - sp.diags_array(a, format="csr")).max() if Am.nnz else 0.0:
            raise ParameterError("`A` must be a lumped (diagonal) mass matrix", parameter="A")
    wd = Wm.diagonal()
    if (wd < 0).any():
        r = int(np.flatnonzero(wd < 0)[0])
        raise ParameterError(
            f"`W` has a negative diagonal entry (row {r}): ddgkit's stiffness matrix is "
            "positive semi-definite; libigl's cotmatrix and PMP's laplace_matrix are -W",
            parameter="W",
            index=r,
        )
    if not (np.isfinite(a).all() and (a > 0).all()):
        raise ParameterError("`A` must have a positive finite diagonal", parameter="A")
    return Wm, a


class BackwardEulerStepper:
    r"""The backward-Euler step ``(A + dt W) u_{k+1} = A u_k`` with ``A + dt W`` factorised once.

    Parameters
    ----------
    W : (n, n) sparse matrix or array_like of float
        Stiffness matrix, symmetric positive semi-definite (ddgkit's sign:
        pass ``-L`` for libigl's ``cotmatrix`` ``L``).
    A : (n, n) diagonal sparse matrix, or (n,) array_like of float
        Lumped mass matrix, or its diagonal; positive.
    dt : float
        Time step ``> 0`` (length squared for the cotan Laplacian).
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend (:class:`~ddgkit.solvers.SPDSolver`).
    ordering : (n,) array_like of int, optional
        Fill-reducing order to reuse, e.g. ``other.solver.ordering`` of a
        stepper of a matrix with the same pattern (a flow whose operators
        change every step).

    Attributes
    ----------
    W, A : scipy.sparse.csr_array
        The operators.
    a : (n,) numpy.ndarray of float64
        The diagonal of ``A``.
    dt : float
        Time step.
    n : int
        Number of unknowns.
    solver : SPDSolver
        The factorisation of ``A + dt W``.

    Raises
    ------
    ParameterError
        If ``dt <= 0``; if ``W`` or ``A`` has the wrong shape, ``W`` a negative
        diagonal (the libigl sign), ``A`` is not diagonal with a positive finite
        diagonal, or ``W`` is not symmetric; on an unknown option; or if ``dt``
        is so large for the operators (``dt * lambda_max(A^{-1} W)`` above
        about 1e12) that ``A + dt W`` is numerically singular (names ``dt``).
    DDGError
        If the factorisation fails otherwise (``W`` indefinite).

    See Also
    --------
    HeatSolver, ImplicitSmoothingSolver, mean_curvature_flow

    Notes
    -----
    Cost: one sparse Cholesky factorisation of ``A + dt W`` in the
    constructor; :meth:`step` is O(n c) for the product plus one solve with
    the factor per column.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    >>> st = BackwardEulerStepper(ddg.cotan_laplacian(V, F), ddg.vertex_areas(V, F), dt=0.1)
    >>> u = st.step(V[:, 2])
    >>> bool(abs(ddg.vertex_areas(V, F) @ (u - V[:, 2])) < 1e-12)   # A u is conserved
    True
    """

    def __init__(
        self,
        W: Any,
        A: Any,
        *,
        dt: float,
        backend: Backend = "auto",
        ordering: ArrayLike | None = None,
    ) -> None:
        self._dt = as_positive(dt, "dt")
        Wm, a = _as_operators(W, A)
        self._W, self._a, self._n = Wm, a, a.size
        self._A = sp.diags_array(a, format="csr")
        K = add_diagonal(Wm, a, scale=self._dt)
        # Gershgorin bound on dt * lambda_max(A^-1 W), O(nnz): beyond 1e12, A + dt W is
        # numerically singular and its factorisation may fail; "auto" then takes cvxopt,
        # whose CHOLMOD reports a failure by an exception only (cholespy's also prints)
        ratio = self._dt * float(np.max(abs_row_sums(Wm) / a)) if a.size else 0.0
        if backend == "auto" and ratio > 1e12:
            backend = "cvxopt"
        try:
            self._solver = SPDSolver(K, backend=backend, ordering=ordering)
        except ParameterError:
            raise
        except DDGError:
            if not ratio > 1e12:
                raise
            raise ParameterError(
                f"`dt` = {self._dt:g} is far too large for this mesh: dt * lambda_max(A^-1 W) "
                f"is about {ratio:.2g}, so A + dt W is numerically singular; dt scales with "
                f"the squared edge length (use dt below about {1e10 * (self._dt / ratio):.2g})",
                parameter="dt",
            ) from None

    W = property(lambda self: self._W, doc="Stiffness matrix.")
    A = property(lambda self: self._A, doc="Lumped (diagonal) mass matrix.")
    a = property(lambda self: self._a, doc="Diagonal of the mass matrix.")
    dt = property(lambda self: self._dt, doc="Time step.")
    n = property(lambda self: self._n, doc="Number of unknowns.")
    solver = property(lambda self: self._solver, doc="SPDSolver of ``A + dt W``.")

    def __repr__(self) -> str:
        return f"BackwardEulerStepper(n={self._n}, dt={self._dt:g})"

    def step(self, u: ArrayLike, steps: int = 1, *, name: str = "u") -> FloatArray:
        """Field after ``steps`` backward-Euler steps from ``u``.

        Parameters
        ----------
        u : (n,) or (n, c) array_like of float
            The field (pointwise values at the vertices).
        steps : int
            Number of steps, ``>= 1``.
        name : str
            The field's name in error messages.

        Returns
        -------
        u : (n,) or (n, c) numpy.ndarray of float64
            A new array.

        Raises
        ------
        ParameterError
            If ``u`` has the wrong length or a non-finite value (names the
            vertex), or is so large that ``A u`` overflows.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
        >>> W, a = ddg.laplacian_operators(V, F)
        >>> BackwardEulerStepper(W, a, dt=0.1).step(np.ones(len(V)), 3).round(12).max()
        np.float64(1.0)
        """
        steps = as_count(steps, "steps", minimum=1)
        x = np.asarray(u, dtype=np.float64) if isinstance(u, np.ndarray) else as_vertex_values(
            u, self._n, name=name
        )
        if x.ndim not in (1, 2) or x.shape[0] != self._n:
            as_vertex_values(x, self._n, name=name)  # raises on the shape
        for _ in range(steps):
            x = self._step(x, name)
        return x

    def _step(self, x: FloatArray, name: str) -> FloatArray:
        a = self._a if x.ndim == 1 else self._a[:, None]
        with np.errstate(over="ignore", invalid="ignore"):
            b = a * x
            # A u is finite where its sum is (one read); a sum that overflows is
            # looked at entry by entry
            finite = bool(np.isfinite(b.sum())) or bool(np.isfinite(b).all())
        if not finite:
            as_vertex_values(x, self._n, name=name)  # names a non-finite entry of u
            raise ParameterError(f"`{name}` is too large: A {name} overflows", parameter=name)
        return self._solver.solve(b, check_finite=False)



def mesh_operators(
    V: ArrayLike | Mesh, F: ArrayLike | None, laplacian: LaplacianKind, W: Any, A: Any
) -> tuple[FloatArray, IndexArray, Any, Any, str]:
    """``(V, F, W, A, kind)`` of a solver built on a mesh.

    ``W`` and ``A`` are the caller's (both or neither) or
    :func:`~ddgkit.laplacian_operators` of the mesh.

    Shared by the heat and smoothing solvers. ``V`` and ``F`` come back validated;
    ``kind`` is ``"given"`` or ``laplacian``; given operators must be ``(n, n)``
    (the rest of their validation is :class:`BackwardEulerStepper`'s).

    Parameters
    ----------
    V : Mesh or (n, 3) array_like of float
        A :class:`~ddgkit.Mesh` (then ``F`` is ``None`` and its cached cotan
        ``W`` and mass are used), or vertex positions.
    F : (m, 3) array_like of int or None
        Triangles.
    laplacian : {"cotan", "uniform"}
        Which operator when ``W`` and ``A`` are not given.
    W, A : (n, n) sparse matrix or None
        Prebuilt stiffness and diagonal mass matrices.

    Returns
    -------
    V, F, W, A, kind : tuple

    Raises
    ------
    ParameterError
        If only one of ``W``, ``A`` is given, or one has the wrong shape.
    MeshError
        If the mesh is malformed.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=0)
    >>> mesh_operators(V, F, "uniform", None, None)[4]
    'uniform'
    """
    as_option(laplacian, LAPLACIANS, "laplacian")
    mesh, V, F = mesh_input(V, F)
    Vv, Ff = as_mesh(V, F)
    if (W is None) != (A is None):
        raise ParameterError(
            "give both `W` and `A` or neither", parameter="W" if W is None else "A"
        )
    if W is None and mesh is not None and laplacian == "cotan":
        d = mesh.mass_matrix.diagonal()  # as laplacian_operators, from the view's cache
        return Vv, Ff, mesh.cotan_laplacian, np.where(d > 0, d, 1.0), laplacian
    if W is None:
        Wm, a = laplacian_operators(Vv, Ff, laplacian=laplacian)
        return Vv, Ff, Wm, a, laplacian
    n = Vv.shape[0]
    for name, M in (("W", W), ("A", A)):
        shape = M.shape if sp.issparse(M) else np.shape(M)
        if tuple(shape) != (n, n):
            raise ParameterError(f"`{name}` must be ({n}, {n}), got {tuple(shape)}", parameter=name)
    return Vv, Ff, W, A, "given"
