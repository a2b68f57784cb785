r"""Curve smoothing by Laplacian flow, explicit and implicit (thesis Sec. 4.1.1; SCOPE C8, A1).

The flow moves every point by the discrete second derivative of the curve,

.. math:: \frac{\partial \gamma}{\partial t} = \frac{\partial^2 \gamma}{\partial s^2}
          = \kappa N \quad\Longleftrightarrow\quad M \dot X = -W X,

with the curve's stiffness matrix ``W`` (positive semi-definite, as ddgkit's
surface Laplacians) and lumped mass ``M`` (dual lengths), built once from the
input curve by :func:`curve_laplacian` and :func:`curve_mass_matrix`:

* ``weights="length"``: ``W = sum_i (1 / l_i) (x_{i+1} - x_i)^2``-form, the
  finite-element stiffness of the polyline, and ``M = diag(lbar)``. Then
  ``-(M^{-1} W X)_i = (t_i - t_{i-1}) / lbar_i``, the length-variation
  curvature vector, so the flow is a discrete curve-shortening flow.
* ``weights="uniform"``: the same with every edge length replaced by the
  mean edge length ``h``, i.e. ``(x_{i-1} - 2 x_i + x_{i+1}) / h^2``, the
  thesis's uniform Laplacian. It also evens out the spacing of the points.

Time ``dt`` has units of length squared. Steps are

* explicit (forward Euler): ``X <- X - dt M^{-1} W X``, stable only for
  ``dt <= dt_max = 1 / max_i (W_ii / M_ii)`` (``= h^2 / 2`` for uniform
  weights): a larger ``dt`` raises;
* implicit (backward Euler): ``(M + dt W) X_new = M X``, stable for every
  ``dt``; ``M + dt W`` is factorised once and reused for every step.

Open curves have their end points fixed (``ends="fixed"``, Dirichlet) or free
(``ends="free"``, the natural boundary condition of the stiffness matrix);
closed curves are periodic.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import scipy.sparse as sp
from scipy.linalg import cho_solve_banded, cholesky_banded

from .._typing import ArrayLike, FloatArray
from .._validate import as_count, as_option, as_polyline, as_positive
from ..errors import CurveError, ParameterError
from .polyline import _dual, _edges, _norms

__all__ = ["curve_laplacian", "curve_mass_matrix", "CurveSmoother", "smooth_curve"]

Weights = Literal["uniform", "length"]
Method = Literal["implicit", "explicit"]
Ends = Literal["fixed", "free"]
Preserve = Literal["length", "area"]

_WEIGHTS = ("uniform", "length")
_METHODS = ("implicit", "explicit")
_ENDS = ("fixed", "free")
_PRESERVE = ("length", "area")


# --------------------------------------------------------------------------- helpers


def _edge_weights(P: FloatArray, closed: bool, weights: str) -> FloatArray:
    """Edge lengths used by the operator: the real ones or all equal to their mean."""
    l = _norms(_edges(P, closed))
    zero = np.flatnonzero(l <= 1e-14 * max(float(l.max()), np.finfo(float).tiny))
    if zero.size:
        i = int(zero[0])
        raise CurveError(
            f"`P` edge {i} (point {i} to point {(i + 1) % P.shape[0]}) has zero length; "
            "the curve Laplacian is undefined there",
            index=i,
            edge=i,
        )
    if weights == "uniform":
        return np.full(l.shape, l.mean())
    return l


def _stiffness(l: FloatArray, k: int, closed: bool) -> sp.csr_array:
    i = np.arange(l.shape[0])
    j = (i + 1) % k
    w = 1.0 / l
    rows = np.concatenate([i, j, i, j])
    cols = np.concatenate([j, i, i, j])
    vals = np.concatenate([-w, -w, w, w])
    return sp.coo_array((vals, (rows, cols)), shape=(k, k)).tocsr()


class _TridiagonalSPD:
    """Factorisation of a symmetric positive-definite (cyclic) tridiagonal matrix, reused.

    ``diag`` (n,) and ``off`` (n-1,) are the diagonal and the first
    off-diagonal; ``corner`` is the ``(0, n-1)`` entry of a cyclic matrix.
    The tridiagonal part is factorised once by LAPACK's banded Cholesky
    (``pbtrf``, O(n)); the corners are a rank-2 Woodbury correction with two
    precomputed solves.
    """

    def __init__(self, diag: FloatArray, off: FloatArray, corner: float | None = None) -> None:
        n = diag.shape[0]
        ab = np.zeros((2, n))
        ab[0] = diag
        ab[1, :-1] = off
        self._cb = cholesky_banded(ab, lower=True)
        self._corner = corner
        if corner is not None:
            U = np.zeros((n, 2))
            U[0, 0] = U[-1, 1] = 1.0
            self._Z = self._tri(U)  # T^-1 U
            C_inv = np.array([[0.0, 1.0 / corner], [1.0 / corner, 0.0]])
            self._S = C_inv + self._Z[[0, -1]]  # C^-1 + U^T T^-1 U (2 x 2)
            # The Woodbury capacitance matrix can be singular to rounding (e.g. a
            # degenerate, collinear closed curve); then factorise the whole cyclic
            # matrix with sparse LU instead, which is exact for any SPD matrix.
            self._lu = None
            if not np.isfinite(self._S).all() or np.linalg.cond(self._S) > 1e12:
                import scipy.sparse as sp
                from scipy.sparse.linalg import splu

                M = sp.diags_array([off, diag, off], offsets=[-1, 0, 1], shape=(n, n),
                                   format="lil", dtype=np.float64)
                M[0, n - 1] = M[n - 1, 0] = corner
                self._M_csc = M.tocsc()
                self._lu = splu(self._M_csc)

    def __getstate__(self) -> dict[str, object]:
        """Everything but the SuperLU object (it does not pickle); refactorised on load."""
        state = self.__dict__.copy()
        state["_lu"] = None
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        from scipy.sparse.linalg import splu

        self.__dict__.update(state)
        if "_M_csc" in state:  # the cyclic matrix the LU was made from
            self._lu = splu(self._M_csc)

    def _tri(self, b: FloatArray) -> FloatArray:
        return cho_solve_banded((self._cb, True), b, check_finite=False)

    def solve(self, b: FloatArray) -> FloatArray:
        if self._corner is not None and self._lu is not None:
            return self._lu.solve(np.asarray(b, dtype=np.float64))
        y = self._tri(b)
        if self._corner is None:
            return y
        return y - self._Z @ np.linalg.solve(self._S, y[[0, -1]])


def _signed_area(X: FloatArray) -> float:
    x, y = X[:, 0], X[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _curve_length(X: FloatArray, closed: bool) -> float:
    return float(_norms(_edges(X, closed)).sum())


# --------------------------------------------------------------------------- public


def curve_laplacian(
    P: ArrayLike, *, closed: bool = False, weights: Weights = "length"
) -> sp.csr_array:
    r"""Stiffness matrix ``W`` of a polyline (integrated, positive semi-definite).

    .. math::

        (W x)_i = \frac{x_i - x_{i-1}}{\ell_{i-1}} + \frac{x_i - x_{i+1}}{\ell_i},

    with the terms of missing edges dropped at the ends of an open curve. It
    is the Hessian of the Dirichlet energy ``(1/2) sum_i |x_{i+1} - x_i|^2 / l_i``.

    Parameters
    ----------
    P : (k, d) array_like of float
        Points of the curve.
    closed : bool, default False
        Whether the last point joins the first (periodic matrix).
    weights : {"length", "uniform"}
        ``"length"``: ``l_i`` are the edge lengths (finite elements on the
        polyline); ``"uniform"``: every ``l_i`` is the mean edge length ``h``.

    Returns
    -------
    W : (k, k) scipy.sparse.csr_array of float
        Symmetric, positive semi-definite, rows summing to zero (constants
        are its null space), tridiagonal (plus two corner entries when
        closed). Units 1/length. The pointwise second derivative is
        ``-M^{-1} W`` with ``M = curve_mass_matrix(P)``: ``-(M^{-1} W P)``
        is ``curve_curvature_vectors(P)`` for ``weights="length"``.

    Raises
    ------
    CurveError
        If ``P`` is malformed or has a zero-length edge (names the edge).
    ParameterError
        On an unknown ``weights``.

    See Also
    --------
    curve_mass_matrix, CurveSmoother

    Notes
    -----
    Sign: like every ddgkit Laplacian this is the positive semi-definite
    ``W``; the thesis's matrix ``L = (1/2) tridiag(1, -2, 1)`` (Sec. 4.1.1)
    is ``-(h / 2) W`` for uniform weights, and libigl/PMP-style operators
    are ``-W``. **Erratum**: the thesis puts ``-2`` in the first and last
    rows of an open curve's matrix, which pulls the end points towards the
    origin (the rows do not sum to zero, so the flow is not translation
    invariant); ddgkit fixes the ends or uses the free (Neumann) rows
    ``(x_0 - x_1) / l_0``.

    Thesis: Sec. 4.1.1, Algorithm 5.

    References
    ----------
    .. [1] M. Desbrun, M. Meyer, P. Schröder, A. H. Barr. Implicit fairing of
           irregular meshes using diffusion and curvature flow. SIGGRAPH 1999.

    Examples
    --------
    >>> curve_laplacian([[0, 0], [1, 0], [3, 0]]).toarray()
    array([[ 1. , -1. ,  0. ],
           [-1. ,  1.5, -0.5],
           [ 0. , -0.5,  0.5]])
    """
    Pv = as_polyline(P, closed=closed)
    w = as_option(weights, _WEIGHTS, "weights")
    return _stiffness(_edge_weights(Pv, closed, w), Pv.shape[0], closed)


def curve_mass_matrix(
    P: ArrayLike, *, closed: bool = False, weights: Weights = "length"
) -> sp.csr_array:
    r"""Lumped mass matrix of a polyline: the dual lengths on the diagonal.

    .. math:: M = \operatorname{diag}(\bar\ell_i), \qquad
              \bar\ell_i = \tfrac12 (\ell_{i-1} + \ell_i)

    Parameters
    ----------
    P : (k, d) array_like of float
        Points of the curve.
    closed : bool, default False
        Whether the last point joins the first.
    weights : {"length", "uniform"}
        As in :func:`curve_laplacian` (uniform: every ``l_i`` is the mean
        edge length ``h``, so ``M = h I`` with ``h / 2`` at open ends).

    Returns
    -------
    M : (k, k) scipy.sparse.csr_array of float
        Diagonal, positive; units of length; the diagonal sums to the total
        length (``weights="length"``).

    Raises
    ------
    CurveError
        If ``P`` is malformed or has a zero-length edge.
    ParameterError
        On an unknown ``weights``.

    See Also
    --------
    curve_laplacian, curve_dual_lengths

    Notes
    -----
    Thesis: Sec. 2.4.2 (the arc-length element at a vertex).

    References
    ----------
    .. [1] M. Desbrun, M. Meyer, P. Schröder, A. H. Barr. Implicit fairing of
           irregular meshes using diffusion and curvature flow. SIGGRAPH 1999.

    Examples
    --------
    >>> curve_mass_matrix([[0, 0], [1, 0], [3, 0]]).diagonal()
    array([0.5, 1.5, 1. ])
    """
    Pv = as_polyline(P, closed=closed)
    w = as_option(weights, _WEIGHTS, "weights")
    d = _dual(_edge_weights(Pv, closed, w), closed)
    return sp.diags_array(d, offsets=0, shape=(d.size, d.size), format="csr", dtype=np.float64)


class CurveSmoother:
    r"""Laplacian flow of a polyline with its operator built and factorised once.

    Each step solves, for the free points,

    .. math::

        \text{implicit:}\quad (M + \Delta t\, W) X^{n+1} = M X^n, \qquad
        \text{explicit:}\quad X^{n+1} = X^n - \Delta t\, M^{-1} W X^n,

    with ``W = curve_laplacian(P)`` and ``M = curve_mass_matrix(P)`` of the
    curve given to the constructor.

    Parameters
    ----------
    P : (k, d) array_like of float
        The curve that defines the operator (usually the one to smooth).
    closed : bool, default False
        Whether the last point joins the first (periodic flow).
    dt : float
        Time step, units of length squared. Explicit steps need
        ``dt <= dt_max`` (see Attributes).
    method : {"implicit", "explicit"}
        Backward Euler (unconditionally stable; the matrix is factorised in
        the constructor) or forward Euler.
    weights : {"uniform", "length"}
        Edge weights of the operator (see :func:`curve_laplacian`).
        ``"uniform"`` is the thesis's choice; ``"length"`` is the discrete
        curve-shortening flow.
    ends : {"fixed", "free"}
        Open curves only: keep the end points where they are, or let them
        move by the free (Neumann) rows. Ignored when ``closed``.
    preserve : {"length", "area"}, optional
        After every step, scale the curve about its centroid (weighted by
        dual length) so that its total length, or the signed area it
        encloses (closed plane curves only), equals the value it had when
        :meth:`step` was called. ``None`` (default) lets both shrink.

    Attributes
    ----------
    W : (k, k) scipy.sparse.csr_array
        Stiffness matrix (positive semi-definite).
    M : (k, k) scipy.sparse.csr_array
        Lumped mass matrix (diagonal).
    dt : float
        The time step.
    dt_max : float
        ``1 / max_i (W_ii / M_ii)`` over the moving points: the explicit
        stability limit, ``h^2 / 2`` for uniform weights (``h`` the mean
        edge length).
    method, weights, ends, preserve : str or None
        The options in use.
    closed : bool
        Whether the curve is closed.

    Raises
    ------
    CurveError
        If ``P`` is malformed or has a zero-length edge.
    ParameterError
        On an unknown option or a non-positive ``dt``; if ``method="explicit"``
        and ``dt > dt_max`` (the message gives ``dt_max``); if
        ``preserve="area"`` on an open curve or a ``(k, 3)`` curve; if
        ``preserve`` is set for an open curve with fixed ends (scaling would
        move them).

    See Also
    --------
    smooth_curve : One-off convenience wrapper.
    curve_laplacian, curve_mass_matrix : The operator.

    Notes
    -----
    **Stability.** The eigenvalues of ``M^{-1} W`` lie in
    ``[0, 2 max_i W_ii / M_ii]`` (Gershgorin), and forward Euler is stable
    when ``dt`` times the largest is at most 2, hence ``dt_max``. The bound
    is attained on a closed curve with an even number of points and uniform
    weights, where ``dt = h^2/2`` makes the highest mode oscillate without
    growth. ddgkit refuses larger explicit steps instead of warning, since
    such a run blows up geometrically (use the implicit method: it is stable
    for every ``dt``, and one factorisation serves all steps).

    **Fixed operator.** ``W`` and ``M`` come from the constructor's curve
    and are not rebuilt as the curve moves, which is what allows a single
    factorisation (the linearisation of curve-shortening flow of Desbrun et
    al. 1999). For long flows with ``weights="length"``, build a new
    smoother from the current curve now and then.

    **Solver.** ``M + dt W`` is tridiagonal, plus two corner entries on a
    closed curve. It is factorised once in the constructor by LAPACK's
    banded Cholesky (``scipy.linalg.cholesky_banded``, ``O(k)``), and the
    corners of a closed curve are a rank-2 Woodbury correction (two extra
    solves, done once). This replaces the general ``SPDSolver`` used for
    surfaces: the factorisation and each step cost ``O(k)`` for ``k``
    points (a general sparse factorisation of the same matrix is far
    slower; figures in ``benchmarks/README.md``), and the result agrees
    with a dense solve to rounding. Fixed ends
    are eliminated (their rows move to the right-hand side).

    **Preservation** is by uniform scaling about the dual-length-weighted
    centroid after each step: the shape evolves as under the plain flow,
    and the length or area is restored exactly (to rounding) every step.
    This is the normalised flow of Gage and Hamilton, for which a closed
    convex curve tends to a round circle of the original area or length.

    Thesis: Sec. 4.1.1, Algorithm 5 (explicit, uniform); SCOPE A1 and C8.
    **Erratum**: see :func:`curve_laplacian` for the thesis's end rows.

    References
    ----------
    .. [1] M. Desbrun, M. Meyer, P. Schröder, A. H. Barr. Implicit fairing of
           irregular meshes using diffusion and curvature flow. SIGGRAPH 1999.
    .. [2] M. Gage, R. S. Hamilton. The heat equation shrinking convex plane
           curves. Journal of Differential Geometry 23, 1986.

    Examples
    --------
    A square relaxes towards a circle (the spread of the distances to the
    centre drops from 11 % to 0.3 %); with ``preserve="area"`` it keeps its
    area of 1:

    >>> import numpy as np
    >>> from ddgkit.curves import resample_arclength
    >>> P = resample_arclength([[0, 0], [1, 0], [1, 1], [0, 1]], 40, closed=True)
    >>> Q = CurveSmoother(P, closed=True, dt=0.01, preserve="area").step(P, steps=20)
    >>> def spread(X):
    ...     r = np.linalg.norm(X - X.mean(axis=0), axis=1)
    ...     return round(float(r.std() / r.mean()), 3)
    >>> spread(P), spread(Q)
    (0.114, 0.003)
    >>> x, y = Q.T
    >>> round(0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)), 12)
    1.0
    """

    def __init__(
        self,
        P: ArrayLike,
        *,
        closed: bool = False,
        dt: float,
        method: Method = "implicit",
        weights: Weights = "uniform",
        ends: Ends = "fixed",
        preserve: Preserve | None = None,
    ) -> None:
        Pv = as_polyline(P, closed=closed)
        self._closed = bool(closed)
        self._method = as_option(method, _METHODS, "method")
        self._weights = as_option(weights, _WEIGHTS, "weights")
        self._ends = as_option(ends, _ENDS, "ends")
        self._dt = as_positive(dt, "dt")
        if preserve is not None:
            as_option(preserve, _PRESERVE, "preserve")
            if preserve == "area" and (not closed or Pv.shape[1] != 2):
                raise ParameterError(
                    "preserve='area' needs a closed plane curve ((k, 2) points, closed=True)",
                    parameter="preserve",
                )
            if not closed and self._ends == "fixed":
                raise ParameterError(
                    f"preserve={preserve!r} rescales the curve, which would move its fixed "
                    "ends; use ends='free' or a closed curve",
                    parameter="preserve",
                )
        self._preserve = preserve
        k = Pv.shape[0]
        l = _edge_weights(Pv, closed, self._weights)
        W = _stiffness(l, k, closed)
        m = _dual(l, closed)
        W.data.flags.writeable = False
        self._W = W
        self._M = sp.diags_array(m, offsets=0, shape=(k, k), format="csr", dtype=np.float64)
        self._m = m
        self._k = k
        self._d = Pv.shape[1]
        self._fixed = (
            np.array([0, k - 1], dtype=np.int64)
            if (not closed and self._ends == "fixed")
            else np.zeros(0, dtype=np.int64)
        )
        moving = np.ones(k, dtype=bool)
        moving[self._fixed] = False
        self._moving = moving
        # an open curve of two points with fixed ends has nothing to move
        ratio = W.diagonal()[moving] / m[moving]
        self._dt_max = float(1.0 / ratio.max()) if ratio.size else float("inf")
        self._solver: _TridiagonalSPD | None = None
        self._w = 1.0 / l
        if not moving.any():
            pass
        elif self._method == "explicit":
            if self._dt > self._dt_max * (1 + 1e-12):
                raise ParameterError(
                    f"explicit step dt = {self._dt:.6g} exceeds the stability limit "
                    f"dt_max = {self._dt_max:.6g} (= h^2/2 for uniform weights); use a smaller "
                    "dt or method='implicit'",
                    parameter="dt",
                )
        else:
            # M + dt W is tridiagonal (cyclic when closed): factorise it once, in O(k)
            diag = m + self._dt * W.diagonal()
            off = -self._dt * self._w[: k - 1]
            try:
                if closed:
                    self._solver = _TridiagonalSPD(diag, off, corner=-self._dt * self._w[k - 1])
                elif self._fixed.size:
                    self._solver = _TridiagonalSPD(diag[1:-1], off[1:-1])
                else:
                    self._solver = _TridiagonalSPD(diag, off)
            except (np.linalg.LinAlgError, RuntimeError, ValueError, ZeroDivisionError):
                # name the culprit when the curve is irregular, else say what failed
                from .polyline import check_regular

                check_regular(Pv, closed=closed)
                raise CurveError(
                    "the implicit smoothing system M + dt W of this curve is singular to "
                    "rounding (edge lengths spanning too many orders of magnitude?); "
                    "resample it (ddgkit.resample_arclength) or use a smaller dt"
                ) from None

    # read-only views -----------------------------------------------------------
    @property
    def W(self) -> sp.csr_array:
        """Stiffness matrix (positive semi-definite, read-only data)."""
        return self._W

    @property
    def M(self) -> sp.csr_array:
        """Lumped mass matrix (diagonal)."""
        return self._M

    @property
    def dt(self) -> float:
        """Time step (length squared)."""
        return self._dt

    @property
    def dt_max(self) -> float:
        """Explicit stability limit ``1 / max_i (W_ii / M_ii)``."""
        return self._dt_max

    @property
    def method(self) -> str:
        """``"implicit"`` or ``"explicit"``."""
        return self._method

    @property
    def weights(self) -> str:
        """``"uniform"`` or ``"length"``."""
        return self._weights

    @property
    def ends(self) -> str:
        """``"fixed"`` or ``"free"`` (irrelevant for closed curves)."""
        return self._ends

    @property
    def preserve(self) -> str | None:
        """``"length"``, ``"area"`` or ``None``."""
        return self._preserve

    @property
    def closed(self) -> bool:
        """Whether the curve is closed."""
        return self._closed

    def __repr__(self) -> str:
        """One line with the size and the options."""
        return (
            f"CurveSmoother(k={self._k}, closed={self._closed}, method={self._method!r}, "
            f"dt={self._dt:.6g}, weights={self._weights!r}, ends={self._ends!r}, "
            f"preserve={self._preserve!r})"
        )

    def step(self, X: ArrayLike, steps: int = 1) -> FloatArray:
        """Advance the curve ``X`` by ``steps`` time steps.

        Parameters
        ----------
        X : (k, d) array_like of float
            Current points, with the same ``k`` (and ``d``) as the curve the
            smoother was built from; not modified.
        steps : int, default 1
            Number of steps (``>= 0``).

        Returns
        -------
        X : (k, d) numpy.ndarray of float
            The points after ``steps * dt`` of flow.

        Raises
        ------
        CurveError
            If ``X`` is malformed or its shape does not match.
        ParameterError
            If ``steps`` is negative or not an integer.

        Examples
        --------
        >>> import numpy as np
        >>> P = np.array([[0.0, 0], [1, 1], [2, 0]])
        >>> CurveSmoother(P, dt=0.5, method="explicit").step(P).tolist()
        [[0.0, 0.0], [1.0, 0.5], [2.0, 0.0]]
        """
        Xv = as_polyline(X, closed=self._closed, name="X")
        n = as_count(steps, "steps")
        if Xv.shape != (self._k, self._d):
            raise CurveError(
                f"`X` must have shape {(self._k, self._d)} like the smoother's curve, "
                f"got {Xv.shape}"
            )
        target = None
        if self._preserve == "length":
            target = _curve_length(Xv, self._closed)
        elif self._preserve == "area":
            target = _signed_area(Xv)
            if target == 0:
                raise CurveError("`X` encloses zero signed area; there is no area to preserve")
        ends = Xv[self._fixed].copy()
        for _ in range(n):  # time steps are sequential; each one is vectorised
            if self._method == "explicit":
                Xv = Xv - self._dt * (self._W @ Xv) / self._m[:, None]
                Xv[self._fixed] = ends
            elif self._solver is None:  # nothing moves
                break
            elif self._fixed.size:
                # free rows of (M + dt W) X = M X_old, with the fixed ends moved to the right
                rhs = self._m[1:-1, None] * Xv[1:-1]
                rhs[0] += self._dt * self._w[0] * ends[0]
                rhs[-1] += self._dt * self._w[-1] * ends[1]
                Xv = np.vstack([ends[:1], self._solver.solve(rhs), ends[1:]])
            else:
                Xv = self._solver.solve(self._m[:, None] * Xv)
            if target is not None:
                Xv = self._rescale(Xv, target)
        return Xv

    def _rescale(self, X: FloatArray, target: float) -> FloatArray:
        c = (self._m[:, None] * X).sum(axis=0) / self._m.sum()
        if self._preserve == "length":
            s = target / _curve_length(X, self._closed)
        else:
            a = _signed_area(X)
            if a * target <= 0:
                raise CurveError(
                    "the flow reversed the orientation of the curve (its signed area changed "
                    "sign), so its area cannot be restored; use a smaller dt"
                )
            s = np.sqrt(target / a)
        return c + s * (X - c)


def smooth_curve(
    P: ArrayLike,
    *,
    closed: bool = False,
    dt: float,
    steps: int = 1,
    method: Method = "implicit",
    weights: Weights = "uniform",
    ends: Ends = "fixed",
    preserve: Preserve | None = None,
) -> FloatArray:
    r"""Smooth a polyline by ``steps`` steps of Laplacian flow (one-off).

    .. math::

        \text{implicit:}\quad (M + \Delta t\, W) X^{n+1} = M X^n, \qquad
        \text{explicit:}\quad X^{n+1} = X^n - \Delta t\, M^{-1} W X^n

    Builds a :class:`CurveSmoother` and throws it away; see it for the
    options, the stability limit and the preservation method.

    Parameters
    ----------
    P : (k, d) array_like of float
        Points of the curve.
    closed : bool, default False
        Whether the last point joins the first.
    dt : float
        Time step, length squared.
    steps : int, default 1
        Number of steps.
    method : {"implicit", "explicit"}
        Backward or forward Euler.
    weights : {"uniform", "length"}
        Edge weights of the operator.
    ends : {"fixed", "free"}
        End condition of an open curve.
    preserve : {"length", "area"}, optional
        Quantity to keep by rescaling after each step.

    Returns
    -------
    X : (k, d) numpy.ndarray of float
        The smoothed points.

    Raises
    ------
    CurveError
        If ``P`` is malformed or has a zero-length edge.
    ParameterError
        As :class:`CurveSmoother` (including an explicit ``dt`` above the
        stability limit ``h^2 / 2``).

    See Also
    --------
    CurveSmoother : Reuse the factorisation across calls.

    Notes
    -----
    Thesis: Sec. 4.1.1, Algorithm 5, whose step ``gamma + dt L gamma``
    with ``L = (1/2) tridiag(1, -2, 1)`` is ``method="explicit"``,
    ``weights="uniform"`` with ``dt = dt_thesis * h^2 / 2``.

    References
    ----------
    .. [1] M. Desbrun, M. Meyer, P. Schröder, A. H. Barr. Implicit fairing of
           irregular meshes using diffusion and curvature flow. SIGGRAPH 1999.

    Examples
    --------
    The middle point of a bent open curve moves towards its neighbours; the
    ends stay:

    >>> smooth_curve([[0, 0], [1, 1], [2, 0]], dt=0.5).round(6).tolist()
    [[0.0, 0.0], [1.0, 0.666667], [2.0, 0.0]]
    """
    smoother = CurveSmoother(
        P, closed=closed, dt=dt, method=method, weights=weights, ends=ends, preserve=preserve
    )
    return smoother.step(P, steps=steps)
