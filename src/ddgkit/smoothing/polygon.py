"""Implicit smoothing on polygon meshes with the polygon Laplacian (SCOPE P5)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike, FloatArray
from .._validate import as_count, as_positive
from ..errors import MeshError
from ..mesh.polygons import PolygonMesh
from ..operators.polygon import polygon_operators
from ..solvers import SPDSolver

__all__ = ["polygon_implicit_smoothing"]


def polygon_implicit_smoothing(mesh: PolygonMesh, u: ArrayLike | None = None, *, dt: float,
                               steps: int = 1) -> FloatArray:
    r"""Backward-Euler smoothing ``(M + dt W) u_{k+1} = M u_k`` on a polygon mesh.

    ``W`` and the lumped mass ``M`` are those of
    :func:`~ddgkit.polygon_operators` (Bunge et al. 2020), frozen on the
    input; one factorisation serves every step.

    Parameters
    ----------
    mesh : PolygonMesh
        The polygon mesh.
    u : (n,) or (n, d) array_like of float, optional
        The signal; default the positions ``mesh.V`` (smoothing the surface).
    dt : float
        Time step (length squared), positive.
    steps : int
        Number of steps (``>= 1``).

    Returns
    -------
    u : (n,) or (n, d) numpy.ndarray of float64
        The smoothed signal (pointwise, like ``u``). Rows of vertices no face
        uses come back unchanged.

    Raises
    ------
    MeshError
        If ``mesh`` is not a :class:`PolygonMesh` or ``u`` has the wrong number
        of rows or is not finite.
    ParameterError
        If ``dt`` is not positive or ``steps < 1``.

    Notes
    -----
    Each step keeps :math:`\mathbf 1^\top M u` (the integral of ``u``)
    exactly, since ``W 1 = 0``. O(c) assembly, one sparse factorisation,
    one back-substitution per step and column.

    Examples
    --------
    >>> import numpy as np, ddgkit as ddg
    >>> P = ddg.quad_grid(8, 8)
    >>> u = np.random.default_rng(0).normal(size=P.n_vertices)
    >>> v = ddg.polygon_implicit_smoothing(P, u, dt=0.01)
    >>> bool(v.std() < u.std())
    True
    """
    if not isinstance(mesh, PolygonMesh):
        raise MeshError(f"expected a PolygonMesh, got {type(mesh).__name__}")
    P = mesh
    h = as_positive(dt, "dt")
    k = as_count(steps, "steps", minimum=1)
    U = np.array(P.V if u is None else u, dtype=np.float64)
    if U.ndim not in (1, 2) or U.shape[0] != P.n_vertices:
        raise MeshError(f"`u` must have {P.n_vertices} rows (one per vertex), got shape "
                        f"{U.shape}")
    if not np.isfinite(U).all():
        raise MeshError("`u` must be finite")
    ops = polygon_operators(P)
    m = ops.mass.copy()
    unused = m <= 0
    m[unused] = 1.0
    solver = SPDSolver(sp.csr_array(sp.diags_array(m) + h * ops.W), symmetry_rtol=np.inf)
    mm = m if U.ndim == 1 else m[:, None]
    out = U.copy()
    for _ in range(k):
        out = solver.solve(mm * out)
    out[unused] = U[unused]
    return np.asarray(out)
