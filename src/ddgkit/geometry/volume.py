r"""The signed volume enclosed by a closed triangle mesh.

.. math:: \mathrm{vol} = \frac16 \sum_{f=(i,j,k)} x_i \cdot (x_j \times x_k),

summed in an exactly rescaled frame relative to a vertex of the mesh, so that
it neither overflows nor loses digits far from the origin. O(m).
"""

from __future__ import annotations

import math

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_mesh, mesh_function
from ..errors import DDGError

__all__ = ["enclosed_volume"]


def _volume_frexp(V: FloatArray, F: IndexArray) -> tuple[float, int]:
    """Signed volume as ``(v, e)`` with volume ``v * 2**(3 e)``, free of over/underflow.

    The corners are scaled by an exact power of two to magnitude below one and
    taken relative to the first corner (exact on meshes far from the origin
    whose coordinate differences are representable), so the result depends
    neither on the units nor on the position of the mesh.
    """
    if F.shape[0] == 0:
        return 0.0, 0
    P = V[F]
    amax = float(np.abs(P).max())
    if amax == 0.0:
        return 0.0, 0
    e = int(np.frexp(amax)[1])
    Q = np.ldexp(P, -e)
    Q = Q - Q[0, 0]
    return float(np.einsum("ij,ij->i", Q[:, 0], np.cross(Q[:, 1], Q[:, 2])).sum() / 6.0), e


@mesh_function
def enclosed_volume(V: ArrayLike, F: ArrayLike) -> float:
    r"""Signed volume enclosed by a closed, consistently oriented mesh.

    .. math:: \mathrm{vol} = \frac16 \sum_{f=(i,j,k)} x_i \cdot (x_j \times x_k),

    positive when the faces are oriented outward (counter-clockwise seen
    from outside).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles of a closed mesh.

    Returns
    -------
    volume : float
        In units of length cubed. The sum is taken in an exactly rescaled
        frame relative to a vertex of the mesh (the first corner of face 0), so
        it neither overflows nor loses digits far from the origin. On an open
        mesh the sum depends on that reference point and is not a volume (no
        check is made here). Cost O(m).

    Raises
    ------
    MeshError
        If the mesh is malformed.
    DDGError
        If the volume is too large for float64 (e.g. coordinates near 1e150).

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    >>> F = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    >>> round(enclosed_volume(V, F), 12)
    0.166666666667
    """
    Vv, Ff = as_mesh(V, F)
    v, e = _volume_frexp(Vv, Ff)
    try:
        return math.ldexp(v, 3 * e)
    except OverflowError:
        raise DDGError(
            f"the enclosed volume {v:.6g} x 2^{3 * e} exceeds the float64 range; "
            "rescale the mesh (e.g. divide V by a power of two) first"
        ) from None
