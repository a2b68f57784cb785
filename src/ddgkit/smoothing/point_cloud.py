"""Implicit smoothing of signals (and positions) on point clouds (SCOPE P3)."""

from __future__ import annotations

import numpy as np

from .._frame import column_extremes
from .._kernels.scale import pow2_scale
from .._typing import ArrayLike, FloatArray
from .._validate import as_count, as_positive
from ..backward_euler import BackwardEulerStepper
from ..errors import MeshError, ParameterError
from ..pointcloud.laplacian import point_cloud_laplacian
from ..pointcloud.points import as_points

__all__ = ["point_cloud_smoothing"]


def point_cloud_smoothing(P: ArrayLike, u: ArrayLike | None = None, *, dt: float,
                          steps: int = 1, n_neighbors: int = 30,
                          normals: ArrayLike | None = None) -> FloatArray:
    r"""Backward-Euler smoothing ``(A + dt W) u_{k+1} = A u_k`` on a point cloud.

    ``W`` and the lumped mass ``A`` are :func:`~ddgkit.point_cloud_laplacian`'s
    (Sharp and Crane 2020: the intrinsic Delaunay tufted cover of the local
    Delaunay triangles), built once on the input points; one factorisation
    serves every step (:class:`~ddgkit.backward_euler.BackwardEulerStepper`).
    This is the point-cloud twin of :func:`~ddgkit.implicit_smoothing` and of
    heat diffusion for a time
    ``steps * dt``: each step damps the eigenmode ``W phi = lambda A phi`` by
    :math:`1 / (1 + dt\,\lambda)`.

    Parameters
    ----------
    P : (n, 3) array_like of float
        Points (finite, distinct, at least ``n_neighbors + 1``).
    u : (n,) or (n, d) array_like of float, optional
        The signal, pointwise (one value or row per point). Default the
        positions ``P`` themselves (denoising a scan: the points move by a
        Laplacian flow whose operators are frozen on the input).
    dt : float
        Time step in units of length squared (as the mesh smoothers), positive.
    steps : int
        Number of steps (``>= 1``).
    n_neighbors : int
        Neighbours of the local triangulations (robust-laplacian's default 30).
    normals : (n, 3) array_like of float, optional
        Tangent-plane normals of the points (default: PCA of the neighbours).

    Returns
    -------
    u : (n,) or (n, d) numpy.ndarray of float64
        The smoothed signal (pointwise, like ``u``). Rows of points that lie
        in no local triangle (zero mass) come back unchanged, and so does the
        whole signal when ``dt`` relative to the squared extent of the cloud
        underflows float64 (a step that moves nothing).

    Raises
    ------
    MeshError
        If ``P`` is not a valid point cloud (NaN, duplicate points, too few
        points; named), or ``u`` has the wrong number of rows or a
        non-finite value (names the point).
    ParameterError
        If ``dt`` is not positive (or so large for the cloud that ``A + dt W``
        is numerically singular), ``steps < 1`` or ``n_neighbors`` is out of
        range.

    See Also
    --------
    point_cloud_laplacian, implicit_smoothing, polygon_implicit_smoothing

    Notes
    -----
    Each step keeps :math:`\mathbf 1^\top A u` (the integral of ``u``)
    exactly, since ``W 1 = 0``. The operators are built on the points
    rescaled by an exact power of two (``dt`` with them), so clouds with
    coordinates near the float64 limit or near zero give the same result as
    a unit-size copy. Cost: the Laplacian (O(n k log n)), one sparse Cholesky
    factorisation, one pair of triangular solves per step and column.

    References
    ----------
    .. [1] N. Sharp, K. Crane. A Laplacian for nonmanifold triangle meshes.
           Computer Graphics Forum 39(5), 2020.

    Examples
    --------
    A noisy height signal on points of a sphere: smoothing lowers its spread
    and keeps its integral.

    >>> import numpy as np, ddgkit as ddg
    >>> V, _ = ddg.icosphere(1.0, 3)
    >>> u = V[:, 2] + 0.1 * np.random.default_rng(0).normal(size=len(V))
    >>> v = ddg.point_cloud_smoothing(V, u, dt=0.01, n_neighbors=12)
    >>> bool(np.abs(v - V[:, 2]).mean() < np.abs(u - V[:, 2]).mean())
    True
    >>> W, A = ddg.point_cloud_laplacian(V, n_neighbors=12)
    >>> bool(abs(A.diagonal() @ (v - u)) < 1e-12)
    True
    """
    X = as_points(P, min_points=3)
    h = as_positive(dt, "dt")
    k = as_count(steps, "steps", minimum=1)
    n = X.shape[0]
    positions = u is None
    U = X.copy() if positions else np.array(u, dtype=np.float64)
    if U.ndim not in (1, 2) or U.shape[0] != n:
        raise MeshError(f"`u` must have {n} rows (one per point), got shape {U.shape}")
    bad = ~np.isfinite(U) if U.ndim == 1 else ~np.isfinite(U).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise MeshError(f"`u` has a non-finite value at point {i}", vertex=i)
    # an exact power-of-two frame: A (length squared) and dt stay finite and normal
    lo, hi = column_extremes(X)
    ext = float(np.max(hi * 0.5 - lo * 0.5))
    s = 2.0 * pow2_scale(ext) if ext > 0 else 1.0
    s = min(s, 2.0**1023)
    W, A = point_cloud_laplacian(X / s, n_neighbors=n_neighbors, normals=normals)
    m = A.diagonal().copy()
    unused = m <= 0
    m[unused] = 1.0
    dts = h / s / s
    too_large = ParameterError(
        f"`dt` = {h:g} is far too large for this point cloud (extent {2 * ext:g}): A + dt W "
        "is numerically singular; dt scales with the squared point spacing", parameter="dt")
    if not np.isfinite(dts):
        raise too_large
    if dts == 0.0:  # a step far below the point spacing's square: the identity to rounding
        return U
    try:
        stepper = BackwardEulerStepper(W, m, dt=dts)
    except ParameterError as exc:  # its message speaks of the rescaled dt
        if getattr(exc, "parameter", None) == "dt":
            raise too_large from None
        raise
    out = stepper.step(U / s if positions else U, k, name="u")
    if positions:
        out *= s
    out[unused] = U[unused]
    return np.asarray(out)
