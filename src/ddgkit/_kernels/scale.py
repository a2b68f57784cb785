"""Power-of-two scales and the mollification increment, shared by kernels and callers (internal).

Plain NumPy (no numba import), so :mod:`ddgkit._frame` and
:mod:`ddgkit.geometry.metric` take these definitions from here and the
kernel drivers need nothing outside ``_kernels``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["pow2_scale", "mollification_increment"]


def pow2_scale(x: float) -> float:
    """The power of two nearest to ``x`` (1.0 for zero, negative or non-finite ``x``)."""
    if not np.isfinite(x) or x <= 0:
        return 1.0
    return float(2.0 ** np.round(np.log2(x)))


def mollification_increment(mean: float, lowest: float, factor: float) -> float:
    """``max(0, factor * mean - lowest)``: intrinsic mollification's ``delta``.

    From the mean length and the least triangle-inequality slack; ``factor``
    is the caller's policy (``ddgkit.geometry.metric.DEFAULT_MOLLIFY_FACTOR``).
    """
    return float(max(0.0, factor * mean - lowest))
