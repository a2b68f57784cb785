"""Compiled per-face geometry: unit-frame lengths, Heron areas, cotangents (internal).

Every kernel reproduces the floating-point operations of the NumPy route in
:mod:`ddgkit.geometry.metric`, :mod:`ddgkit.geometry.cotan` and
:mod:`ddgkit.geometry.areas` in the same order, so per-face results are
bitwise equal to it (numba does not contract ``a * b + c`` into an FMA or
reassociate without ``fastmath``). Inputs are trusted: ``V`` (n, 3) float64,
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
        for k in range(3):
            i = F[f, (k + 1) % 3]
            j = F[f, (k + 2) % 3]
            for d in range(3):
                x = abs(V[j, d] - V[i, d])
                if x > big:
                    big = x
    return big


@njit(cache=True)
def side_lengths(V, F, s, l):
    """Fill ``l`` with side lengths in the frame scaled by ``s``; return the least slack.

    The slack of corner ``k`` is ``l_{k+1} + l_{k+2} - l_k`` (as in
    :func:`ddgkit.geometry.metric.mollification_delta`).
    """
    slack = np.inf
    for f in range(F.shape[0]):
        for k in range(3):
            i = F[f, (k + 1) % 3]
            j = F[f, (k + 2) % 3]
            d0 = V[j, 0] - V[i, 0]
            d1 = V[j, 1] - V[i, 1]
            d2 = V[j, 2] - V[i, 2]
            if s != 1.0:
                d0 /= s
                d1 /= s
                d2 /= s
            sq = d0 * d0
            sq += d1 * d1
            sq += d2 * d2
            l[f, k] = math.sqrt(sq)
        for k in range(3):
            x = l[f, (k + 1) % 3] + l[f, (k + 2) % 3] - l[f, k]
            if x < slack:
                slack = x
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
