"""Compiled per-face geometry: unit-frame lengths, Heron areas, cotangents (internal).

Each kernel is the one route of its quantity in :mod:`ddgkit.geometry`; its
plain-NumPy formulation is the oracle in ``tests/_numpy_routes.py`` (numba
does not contract ``a * b + c`` into an FMA or reassociate without
``fastmath``, so results agree with it to a few ulps). Inputs are trusted: ``V`` (n, 3) float64,
``F`` (m, 3) int64, both C-contiguous; ``l`` (m, 3) float64; ``keep`` (m,)
bool.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit


@njit(cache=True)
def max_abs_side(V, F):
    """max |p_{k+2} - p_{k+1}| over every coordinate of every side (the scale probe)."""
    big = 0.0
    for f in range(F.shape[0]):
        i0 = F[f, 0]
        i1 = F[f, 1]
        i2 = F[f, 2]
        for d in range(3):
            x0 = V[i0, d]
            x1 = V[i1, d]
            x2 = V[i2, d]
            big = max(big, abs(x2 - x1), abs(x0 - x2), abs(x1 - x0))
    return big


@njit(cache=True)
def _side(V, i, j, s, scaled):
    d0 = V[j, 0] - V[i, 0]
    d1 = V[j, 1] - V[i, 1]
    d2 = V[j, 2] - V[i, 2]
    if scaled:
        d0 /= s
        d1 /= s
        d2 /= s
    sq = d0 * d0
    sq += d1 * d1
    sq += d2 * d2
    return math.sqrt(sq)


@njit(cache=True)
def side_lengths(V, F, s, l):
    """Fill ``l`` with side lengths in the frame scaled by ``s``; return the least slack.

    Side ``k`` is ``|p_{k+2} - p_{k+1}|`` computed as in
    :func:`ddgkit.geometry.metric._unit_scale_norms`; the slack of corner
    ``k`` is ``l_{k+1} + l_{k+2} - l_k`` (as in
    :func:`ddgkit.geometry.metric.mollification_delta`).
    """
    slack = np.inf
    scaled = s != 1.0
    for f in range(F.shape[0]):
        i0 = F[f, 0]
        i1 = F[f, 1]
        i2 = F[f, 2]
        a = _side(V, i1, i2, s, scaled)
        b = _side(V, i2, i0, s, scaled)
        c = _side(V, i0, i1, s, scaled)
        l[f, 0] = a
        l[f, 1] = b
        l[f, 2] = c
        slack = min(slack, b + c - a, c + a - b, a + b - c)
    return slack


@njit(cache=True)
def twice_area(x, y, z):
    """Kahan's Heron formula, as :func:`ddgkit.geometry.metric._twice_area_unit`."""
    lo = min(x, y)
    hi = max(x, y)
    a = max(hi, z)
    b = max(lo, min(hi, z))
    c = min(lo, z)
    prod = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c))
    return 0.5 * math.sqrt(max(prod, 0.0))


@njit(cache=True)
def vertex_corner_areas(l, keep, F, n, voronoi, out):
    """Add every face's corner areas (unit frame) onto ``out`` (n,), face by face.

    ``voronoi`` selects the mixed Voronoi split (Meyer et al. 2003), else a
    third of the face area per corner; the same arithmetic as
    :func:`ddgkit.geometry.areas._corner_areas` followed by ``np.bincount``
    (which sums in the same order).
    """
    ca = np.empty(3)
    for f in range(F.shape[0]):
        l0 = l[f, 0]
        l1 = l[f, 1]
        l2 = l[f, 2]
        tw = twice_area(l0, l1, l2)
        if not keep[f]:
            tw = 0.0
        A = 0.5 * tw
        if not voronoi:
            a3 = A / 3.0
            ca[0] = a3
            ca[1] = a3
            ca[2] = a3
        elif tw <= 0.0:
            ca[0] = 0.0
            ca[1] = 0.0
            ca[2] = 0.0
        else:
            q0 = l0 * l0
            q1 = l1 * l1
            q2 = l2 * l2
            t0 = q1 + q2 - q0
            t1 = q2 + q0 - q1
            t2 = q0 + q1 - q2
            if t0 < 0.0 or t1 < 0.0 or t2 < 0.0:
                q = 0.25 * A
                ca[0] = q * (2.0 if t0 < 0.0 else 1.0)
                ca[1] = q * (2.0 if t1 < 0.0 else 1.0)
                ca[2] = q * (2.0 if t2 < 0.0 else 1.0)
            else:
                c0 = q0 * t0
                c1 = q1 * t1
                c2 = q2 * t2
                den = 16.0 * tw
                ca[0] = (c1 + c2) / den
                ca[1] = (c2 + c0) / den
                ca[2] = (c0 + c1) / den
        for k in range(3):
            out[F[f, k]] += ca[k]


@njit(cache=True)
def max_abs_corner_sides(V, F):
    """max over faces of |p1 - p0| and |p2 - p0| per coordinate (the normals' scale probe)."""
    big = 0.0
    for f in range(F.shape[0]):
        i0 = F[f, 0]
        for k in (1, 2):
            i = F[f, k]
            for d in range(3):
                x = abs(V[i, d] - V[i0, d])
                if x > big:
                    big = x
    return big


@njit(cache=True)
def face_cross(V, F, s, C, big2):
    """``C = (p1 - p0) x (p2 - p0)`` and the squared longest side, in the frame scaled by ``s``.

    As :func:`ddgkit.geometry.normals._face_cross_unit` (same operations).
    """
    for f in range(F.shape[0]):
        i0 = F[f, 0]
        i1 = F[f, 1]
        i2 = F[f, 2]
        a0 = (V[i1, 0] - V[i0, 0]) / s
        a1 = (V[i1, 1] - V[i0, 1]) / s
        a2 = (V[i1, 2] - V[i0, 2]) / s
        b0 = (V[i2, 0] - V[i0, 0]) / s
        b1 = (V[i2, 1] - V[i0, 1]) / s
        b2 = (V[i2, 2] - V[i0, 2]) / s
        c0 = (V[i2, 0] - V[i1, 0]) / s
        c1 = (V[i2, 1] - V[i1, 1]) / s
        c2 = (V[i2, 2] - V[i1, 2]) / s
        C[f, 0] = a1 * b2 - a2 * b1
        C[f, 1] = a2 * b0 - a0 * b2
        C[f, 2] = a0 * b1 - a1 * b0
        aa = a0 * a0 + a1 * a1 + a2 * a2
        bb = b0 * b0 + b1 * b1 + b2 * b2
        cc = c0 * c0 + c1 * c1 + c2 * c2
        big2[f] = max(max(aa, bb), cc)


@njit(cache=True, inline="always")
def _nz(x):
    """``|x|``, or ``inf`` for zero (a least-nonzero reduction without branches)."""
    a = abs(x)
    return a if a > 0.0 else np.inf


#: faces per :func:`gather_corners` buffer in the kernels that read every face's corners
#: once (:func:`face_cross_probe`, ``topology.measure_faces``)
GATHER_CHUNK = 64


@njit(cache=True, inline="always")
def gather_corners(V, F, f0, k, buf):
    """Copy the corners of faces ``f0 : f0 + k`` to rows ``3 q, 3 q + 1, 3 q + 2`` of ``buf``.

    Loads only: once the positions outgrow the cache, many of these misses
    are in flight at once, where a loop that computes on each face as its
    corners arrive keeps only a few; the arithmetic then reads the buffer.
    """
    for q in range(k):
        f = f0 + q
        i0 = F[f, 0]
        i1 = F[f, 1]
        i2 = F[f, 2]
        for d in range(3):
            buf[3 * q, d] = V[i0, d]
            buf[3 * q + 1, d] = V[i1, d]
            buf[3 * q + 2, d] = V[i2, d]


@njit(cache=True, inline="always")
def _cross_probe_face(P, r0, r1, r2, C, big2, f, big, tiny, cmin):
    """One face of :func:`face_cross_probe` (corners: rows r0, r1, r2 of ``P``); probes updated."""
    x0, y0, z0 = P[r0, 0], P[r0, 1], P[r0, 2]
    x1, y1, z1 = P[r1, 0], P[r1, 1], P[r1, 2]
    x2, y2, z2 = P[r2, 0], P[r2, 1], P[r2, 2]
    a0 = x1 - x0
    a1 = y1 - y0
    a2 = z1 - z0
    b0 = x2 - x0
    b1 = y2 - y0
    b2 = z2 - z0
    c0 = x2 - x1
    c1 = y2 - y1
    c2 = z2 - z1
    # branch-free: selects, no jumps to mispredict
    big = max(big, max(max(abs(a0), abs(a1)), max(abs(a2), abs(b0))), max(abs(b1), abs(b2)))
    tiny = min(tiny, min(min(_nz(a0), _nz(a1)), min(_nz(a2), _nz(b0))))
    tiny = min(tiny, min(min(_nz(b1), _nz(b2)), min(_nz(c0), min(_nz(c1), _nz(c2)))))
    x = a1 * b2 - a2 * b1
    y = a2 * b0 - a0 * b2
    z = a0 * b1 - a1 * b0
    C[f, 0] = x
    C[f, 1] = y
    C[f, 2] = z
    cmin = min(cmin, min(_nz(x), min(_nz(y), _nz(z))))
    aa = a0 * a0 + a1 * a1 + a2 * a2
    bb = b0 * b0 + b1 * b1 + b2 * b2
    cc = c0 * c0 + c1 * c1 + c2 * c2
    big2[f] = max(max(aa, bb), cc)
    return big, tiny, cmin


@njit(cache=True)
def face_cross_probe(V, F, C, big2, chunk=GATHER_CHUNK):
    """:func:`face_cross` in the input's frame (``s = 1``), with the scale probe.

    One gather of the positions instead of two (:func:`max_abs_corner_sides`
    first). Returns ``(big, tiny, cmin)``: ``big`` is
    ``max_abs_corner_sides(V, F)`` (the same maximum of the same
    differences), ``tiny`` the least nonzero coordinate difference along any
    side, ``cmin`` the least nonzero ``|C|`` component (``inf`` if none).
    When every difference, product and ``C`` value stays normal in both
    frames (the caller checks), ``C / s**2`` and ``big2 / s**2`` are bitwise
    what :func:`face_cross` gives in the frame scaled by ``s``. ``chunk``:
    faces per :func:`gather_corners` buffer.
    """
    big = 0.0
    tiny = np.inf
    cmin = np.inf
    m = F.shape[0]
    b = np.empty((3 * chunk, 3))
    for f0 in range(0, m, chunk):
        k = min(chunk, m - f0)
        gather_corners(V, F, f0, k, b)
        for q in range(k):
            big, tiny, cmin = _cross_probe_face(
                b, 3 * q, 3 * q + 1, 3 * q + 2, C, big2, f0 + q, big, tiny, cmin
            )
    return big, tiny, cmin


@njit(cache=True, inline="always")
def _row_norm(X, i):
    """Row ``i`` of the (k, 3) array ``X`` and its Euclidean norm."""
    x = X[i, 0]
    y = X[i, 1]
    z = X[i, 2]
    return x, y, z, math.sqrt(x * x + y * y + z * z)


@njit(cache=True)
def unit_face_normals(C, big2, rtol):
    """Rows of ``C`` divided by their norms, in place; zero where ``|C_f| <= 2 rtol big2_f``.

    As ``geometry.normals._unit_rows(C, _zero_area_faces(C, big2))``. Returns
    the first zero-area face, or -1.
    """
    first = -1
    for f in range(C.shape[0]):
        x, y, z, nrm = _row_norm(C, f)
        zero = nrm <= 2 * rtol * big2[f]
        if zero and first < 0:
            first = f
        if zero or not nrm > 0.0:
            C[f, 0] = 0.0
            C[f, 1] = 0.0
            C[f, 2] = 0.0
        else:
            C[f, 0] = x / nrm
            C[f, 1] = y / nrm
            C[f, 2] = z / nrm
    return first


@njit(cache=True)
def area_normals_from_cross(C, big2, F, n, rtol, sum_rtol, out):
    """Sum ``A_f n_f`` onto the vertices and normalise the rows of ``out`` (n, 3).

    ``A_f = |C_f| / 2``, ``n_f = C_f / |C_f|``; a face with
    ``|C_f| <= 2 rtol big2_f`` (zero area) contributes nothing. A vertex row
    whose norm is at most ``sum_rtol`` times the sum of its terms' norms
    (``sum_f A_f``: the terms cancel to rounding) is set to zero. Returns
    the first zero-area face, or -1.
    """
    first = -1
    total = np.zeros(n)
    for f in range(F.shape[0]):
        x, y, z, nrm = _row_norm(C, f)
        if nrm <= 2 * rtol * big2[f] or not nrm > 0.0:
            if first < 0 and nrm <= 2 * rtol * big2[f]:
                first = f
            continue
        A = 0.5 * nrm
        wx = A * (x / nrm)
        wy = A * (y / nrm)
        wz = A * (z / nrm)
        for k in range(3):
            v = F[f, k]
            out[v, 0] += wx
            out[v, 1] += wy
            out[v, 2] += wz
            total[v] += A
    for v in range(n):
        x, y, z, nrm = _row_norm(out, v)
        if nrm > sum_rtol * total[v] and nrm > 0.0:
            out[v, 0] = x / nrm
            out[v, 1] = y / nrm
            out[v, 2] = z / nrm
        else:
            out[v, 0] = 0.0
            out[v, 1] = 0.0
            out[v, 2] = 0.0
    return first


@njit(cache=True)
def hat_gradients(l, G, area):
    """Hat-function gradients and face areas from side lengths, one pass.

    As :func:`ddgkit.operators.fem.hat_gradients_intrinsic` (bitwise): the
    face laid out as ``(0, 0), (l2, 0), (x2, y2)``; ``G`` (m, 3, 2) and ``area``
    (m,) are written, zeros in ``G`` where the area or ``l2`` is zero.
    """
    for f in range(l.shape[0]):
        l0 = l[f, 0]
        l1 = l[f, 1]
        l2 = l[f, 2]
        tw = twice_area(l0, l1, l2)
        area[f] = 0.5 * tw
        if tw > 0 and l2 > 0:
            x2 = (l2 * l2 + l1 * l1 - l0 * l0) / (2.0 * l2)
            y2 = tw / l2
            G[f, 0, 0] = -y2 / tw
            G[f, 0, 1] = (x2 - l2) / tw
            G[f, 1, 0] = -(0.0 - y2) / tw
            G[f, 1, 1] = (0.0 - x2) / tw
            G[f, 2, 0] = -0.0 / tw
            G[f, 2, 1] = l2 / tw
        else:
            for k in range(3):
                G[f, k, 0] = 0.0
                G[f, k, 1] = 0.0


@njit(cache=True)
def heat_poisson_rhs(u, F, G, area, n, tiny):
    """Right-hand side ``-div X`` of the heat method's Poisson step, fused.

    ``X_f = -grad u / |grad u|`` per face (zero where ``|grad u| <= tiny``),
    with ``G`` (m, 3, 2) the hat-function gradients in each face's planar
    layout and ``area`` (m,) the face areas; ``div`` is the integrated
    divergence ``(div X)_i = -sum_f A_f grad(phi_i)|_f . X_f`` of
    :func:`ddgkit.operators.fem.divergence_operator_intrinsic`.
    """
    out = np.zeros(n)
    for f in range(F.shape[0]):
        a = u[F[f, 0]]
        b = u[F[f, 1]]
        c = u[F[f, 2]]
        gx = a * G[f, 0, 0] + b * G[f, 1, 0] + c * G[f, 2, 0]
        gy = a * G[f, 0, 1] + b * G[f, 1, 1] + c * G[f, 2, 1]
        nrm = math.sqrt(gx * gx + gy * gy)
        if nrm > tiny:
            xx = -gx / nrm
            xy = -gy / nrm
        else:
            xx = 0.0
            xy = 0.0
        A = area[f]
        for k in range(3):
            # -(div X)_i = +A_f grad(phi_i) . X_f
            out[F[f, k]] += A * (G[f, k, 0] * xx + G[f, k, 1] * xy)
    return out


@njit(cache=True, inline="always")
def _face_cot(l, f, kept, out):
    """The three corner cotangents of face ``f``; zero unless ``kept`` and of nonzero area."""
    l0 = l[f, 0]
    l1 = l[f, 1]
    l2 = l[f, 2]
    tw = 2.0 * twice_area(l0, l1, l2)
    q0 = l0 * l0
    q1 = l1 * l1
    q2 = l2 * l2
    if kept and tw > 0:
        out[f, 0] = (q1 + q2 - q0) / tw
        out[f, 1] = (q2 + q0 - q1) / tw
        out[f, 2] = (q0 + q1 - q2) / tw
    else:
        out[f, 0] = 0.0
        out[f, 1] = 0.0
        out[f, 2] = 0.0


@njit(cache=True)
def unit_cot(l, out):
    """Corner cotangents, zero on zero-area faces, as the intrinsic Delaunay ``_unit_cot``."""
    for f in range(l.shape[0]):
        _face_cot(l, f, True, out)


@njit(cache=True)
def corner_cot(l, keep, out):
    """Corner cotangents of ``geometry.cotan._cotangents``: zero on dropped or zero-area faces."""
    for f in range(l.shape[0]):
        _face_cot(l, f, keep[f], out)


@njit(cache=True)
def edge_max_abs_difference(V, E, sel):
    """Largest ``|V[E[e, 1], d] - V[E[e, 0], d]|`` over the edges ``sel`` (the bending scale)."""
    big = 0.0
    for e in sel:
        for d in range(3):
            big = max(big, abs(V[E[e, 1], d] - V[E[e, 0], d]))
    return big


@njit(cache=True)
def bending_sin_cos(V, E, sel, plus, minus, N, s, sin, cos):
    """``(sin, cos)`` of the bending angle of the edges ``sel``, as ``geometry.angles._bending``.

    The edge direction in the power-of-two frame ``s``, the normals ``N`` of
    the faces on its two sides; ``np.cross`` and ``normals._dot3``'s order of
    operations as the NumPy oracle. A zero-length
    edge or a zero normal gives ``(0, 1)``.
    """
    for q in range(sel.shape[0]):
        e = sel[q]
        i0 = E[e, 0]
        i1 = E[e, 1]
        d0 = (V[i1, 0] - V[i0, 0]) / s
        d1 = (V[i1, 1] - V[i0, 1]) / s
        d2 = (V[i1, 2] - V[i0, 2]) / s
        nrm = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        f = plus[q]
        g = minus[q]
        ax, ay, az = N[f, 0], N[f, 1], N[f, 2]
        bx, by, bz = N[g, 0], N[g, 1], N[g, 2]
        if not nrm > 0 or (ax == 0 and ay == 0 and az == 0) or (bx == 0 and by == 0 and bz == 0):
            sin[e] = 0.0
            cos[e] = 1.0
            continue
        cx = ay * bz - az * by
        cy = az * bx - ax * bz
        cz = ax * by - ay * bx
        sin[e] = cx * (d0 / nrm) + cy * (d1 / nrm) + cz * (d2 / nrm)
        cos[e] = ax * bx + ay * by + az * bz


@njit(cache=True)
def cotan_laplace_positions(V, F, cot, plus, minus):
    """``W @ V`` from edge differences, as two sums ``plus - minus``.

    For the edge opposite corner ``k`` of face ``f`` (from corner ``a = k + 1``
    to ``b = k + 2``), ``w = (0.5 cot_k) (p_a - p_b)`` is added to
    ``plus[a]`` and to ``minus[b]``, faces and corners in order: the two
    ``np.bincount`` sums of :func:`ddgkit.geometry.normals._cotan_laplace_positions`
    term by term, so ``plus - minus`` is its result bitwise.
    """
    for f in range(F.shape[0]):
        for k in range(3):
            a = F[f, (k + 1) % 3]
            b = F[f, (k + 2) % 3]
            h = 0.5 * cot[f, k]
            for d in range(3):
                w = h * (V[a, d] - V[b, d])
                plus[a, d] += w
                minus[b, d] += w


# atan(t) = t + t z P(z) / Q(z), z = t^2, |t| <= tan(pi / 8): the rational
# approximation of Cephes' atan (S. L. Moshier)
_P0, _P1, _P2, _P3, _P4 = (
    -8.750608600031904122785e-1,
    -1.615753718733365076637e1,
    -7.500855792314704667340e1,
    -1.228866684490136173410e2,
    -6.485021904942025371773e1,
)
_Q0, _Q1, _Q2, _Q3, _Q4 = (
    2.485846490142306297962e1,
    1.650270098316988542046e2,
    4.328810604912902668951e2,
    4.853903996359136964868e2,
    1.945506571482613964425e2,
)
_TAN_3PI_8 = 2.41421356237309504880
_PI_2 = 1.57079632679489661923
_PI_4 = 7.85398163397448309616e-1
_PI_2_LOW = 6.123233995736765886130e-17  # pi / 2 - _PI_2


@njit(cache=True, error_model="numpy")
def atan_first_quadrant(y, x, k):
    """``x[:k] = atan2(y[:k], x[:k])`` in place for ``y, x >= 0`` (finite), within 1 ulp.

    The corner angles' ``atan2`` of two non-negative numbers, written
    branch-free so that the loop vectorises: the C library's ``atan2``
    (``math.atan2``) is a scalar call, and on CPUs without AVX-512 it made
    the angle defect about 1.5 times slower. With ``u = y / x`` the argument
    is reduced to ``|t| <= tan(pi / 8)``: ``t = -x / y`` plus ``pi / 2`` where
    ``u > tan(3 pi / 8)``, ``t = (y - x) / (y + x)`` plus ``pi / 4`` where
    ``u > 0.66``, else ``t = u``; then the rational approximation above, the
    low part of ``pi / 2`` (or half of it) added before the high part.
    ``atan2(0, 0) = 0`` as NumPy's. ``error_model="numpy"`` keeps the loop
    free of zero-divisor branches.
    """
    for i in range(k):
        yi = y[i]
        xi = x[i]
        big = yi > _TAN_3PI_8 * xi
        mid = yi > 0.66 * xi
        zero = (xi == 0.0) & (yi == 0.0)
        num = -xi if big else ((yi - xi) if mid else yi)
        den = yi if big else ((yi + xi) if mid else (1.0 if zero else xi))
        base = _PI_2 if big else (_PI_4 if mid else 0.0)
        low = _PI_2_LOW if big else (0.5 * _PI_2_LOW if mid else 0.0)
        t = num / den
        z = t * t
        p = (((_P0 * z + _P1) * z + _P2) * z + _P3) * z + _P4
        q = ((((z + _Q0) * z + _Q1) * z + _Q2) * z + _Q3) * z + _Q4
        x[i] = base + ((t * (z * p / q) + t) + low)
