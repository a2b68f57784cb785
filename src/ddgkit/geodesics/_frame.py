"""A unit-size frame for distance computations (exact power-of-two scaling).

Distances are 1-homogeneous in the coordinates. Dividing the positions by an
exact power of two ``s`` close to the mesh's extent changes no bit of the
relative geometry, keeps every squared length far from overflow and underflow
(meshes of size 1e-300 to 1e300), and the distances are multiplied by ``s``
at the end.
"""

from __future__ import annotations

import numpy as np

from .._typing import FloatArray, IndexArray
from ..geometry.metric import _pow2_scale


def _unit_frame(V: FloatArray, F: IndexArray) -> tuple[FloatArray, float]:
    """``(V / s, s)`` with ``s`` a power of two near the extent of the used vertices."""
    if F.shape[0] == 0 or V.shape[0] == 0:
        return V, 1.0
    half = V[np.unique(F)] * 0.5  # halved (exact): the extent cannot overflow
    ext = float(np.max(half.max(axis=0) - half.min(axis=0)))
    if not (np.isfinite(ext) and ext > 0):  # coincident vertices: nothing to scale
        return V, 1.0
    s = 2.0 * _pow2_scale(ext)
    if s == 1.0:
        return V, 1.0
    return V / s, s
