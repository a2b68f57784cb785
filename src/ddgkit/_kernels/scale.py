"""Power-of-two scales and the near-degenerate threshold, shared by kernels and callers (internal).

Plain NumPy (no numba import), so :mod:`ddgkit._frame` and
:mod:`ddgkit.geometry.metric` take these definitions from here and the
kernel drivers need nothing outside ``_kernels``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["pow2_scale", "NEAR_DEGENERATE_RTOL"]


def pow2_scale(x: float) -> float:
    """The power of two nearest to ``x`` (1.0 for zero, negative or non-finite ``x``).

    The exponent is clamped to ``[-1022, 1023]``: both ``s`` and ``1 / s`` are
    then finite (the nearest power to ``x`` above ``2**1023.5`` would be
    ``2**1024``, which overflows to inf).
    """
    if not np.isfinite(x) or x <= 0:
        return 1.0
    k = int(np.round(np.log2(x)))
    return float(np.ldexp(1.0, min(max(k, -1022), 1023)))


#: a face is *near degenerate* when its least triangle-inequality slack is at most
#: this fraction of its longest side. Only such faces can fail the zero-area test of
#: ``ddgkit.geometry.metric.degenerate_mask`` (which needs a relative slack below
#: ~2.8e-12: twice the area is at least ``a * slack / sqrt(2)``), so the compiled
#: routes skip that test, and mollification, when no face is near degenerate
NEAR_DEGENERATE_RTOL = 1e-10
#: the faces handed to that test: slack at most this fraction of the longest side
#: (the 16 ulps cover the rounding of the slack, however it is summed)
NEAR_PREFILTER_RTOL = NEAR_DEGENERATE_RTOL + 16 * float(np.finfo(np.float64).eps)
