"""Exact power-of-two scaling into a unit-size frame (shared by every module).

Dividing coordinates by a power of two changes no bit of their mantissas, so
a computation done in a frame where the mesh has size about 1 gives the same
relative geometry as on the input, while no squared length can overflow
(1e300) or underflow (1e-300). Results are scaled back by the right power of
the scale at the end. :mod:`ddgkit.geometry.metric` uses :func:`pow2_scale` on
edge lengths; the geodesic, heat and embedding checks use :func:`unit_frame`
on positions.
"""

from __future__ import annotations

import numpy as np

from ._kernels.scale import pow2_scale
from ._typing import FloatArray, IndexArray
from .errors import MeshError

__all__: list[str] = []  # private helpers


def column_extremes(X: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(X.min(axis=0), X.max(axis=0))`` of an ``(n, d)`` array, column by column.

    The same values (NaN propagates as there), but each column is reduced as
    one strided vector, O(n d): NumPy's ``axis=0`` reduction of a C-ordered
    ``(n, 3)`` array runs an inner loop of length 3 and is many times slower
    (figures in ``benchmarks/README.md``).
    """
    if X.shape[0] == 0:  # as NumPy: a zero-size reduction has no identity
        return X.min(axis=0), X.max(axis=0)
    cols = range(X.shape[1])
    lo = np.array([X[:, j].min() for j in cols], dtype=X.dtype)
    hi = np.array([X[:, j].max() for j in cols], dtype=X.dtype)
    return lo, hi


def unit_frame(
    V: FloatArray, F: IndexArray, *, center: bool = False
) -> tuple[FloatArray, float]:
    """``((V - c) / s, s)``: positions in a unit-size frame, ``s`` an exact power of two.

    ``s`` is a power of two near the extent of the vertices that faces use
    (the extent is taken from halved coordinates, so it cannot overflow).
    With ``center`` the frame is also centred on the middle of their bounding
    box (for translation-invariant tests far from the origin); otherwise
    ``c = 0`` and the frame is an exact rescaling. No faces give ``s = 1``
    and no centring; used vertices that all coincide give ``s = 1``, centred
    (at 0) with ``center``. Past an extent of ``2**1022`` (coordinates near
    1e308), ``s = 2**1023``.
    """
    if F.shape[0] == 0 or V.shape[0] == 0:
        return V, 1.0
    used = np.zeros(V.shape[0], dtype=bool)
    used[F.ravel()] = True  # the vertices faces use (cheaper than np.unique's sort)
    # exact halving: the extent cannot overflow
    lo, hi = column_extremes(V if used.all() else V[used])
    lo, hi = lo * 0.5, hi * 0.5
    ext = float(np.max(hi - lo))
    if not (np.isfinite(ext) and ext > 0):
        if center and np.isfinite(ext):  # every used vertex at one point: it goes to 0
            with np.errstate(over="ignore"):  # (unused rows are never read)
                return V - (lo + hi), 1.0
        return V, 1.0
    if ext >= 2.0**1022:
        # near the float64 limit: 2 * pow2_scale(ext) would be inf, and so might
        # V - c; take s = 2**1023 and centre the halved (exact) coordinates
        s = 2.0**1023
        if center:
            return (V * 0.5 - 0.5 * (lo + hi)) / 2.0**1022, s
        return V / s, s
    s = 2.0 * pow2_scale(ext)
    out = V - (lo + hi) if center else V
    if s == 1.0:
        return (out.copy() if center else out), 1.0
    return out / s, s


def scale_back(d: FloatArray, s: float, what: str = "distances") -> FloatArray:
    """``d * s``, in place, for lengths ``d`` measured in a :func:`unit_frame` of scale ``s``.

    ``+inf`` entries (unreachable vertices) stay ``+inf``; a finite entry
    whose physical value overflows float64 raises :class:`MeshError` naming
    the vertex rather than turn into inf (ddgkit never returns NaN or inf
    silently). O(n).
    """
    if s == 1.0:
        return d
    finite = np.isfinite(d)
    with np.errstate(over="ignore"):
        d *= s
    over = finite & np.isinf(d)
    if over.any():
        v = int(np.flatnonzero(over)[0])
        raise MeshError(
            f"{what} of this mesh overflow float64 (at vertex {v}); rescale the "
            "coordinates towards 1",
            vertex=v,
        )
    return d
