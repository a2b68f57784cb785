"""Meshes shipped with ddgkit.

``spot.obj`` is Keenan Crane's cow "Spot" (public domain, CC0 1.0): a clean,
closed, genus-0 triangle mesh with 2,930 vertices and 5,856 faces.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from .._typing import FloatArray, IndexArray
from ..io.obj import read_obj

__all__ = ["load_spot", "spot_path"]


def spot_path() -> Path:
    r"""Path of the shipped ``spot.obj`` file.

    The file is package data, so the path points inside the installed
    package; treat it as read-only. Its mesh satisfies

    .. math::

        n - e + m = 2930 - 8784 + 5856 = 2 = \chi(S^2).

    Returns
    -------
    path : pathlib.Path
        An existing file.

    See Also
    --------
    load_spot : The mesh itself.

    Notes
    -----
    Spot by Keenan Crane, released under CC0 1.0 (public domain).

    References
    ----------
    .. [1] K. Crane, U. Pinkall, P. Schröder. Robust fairing via conformal
           curvature flow. ACM Transactions on Graphics 32(4), 2013.

    Examples
    --------
    >>> spot_path().name
    'spot.obj'
    """
    return Path(str(files(__name__).joinpath("spot.obj")))


def load_spot() -> tuple[FloatArray, IndexArray]:
    r"""Vertices and triangles of Spot, the shipped closed genus-0 cow mesh.

    Spot is a closed, orientable, genus-0 surface, so its Euler characteristic
    is

    .. math::

        \chi = n - e + m = 2.

    Returns
    -------
    V : (2930, 3) numpy.ndarray of float64
        Vertex positions (the model fits in a box of about 0.94 x 1.69 x 1.72).
    F : (5856, 3) numpy.ndarray of int64
        Triangles, consistently oriented with outward normals.

    See Also
    --------
    spot_path : Where the file is.
    read_obj : The reader used.

    Notes
    -----
    Spot by Keenan Crane, released under CC0 1.0 (public domain). A fresh
    copy is read on every call, so callers may modify the arrays.

    References
    ----------
    .. [1] K. Crane, U. Pinkall, P. Schröder. Robust fairing via conformal
           curvature flow. ACM Transactions on Graphics 32(4), 2013.

    Examples
    --------
    >>> V, F = load_spot()
    >>> V.shape, F.shape
    ((2930, 3), (5856, 3))
    """
    return read_obj(spot_path())
