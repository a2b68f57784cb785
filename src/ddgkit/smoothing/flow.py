"""Mean-curvature flow: the backward-Euler step with the operators rebuilt every step.

Plain (Desbrun et al. 1999) or conformalised (Kazhdan, Solomon and Ben-Chen
2012, stiffness frozen). Each step assembles the operators, O(m), and
factorises ``A + dt W`` once (:class:`~ddgkit.backward_euler.BackwardEulerStepper`),
reusing the fill-reducing order of the first step.
"""

from __future__ import annotations

from .._typing import ArrayLike, FloatArray
from .._validate import as_count, as_flag, as_mesh, as_option, as_positive, mesh_function
from ..backward_euler import BackwardEulerStepper
from ..operators.lumped import LAPLACIANS, LaplacianKind, laplacian_operators
from ..solvers import Backend, choose_backend
from ._common import _park, _require_closed, _signed_volume, _unpark, _unused_rows, _volume_rescale

__all__ = ["mean_curvature_flow"]


@mesh_function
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
        Factorisation backend. ``"auto"`` takes ``"cvxopt"``: every
        factorisation serves one solve, where its faster factorisation wins
        (:func:`~ddgkit.solvers.choose_backend`).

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
    factorisation is reused. Cost per step: one assembly of the operators,
    O(m), and one sparse factorisation and solve. A sphere of radius ``r``
    stays a sphere and shrinks by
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

    >>> import numpy as np, ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    >>> U = mean_curvature_flow(V, F, dt=0.001, steps=50)
    >>> round(float(np.linalg.norm(U, axis=1).mean()), 3)
    0.895
    """
    as_option(laplacian, LAPLACIANS, "laplacian")
    dt = as_positive(dt, "dt")
    steps = as_count(steps, "steps", minimum=1)
    conformalized = as_flag(conformalized, "conformalized")
    preserve_volume = as_flag(preserve_volume, "preserve_volume")
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    unused = _unused_rows(Ff, n)
    Vv, kept = _park(Vv, unused)
    if preserve_volume:
        _require_closed(Ff, n, "preserve_volume")
        vol0 = _signed_volume(Vv, Ff)
    W0, a = laplacian_operators(Vv, Ff, laplacian=laplacian)
    U = Vv.copy()
    backend = choose_backend(backend, few_solves=True)  # one solve per factorisation
    ordering = None
    for k in range(steps):
        W = W0
        if k > 0:
            W, a = laplacian_operators(U, Ff, laplacian=laplacian)
            if conformalized:
                W = W0
        stepper = BackwardEulerStepper(W, a, dt=dt, backend=backend, ordering=ordering)
        if ordering is None:
            ordering = stepper.solver.ordering  # None only through cholespy's own interface
        U = stepper.step(U, name="V")
        if preserve_volume:
            U = _volume_rescale(U, Ff, a, vol0)
    return _unpark(U, unused, kept)
