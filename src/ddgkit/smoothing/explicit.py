"""Explicit (forward-Euler) Laplacian smoothing and its stability limit (thesis eq. 4.3).

Each step costs one sparse product ``W U``, O(nnz(W)) per column; the
stability limit needs a few Lanczos iterations on ``A^{-1/2} W A^{-1/2}``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike, FloatArray
from .._validate import as_count, as_flag, as_mesh, as_option, as_positive, mesh_function
from ..errors import DegenerateError, ParameterError
from ..operators.lumped import LAPLACIANS, LaplacianKind, laplacian_operators
from ._common import _park, _require_closed, _signed_volume, _unpark, _unused_rows, _volume_rescale

__all__ = ["explicit_smoothing", "explicit_time_step_limit"]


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
    d = sp.diags_array(1.0 / np.sqrt(a), format="csr")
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


# -- explicit --------------------------------------------------------------------------


@mesh_function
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
    as_option(laplacian, LAPLACIANS, "laplacian")
    Vv, Ff = as_mesh(V, F)
    W, a = laplacian_operators(Vv, Ff, laplacian=laplacian)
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


@mesh_function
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
    as_option(laplacian, LAPLACIANS, "laplacian")
    dt = as_positive(dt, "dt")
    steps = as_count(steps, "steps", minimum=1)
    rebuild = as_flag(rebuild, "rebuild")
    preserve_volume = as_flag(preserve_volume, "preserve_volume")
    allow_unstable = as_flag(allow_unstable, "allow_unstable")
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    unused = _unused_rows(Ff, n)
    Vv, kept = _park(Vv, unused)
    W, a = laplacian_operators(Vv, Ff, laplacian=laplacian)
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
            W, a = laplacian_operators(U, Ff, laplacian=laplacian)
        U = U - dt * (W @ U) / a[:, None]
        if preserve_volume:
            U = _volume_rescale(U, Ff, a, vol0)
    return _unpark(U, unused, kept)
