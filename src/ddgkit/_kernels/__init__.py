"""Compiled (numba) kernels for the hot loops of ddgkit (internal).

This package's ``__init__`` imports no numba: the kernel modules
(:mod:`.geometry`, :mod:`.assembly`, ...) do, and the public functions import
them lazily, only for meshes with at least :data:`MIN_FACES` faces. Smaller
meshes take the vectorised NumPy route, so small scripts, the CLI and the
test-suite never pay numba's import and cache-load time (about 0.5 s). Both
routes compute the same per-face values bitwise; sums over faces may differ
in the last bits (summation order).

Cost of compiling: every kernel is compiled with ``cache=True``. With an empty
numba cache the first large-mesh call of each operation compiles its kernels
(measured here, two busy cores: 4-6 s for the cotan Laplacian, angle defect,
half-edges or the heat method, about 27 s for all of them, once per install);
with a warm cache a fresh process pays numba's import (about 0.75 s) plus
20-100 ms of cache loading per operation.
"""

from __future__ import annotations

import numpy as np

__all__ = ["MIN_FACES", "use_kernels", "metric"]

#: meshes with fewer faces use the NumPy route (numba's import costs more than it saves)
MIN_FACES = 20_000


def use_kernels(n_faces: int) -> bool:
    """Whether to run the compiled kernels for a mesh of ``n_faces`` triangles."""
    return n_faces >= MIN_FACES


def metric(V, F, degenerate: str):
    """Compiled equivalent of :func:`ddgkit.geometry.metric._metric` (bitwise equal).

    ``V``, ``F`` validated; ``degenerate`` already checked. The lengths and the
    least triangle-inequality slack come from one pass; the policy (mollify /
    raise / drop) is the NumPy code.
    """
    from ..geometry.metric import Metric, _apply_policy, _delta, _pow2_scale
    from . import geometry as g
    from . import topology as t

    m = F.shape[0]
    if m == 0:
        return Metric(np.zeros((0, 3)), 1.0, np.ones(0, dtype=bool))
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    if degenerate == "mollify" and m >= t.STORED_LENGTHS_MIN_FACES:
        # large meshes: one gather of the positions instead of two (the scale probe
        # and the lengths), the lengths scaled afterwards, exactly (topology.scaled_policy)
        l = np.empty((m, 3))
        big, tiny, slack, _ = t.measure_faces(
            V, F, l, np.zeros(1, dtype=np.int32), np.zeros(1, dtype=np.bool_), False
        )
        policy = t.scaled_policy(l, big, tiny, slack)
        if policy is not None:
            inv, delta = policy
            l *= inv  # a power of two: exact
            if delta > 0:
                l = l + delta
            return Metric(l, 1.0 / inv, np.ones(m, dtype=bool))
    s = _pow2_scale(g.max_abs_side(V, F))
    l = np.empty((m, 3))
    slack = g.side_lengths(V, F, s, l)
    if degenerate == "mollify":
        delta = _delta(float(np.mean(l)), float(slack))
        if delta > 0:
            l = l + delta
        return Metric(l, s, np.ones(m, dtype=bool))
    l, keep = _apply_policy(l, degenerate)
    return Metric(l, s, keep)


def cotan_matrix(met, F, n: int):
    """Compiled :func:`ddgkit.operators.laplacian._assemble_cotan` of ``_cotangents(met)``."""
    from . import assembly as a

    F = np.ascontiguousarray(F, dtype=np.int64)
    off = np.empty((F.shape[0], 3))
    diag = np.zeros(n)
    a.cotan_weights(met.lengths, met.keep, F, n, off, diag)
    return a.symmetric_csr(F, off, diag, n)


def diag_csr(x):
    """``diags_array(x, format="csr")`` (zeros not stored, int32 indices), built directly."""
    import scipy.sparse as sp

    k = x.shape[0]
    it = np.int32 if k < 2**31 - 1 else np.int64
    nz = x != 0
    if nz.all():
        idx = np.arange(k, dtype=it)
        indptr = np.arange(k + 1, dtype=it)
        data = np.array(x, dtype=np.float64)
    else:
        idx = np.flatnonzero(nz).astype(it)
        indptr = np.zeros(k + 1, dtype=it)
        np.cumsum(nz, out=indptr[1:])
        data = x[nz].astype(np.float64)
    A = sp.csr_array((data, idx, indptr), shape=(k, k), copy=False)
    A.has_sorted_indices = True
    A.has_canonical_format = True
    return A


def face_cross_unit(V, F):
    """Compiled ``(C, s, big2)`` of :func:`ddgkit.geometry.normals._face_cross_unit` (bitwise).

    The cross products are computed in the input's frame and scaled by the
    exact ``1 / s**2`` where nothing is near under- or overflow (bitwise the
    scaled frame's), else measured again in the scaled frame.
    """
    from ..geometry.metric import _pow2_scale
    from . import geometry as g

    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    m = F.shape[0]
    C = np.empty((m, 3))
    big2 = np.empty(m)
    if m == 0:
        return C, 1.0, big2
    big, tiny, cmin = g.face_cross_probe(V, F, C, big2)
    s = _pow2_scale(big)
    lo = 2.0**-1022 * max(1.0, s * s)  # normal in both frames
    if 2.0**-510 <= s <= 2.0**510 and big <= 2.0**510 and tiny * tiny >= lo and cmin >= lo:
        inv2 = (1.0 / s) * (1.0 / s)
        C *= inv2
        big2 *= inv2
    else:
        g.face_cross(V, F, s, C, big2)
    return C, s, big2


def area_vertex_normals(V, F, n: int):
    """Compiled unit area-weighted vertex normals; returns ``(N, first_zero_face)``."""
    from ..geometry.metric import _ZERO_AREA_RTOL
    from . import geometry as g

    F = np.ascontiguousarray(F, dtype=np.int64)
    out = np.zeros((n, 3))
    if F.shape[0] == 0:
        return out, -1
    C, _, big2 = face_cross_unit(V, F)
    first = g.area_normals_from_cross(C, big2, F, n, _ZERO_AREA_RTOL, out)
    return out, int(first)


def face_normals(V, F):
    """Compiled unit face normals (zero on zero-area faces); ``(N, first_zero_face)``."""
    from ..geometry.metric import _ZERO_AREA_RTOL
    from . import geometry as g

    C, _, big2 = face_cross_unit(V, F)
    first = g.unit_face_normals(C, big2, _ZERO_AREA_RTOL)
    return C, int(first)
