r"""The heat equation on triangle meshes by backward Euler, and initial functions (SCOPE A7).

The heat equation :math:`\partial_t u = \Delta u` with :math:`\Delta = -A^{-1} W`
(thesis Sec. 4.2) is solved two ways:

* :class:`HeatDiffusionSolver` / :func:`heat_diffusion` -- backward Euler,
  :math:`(A + dt\, W)\, u_{k+1} = A\, u_k`, with ``A + dt W`` factorised once
  (:class:`~ddgkit.backward_euler.BackwardEulerStepper`; each step one O(n)
  product and one solve); unconditionally stable, first order in ``dt``;
* :func:`~ddgkit.spectral.spectral_heat` -- the exact solution of the
  semi-discrete equation on the first ``k`` eigenmodes, :math:`u(t) = \sum_j
  e^{-\lambda_j t} \beta_j \phi_j`; it lives with the other heat-kernel
  functions in :mod:`ddgkit.spectral` (importable from here too).

Both conserve the total heat :math:`\mathbf 1^T A u` on closed meshes (and
with the natural Neumann condition on open ones), because ``W 1 = 0``.
Initial functions: :func:`delta_function` (unit total heat at some
vertices), :func:`indicator_function`, :func:`random_function`.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ._mesh import Mesh
from ._typing import ArrayLike, FloatArray
from ._validate import (
    as_count,
    as_indices,
    as_mesh,
    as_option,
    as_positive,
    as_vertex_values,
    mesh_function,
)
from .backward_euler import BackwardEulerStepper, mesh_operators
from .errors import DDGError, ParameterError
from .geometry.areas import vertex_areas
from .operators.lumped import LAPLACIANS, LaplacianKind
from .solvers import FEW_SOLVES, Backend, choose_backend
from .spectral import spectral_heat  # noqa: F401 (its older home)

__all__ = [
    "HeatDiffusionSolver",
    "HeatSolver",
    "heat_diffusion",
    "delta_function",
    "indicator_function",
    "random_function",
]



class HeatDiffusionSolver:
    r"""Backward-Euler heat diffusion with ``A + dt W`` factorised once.

    ``HeatSolver`` is the same class under its older name.

    .. math:: (A + dt\, W)\, u_{k+1} = A\, u_k .

    Parameters
    ----------
    V : Mesh or (n, 3) array_like of float
        A :class:`~ddgkit.Mesh` (then ``F`` is omitted, and its validated
        arrays and cached operators are used), or vertex positions.
    F : (m, 3) array_like of int, optional
        Triangles (with positions ``V``).
    dt : float
        Time step ``> 0`` (units of length squared for cotan).
    laplacian : {"cotan", "uniform"}
        Which operator (ignored when ``W`` and ``A`` are given).
    W, A : (n, n) sparse matrix, optional
        Prebuilt stiffness (positive semi-definite; libigl's ``cotmatrix`` is
        ``-W``) and diagonal mass matrices.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend.

    Attributes
    ----------
    W, A : scipy.sparse.csr_array
        The operators.
    dt : float
        Time step.
    n : int
        Number of vertices.
    solver : SPDSolver
        Factorisation of ``A + dt W``.
    stepper : BackwardEulerStepper
        The step itself (shared with :class:`ImplicitSmoothingSolver`).

    Raises
    ------
    ParameterError
        If ``dt <= 0``, an option is unknown, or ``W``/``A`` are malformed
        (wrong shape, a negative diagonal in ``W``, ``A`` not diagonal).
    MeshError
        If the mesh is malformed.

    See Also
    --------
    heat_diffusion : One-off version.
    spectral_heat : The exact semi-discrete solution on k modes.
    ImplicitSmoothingSolver : The same step applied to positions.

    Notes
    -----
    With a lumped mass and non-negative cotan weights (a Delaunay mesh)
    ``A + dt W`` is an M-matrix, so a step never creates a new maximum or
    minimum (discrete maximum principle); across non-Delaunay edges it can.

    Erratum: thesis eq. 4.4 writes ``A - dt W``; the correct matrix is
    ``A + dt W`` (thesis Sec. 4.2 uses it).

    Thesis: Sec. 4.2.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    >>> heat = HeatDiffusionSolver(V, F, dt=1e-2)
    >>> series = heat.run(delta_function(V, F, 0), steps=5)
    >>> series.shape
    (6, 162)
    >>> A = heat.A.diagonal()
    >>> round(float(A @ series[-1]), 12)                 # total heat is conserved
    1.0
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
        _, _, Wm, Am, _ = mesh_operators(V, F, laplacian, W, A)
        self._stepper = BackwardEulerStepper(Wm, Am, dt=dt, backend=backend)
        self._A = self._stepper.A

    W = property(lambda self: self._stepper.W, doc="Stiffness matrix.")
    A = property(lambda self: self._A, doc="Lumped mass matrix.")
    dt = property(lambda self: self._stepper.dt, doc="Time step.")
    n = property(lambda self: self._stepper.n, doc="Number of vertices.")
    solver = property(lambda self: self._stepper.solver, doc="SPDSolver of ``A + dt W``.")
    stepper = property(lambda self: self._stepper, doc="The backward-Euler stepper.")

    def __repr__(self) -> str:
        return f"HeatDiffusionSolver(n={self.n}, dt={self.dt:g})"

    def step(self, u: ArrayLike, steps: int = 1) -> FloatArray:
        """Heat after ``steps`` backward-Euler steps from ``u``.

        Parameters
        ----------
        u : (n,) or (n, c) array_like of float
            Current temperatures (pointwise).
        steps : int
            Number of steps ``>= 1``.

        Returns
        -------
        u : (n,) or (n, c) numpy.ndarray of float64

        Raises
        ------
        ParameterError
            If ``u`` has the wrong length or ``steps < 1``.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
        >>> HeatDiffusionSolver(V, F, dt=0.1).step(np.ones(len(V))).round(12).max()
        np.float64(1.0)
        """
        steps = as_count(steps, "steps", minimum=1)
        return self._stepper.step(as_vertex_values(u, self.n, name="u"), steps, name="u")

    def run(self, u0: ArrayLike, steps: int) -> FloatArray:
        """Time series of backward-Euler heat diffusion at times ``0, dt, ..., steps dt``.

        Parameters
        ----------
        u0 : (n,) or (n, c) array_like of float
            Initial temperatures.
        steps : int
            Number of steps ``>= 1``.

        Returns
        -------
        series : (steps + 1, n) or (steps + 1, n, c) numpy.ndarray of float64
            ``series[0]`` is ``u0``.

        Raises
        ------
        ParameterError
            If ``u0`` has the wrong length or ``steps < 1``.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
        >>> HeatDiffusionSolver(V, F, dt=0.1).run(np.zeros(len(V)), 3).shape
        (4, 42)
        """
        steps = as_count(steps, "steps", minimum=1)
        x = as_vertex_values(u0, self.n, name="u0")
        out = np.empty((steps + 1,) + x.shape)
        out[0] = x
        for s in range(steps):
            x = self._stepper.step(x, name="u0")
            out[s + 1] = x
        return out


#: The older name of :class:`HeatDiffusionSolver` (the same class).
HeatSolver = HeatDiffusionSolver


@mesh_function
def heat_diffusion(
    V: ArrayLike,
    F: ArrayLike,
    u0: ArrayLike,
    *,
    t: float,
    steps: int = 1,
    laplacian: LaplacianKind = "cotan",
) -> FloatArray:
    r"""Time series of backward-Euler heat diffusion up to time ``t`` (one-off).

    Takes ``steps`` steps of size ``dt = t / steps``:

    .. math:: (A + dt\, W)\, u_{k+1} = A\, u_k, \qquad u_0 \text{ given}.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    u0 : (n,) or (n, c) array_like of float
        Initial temperatures.
    t : float
        Final time ``> 0`` (length squared for cotan).
    steps : int
        Number of steps ``>= 1``.
    laplacian : {"cotan", "uniform"}
        Which operator.

    Returns
    -------
    series : (steps + 1, n) or (steps + 1, n, c) numpy.ndarray of float64
        Temperatures at times ``0, dt, ..., t``.

    Raises
    ------
    ParameterError
        If ``t <= 0``, ``steps < 1``, ``u0`` has the wrong length, or an
        option is unknown.
    MeshError
        If the mesh is malformed.

    See Also
    --------
    HeatDiffusionSolver, spectral_heat

    Notes
    -----
    Thesis: Sec. 4.2, ``(A + tW) u_t = A u_0`` (one step of size ``t``).

    Erratum: thesis eq. 4.4 writes the step with ``A - dt W``; with ``W``
    positive semi-definite the backward-Euler matrix is ``A + dt W``.

    Backend: up to :data:`~ddgkit.solvers.FEW_SOLVES` steps the
    factorisation is cvxopt's CHOLMOD, the fastest to factorise; from there on
    the solver object's default, the fastest to solve
    (:func:`~ddgkit.solvers.choose_backend`).

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    >>> u = heat_diffusion(V, F, delta_function(V, F, 0), t=0.5, steps=4)
    >>> bool(u[-1, 0] < u[0, 0])
    True
    """
    tt = as_positive(t, "t")
    steps = as_count(steps, "steps", minimum=1)
    backend = choose_backend("auto", few_solves=steps <= FEW_SOLVES)
    return HeatDiffusionSolver(V, F, dt=tt / steps, laplacian=laplacian, backend=backend).run(
        u0, steps
    )


@mesh_function
def delta_function(V: ArrayLike, F: ArrayLike, vertices: ArrayLike) -> FloatArray:
    r"""Discrete Dirac delta at some vertices, with unit total heat (pointwise, 1/area).

    .. math:: u_i = \frac{1}{s\, A_i} \ \text{for each of the } s \text{ source vertices},
              \qquad \mathbf 1^T A u = 1 .

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    vertices : int or (s,) array_like of int
        Source vertices (duplicates count once).

    Returns
    -------
    u : (n,) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        If a vertex index is out of range (named), or a source is used by no
        face or only by zero-area faces (named).
    DDGError
        If ``1/area`` exceeds the float64 range (a mesh smaller than about
        1e-154; names the vertex).
    MeshError
        If the mesh is malformed.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    >>> u = delta_function(V, F, [0, 5])
    >>> round(float(ddg.vertex_areas(V, F) @ u), 12), int((u > 0).sum())
    (1.0, 2)
    """
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    idx = np.unique(as_indices(vertices, n, name="vertices"))
    used = np.zeros(n, dtype=bool)
    used[Ff.ravel()] = True
    if not used[idx].all():
        v = int(idx[~used[idx]][0])
        raise ParameterError(
            f"`vertices` holds vertex {v}, which no face uses (zero area)",
            parameter="vertices",
            vertex=v,
        )
    from ._frame import unit_frame as _unit_frame

    # areas in a unit-size frame (V / s, s an exact power of two): no underflow
    Vu, s = _unit_frame(Vv, Ff)
    area = vertex_areas(Vu, Ff)[idx]
    if (area <= 0).any():
        v = int(idx[area <= 0][0])
        raise ParameterError(
            f"`vertices` holds vertex {v}, whose faces all have zero area (degenerate)",
            parameter="vertices",
            vertex=v,
        )
    with np.errstate(over="ignore", under="ignore"):
        val = 1.0 / (idx.size * area) / s / s
    if not np.isfinite(val).all():
        v = int(idx[~np.isfinite(val)][0])
        raise DDGError(
            f"the delta value 1/area at vertex {v} exceeds the float64 range (the mesh is "
            "too small); rescale the mesh (e.g. multiply V by a power of two) first",
            vertex=v,
        )
    u = np.zeros(n)
    u[idx] = val
    return u


def indicator_function(n_vertices: int, vertices: ArrayLike) -> FloatArray:
    """Indicator of a vertex set: 1 at the given vertices, 0 elsewhere (pointwise).

    Parameters
    ----------
    n_vertices : int
        Number of vertices ``n``.
    vertices : int, (s,) array_like of int, or (n,) array_like of bool
        The set, as indices or as a boolean mask.

    Returns
    -------
    u : (n,) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        If an index is out of range or a mask has the wrong length.

    Examples
    --------
    >>> indicator_function(4, [1, 3]).tolist()
    [0.0, 1.0, 0.0, 1.0]
    """
    n = as_count(n_vertices, "n_vertices", minimum=1)
    m = np.asarray(vertices)
    if m.dtype == np.bool_:
        if m.shape != (n,):
            raise ParameterError(
                f"`vertices` mask must have shape ({n},), got {m.shape}", parameter="vertices"
            )
        return m.astype(np.float64)
    u = np.zeros(n)
    u[as_indices(vertices, n, name="vertices")] = 1.0
    return u


def random_function(
    n_vertices: int, *, seed: int | None = 0, columns: int | None = None
) -> FloatArray:
    """Independent standard-normal values at the vertices, reproducible by seed (pointwise).

    Parameters
    ----------
    n_vertices : int
        Number of vertices ``n``.
    seed : int or None
        Seed of :func:`numpy.random.default_rng` (``None``: fresh entropy).
    columns : int, optional
        Return ``(n, columns)`` instead of ``(n,)``.

    Returns
    -------
    u : (n,) or (n, columns) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        If ``n_vertices < 1`` or ``columns < 1``.

    Examples
    --------
    >>> bool(np.array_equal(random_function(5, seed=1), random_function(5, seed=1)))
    True
    """
    n = as_count(n_vertices, "n_vertices", minimum=1)
    rng = np.random.default_rng(seed)
    if columns is None:
        return rng.standard_normal(n)
    c = as_count(columns, "columns", minimum=1)
    return rng.standard_normal((n, c))
