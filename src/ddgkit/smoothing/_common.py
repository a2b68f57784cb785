"""Helpers of the smoothing package: the rows no face uses, field validation, volume."""

from __future__ import annotations

import math

import numpy as np

from .._typing import ArrayLike, BoolArray, FloatArray, IndexArray
from .._validate import as_vertex_values
from ..errors import DDGError, MeshError, ParameterError
from ..geometry.volume import enclosed_volume
from ..mesh.edges import edge_topology


def _signed_volume(V: FloatArray, F: IndexArray) -> float:
    """Enclosed volume; ``inf`` where it is not representable (no rescale is then made)."""
    try:
        return enclosed_volume(V, F)
    except DDGError:  # overflows float64, or the flow diverged to non-finite positions
        return math.inf


def _require_closed(F: IndexArray, n: int, what: str) -> None:
    counts = edge_topology(F, n_vertices=n).edge_face_count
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
    fin = np.isfinite(u) if u.ndim == 1 else np.isfinite(u).all(axis=1)
    bad: BoolArray = np.logical_not(fin)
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
