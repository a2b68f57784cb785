"""``atan2(y, x)`` for ``y, x >= 0`` (the corner angles' arguments), vectorisable.

The corner angles of a triangle (:func:`ddgkit.corner_angles`, the angle
defect) take ``atan2(4 A, numerator)`` of two non-negative numbers. NumPy's
``arctan2`` is a SIMD loop only on CPUs with AVX-512; elsewhere (measured on
an AMD Zen 3) it costs 18-27 ns per element, a third of the angle defect's
time. This is the first-quadrant case written branch-free, so that the
compiled kernel (:func:`ddgkit._kernels.geometry.atan_first_quadrant`)
vectorises (2.3 ns per element there), and in NumPy with the same operations
in the same order, so that both routes give the same bits.

Method (Cephes ``atan``, S. L. Moshier): with ``u = y / x``, the argument is
reduced to ``|t| <= tan(pi / 8)``: ``t = -x / y`` and ``pi / 2`` added where
``u > tan(3 pi / 8)``, ``t = (y - x) / (y + x)`` and ``pi / 4`` added where
``u > 0.66``, else ``t = u``; then ``atan(t) = t + t z P(z) / Q(z)``,
``z = t^2``, a rational approximation of degree 4 / 5, and the low part of
``pi / 2`` (or half of it) is added before the high part. Within 1 ulp of
NumPy's ``arctan2`` (differing in the last bit for about 8 % of random
arguments; tested); ``atan2(0, 0) = 0`` as NumPy's.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray

P0, P1, P2, P3, P4 = (
    -8.750608600031904122785e-1,
    -1.615753718733365076637e1,
    -7.500855792314704667340e1,
    -1.228866684490136173410e2,
    -6.485021904942025371773e1,
)
Q0, Q1, Q2, Q3, Q4 = (
    2.485846490142306297962e1,
    1.650270098316988542046e2,
    4.328810604912902668951e2,
    4.853903996359136964868e2,
    1.945506571482613964425e2,
)
TAN_3PI_8 = 2.41421356237309504880
PI_2 = 1.57079632679489661923
PI_4 = 7.85398163397448309616e-1
PI_2_LOW = 6.123233995736765886130e-17  # pi / 2 - PI_2


def atan_first_quadrant(y: FloatArray, x: FloatArray) -> FloatArray:
    """``atan2(y, x)`` elementwise for arrays ``y, x >= 0`` (finite); see the module notes."""
    big = y > TAN_3PI_8 * x
    mid = y > 0.66 * x
    zero = (x == 0.0) & (y == 0.0)
    num = np.where(big, -x, np.where(mid, y - x, y))
    den = np.where(big, y, np.where(mid, y + x, np.where(zero, 1.0, x)))
    base = np.where(big, PI_2, np.where(mid, PI_4, 0.0))
    low = np.where(big, PI_2_LOW, np.where(mid, 0.5 * PI_2_LOW, 0.0))
    t = num / den
    z = t * t
    p = (((P0 * z + P1) * z + P2) * z + P3) * z + P4
    q = ((((z + Q0) * z + Q1) * z + Q2) * z + Q3) * z + Q4
    return base + ((t * (z * p / q) + t) + low)
