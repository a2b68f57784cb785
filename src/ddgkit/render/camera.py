"""Named views and orthographic framing for the renderer.

Camera frame: screen ``x`` to the right, screen ``y`` up, and ``z`` towards the
viewer, so a larger camera ``z`` is nearer. Meshes are assumed ``y``-up (as are
spot, the Stanford bunny and most scanned models): ``"front"`` looks along
``-z`` from the ``+z`` side, ``"side"`` looks along ``-x`` from the ``+x``
side, ``"top"`` looks down ``-y`` with ``-z`` up on screen, and ``"iso"`` is
the front view turned 45 degrees about ``y`` and tipped 30 degrees down.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .._typing import FloatArray
from ..errors import ParameterError

__all__ = ["VIEWS", "view_rotation", "parse_views"]

#: (azimuth, elevation) in degrees for each named view
VIEWS: dict[str, tuple[float, float]] = {
    "front": (0.0, 0.0),
    "back": (180.0, 0.0),
    "side": (90.0, 0.0),
    "right": (90.0, 0.0),
    "left": (-90.0, 0.0),
    "top": (0.0, 90.0),
    "bottom": (0.0, -90.0),
    "iso": (45.0, 30.0),
}

View = str | tuple[float, float]


def view_rotation(view: View) -> FloatArray:
    r"""Rotation taking world coordinates to the camera frame of a view.

    For azimuth :math:`a` (about the world ``y`` axis, camera moving towards
    ``+x``) and elevation :math:`e` (camera raised towards ``+y``),

    .. math::

        R = R_x(e) \, R_y(-a), \qquad p_{\text{camera}} = R \, p_{\text{world}}.

    Parameters
    ----------
    view : str or (azimuth, elevation)
        A name in :data:`VIEWS` or a pair of angles in degrees.

    Returns
    -------
    R : (3, 3) numpy.ndarray of float64
        Orthogonal with determinant 1; rows are the camera's right, up and
        towards-viewer axes in world coordinates.

    Raises
    ------
    ParameterError
        On an unknown name or a malformed pair.

    Examples
    --------
    >>> view_rotation("front")
    array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 1.]])
    >>> view_rotation("side") @ [1.0, 0.0, 0.0]  # +x points at the viewer
    array([0., 0., 1.])
    """
    az, el = _angles(view)
    a, e = np.radians(az), np.radians(el)
    ca, sa, ce, se = np.cos(a), np.sin(a), np.cos(e), np.sin(e)
    Ry = np.array([[ca, 0.0, -sa], [0.0, 1.0, 0.0], [sa, 0.0, ca]])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, ce, -se], [0.0, se, ce]])
    R = Rx @ Ry
    R[np.abs(R) < 1e-15] = 0.0
    return R


def _angles(view: View) -> tuple[float, float]:
    if isinstance(view, str):
        if view not in VIEWS:
            opts = ", ".join(repr(v) for v in VIEWS)
            raise ParameterError(
                f"`views` entries must be one of {opts} or (azimuth, elevation); got {view!r}",
                parameter="views",
            )
        return VIEWS[view]
    try:
        az, el = (float(x) for x in view)
    except (TypeError, ValueError):
        raise ParameterError(
            f"`views` entries must be a name or (azimuth, elevation) in degrees; got {view!r}",
            parameter="views",
        ) from None
    if not (np.isfinite(az) and np.isfinite(el)):
        raise ParameterError(f"view angles must be finite; got {view!r}", parameter="views")
    return az, el


def parse_views(views: View | Sequence[View]) -> list[View]:
    """Normalise ``views`` to a non-empty list of views (a single name or pair is allowed)."""
    if isinstance(views, str):
        _angles(views)
        return [views]
    items: list[Any] = list(views)
    if len(items) == 2 and all(isinstance(v, int | float) for v in items):
        return [(float(items[0]), float(items[1]))]
    if not items:
        raise ParameterError("`views` must name at least one view", parameter="views")
    for v in items:
        _angles(v)
    return items
