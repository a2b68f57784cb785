"""Named views and orthographic framing for the renderer.

Camera frame: screen ``x`` to the right, screen ``y`` up, and ``z`` towards the
viewer, so a larger camera ``z`` is nearer. Meshes are assumed ``y``-up (as are
spot, the Stanford bunny and most scanned models): ``"front"`` looks along
``-z`` from the ``+z`` side, ``"side"`` looks along ``-x`` from the ``+x``
side, ``"top"`` looks down ``-y`` with ``-z`` up on screen, and ``"iso"`` is
the front view turned 45 degrees about ``y`` and tipped 30 degrees down.

Those are the views of a mesh that faces ``+z``. Meshes face every way (spot
faces ``-z``), so the renderer and the viewer measure the front of each mesh
with :func:`front_view` and take the named views relative to it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .._frame import unit_frame
from .._typing import FloatArray
from .._validate import as_mesh, mesh_function
from ..errors import ParameterError

__all__ = ["VIEWS", "view_rotation", "view_angles", "parse_views", "front_view",
           "resolve_front"]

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
    az, el = view_angles(view)
    a, e = np.radians(az), np.radians(el)
    ca, sa, ce, se = np.cos(a), np.sin(a), np.cos(e), np.sin(e)
    Ry = np.array([[ca, 0.0, -sa], [0.0, 1.0, 0.0], [sa, 0.0, ca]])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, ce, -se], [0.0, se, ce]])
    R = Rx @ Ry
    R[np.abs(R) < 1e-15] = 0.0
    return R


def view_angles(view: View) -> tuple[float, float]:
    """(azimuth, elevation) in degrees of a view name or pair (validated).

    Parameters
    ----------
    view : str or (azimuth, elevation)
        A name in :data:`VIEWS` or a pair of finite angles in degrees.

    Returns
    -------
    (azimuth, elevation) : tuple of float

    Raises
    ------
    ParameterError
        On an unknown name or a malformed pair.

    Examples
    --------
    >>> view_angles("iso")
    (45.0, 30.0)
    """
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
        view_angles(views)
        return [views]
    items: list[Any] = list(views)
    if len(items) == 2 and all(isinstance(v, int | float) for v in items):
        return [(float(items[0]), float(items[1]))]
    if not items:
        raise ParameterError("`views` must name at least one view", parameter="views")
    for v in items:
        view_angles(v)
    return items


#: candidate fronts: the camera on +z, -z, +x, -x (y stays up), in order of preference
_FRONTS = ((0.0, 0.0), (180.0, 0.0), (90.0, 0.0), (-90.0, 0.0))
#: a candidate must beat an earlier one by this factor to be preferred
_FRONT_MARGIN = 1.05


@mesh_function
def front_view(V: Any, F: Any) -> tuple[float, float]:
    r"""The view that shows a mesh's front: the horizontal side with the most surface detail.

    The mesh is taken as ``y``-up. Each face carries a *detail* weight, its
    area times the mean *roughness* of its corners, where a vertex's
    roughness is :math:`1 - |\sum_f a_f n_f| / \sum_f a_f` over its faces
    (0 where the surface is flat, larger at ears, eyes, horns, noses). A
    camera direction :math:`d` scores

    .. math::

        S(d) = \sum_f \text{detail}_f \, \max(0, n_f \cdot d),

    the detail facing it, among the cameras on ``+z``, ``-z``, ``+x`` and
    ``-x``; a later candidate must beat an earlier one by 5 %, so symmetric
    meshes keep the ``+z`` front. A mesh without detail (a plane) scores by
    facing area instead, and one lying flat in the ``xz`` plane is seen from
    the top. Cost O(n + m), no occlusion test.

    Parameters
    ----------
    V : (n, 3) or (n, 2) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    (azimuth, elevation) : tuple of float
        In degrees, as accepted by :func:`view_rotation`.

    Raises
    ------
    MeshError
        On an invalid mesh (names the face or vertex).

    Examples
    --------
    >>> import numpy as np
    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> front_view(V, np.array([[0, 2, 1]]))  # the triangle faces -z
    (180.0, 0.0)
    """
    V, F = as_mesh(V, F)
    return _front_of(*unit_frame(V, F, center=True)[:1], F)  # exact scaling: no overflow


def _front_of(V: FloatArray, F: Any) -> tuple[float, float]:
    """:func:`front_view` of a validated mesh in a unit frame."""
    if F.shape[0] == 0:
        return _FRONTS[0]
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])  # 2 * area * unit normal
    area2 = np.linalg.norm(N, axis=1)
    ok = np.isfinite(area2) & (area2 > 0)
    if not ok.any():
        return _FRONTS[0]
    N, area2, F = N[ok], area2[ok], F[ok]
    n = V.shape[0]
    idx = F.ravel()
    acc = np.stack([np.bincount(idx, np.repeat(N[:, c], 3), n) for c in range(3)], axis=1)
    tot = np.bincount(idx, np.repeat(area2, 3), n)
    rough = 1.0 - np.linalg.norm(acc, axis=1) / np.where(tot > 0, tot, 1.0)
    detail = area2 * np.clip(rough[F].mean(axis=1), 0.0, 1.0)
    unit = N / area2[:, None]
    if detail.sum() <= 1e-6 * area2.sum():  # flat: facing area decides
        detail = area2
    cands = list(_FRONTS)
    scores = [float(detail @ np.maximum(unit @ view_rotation(c)[2], 0.0)) for c in cands]
    best = 0
    for i in range(1, len(cands)):
        if scores[i] > _FRONT_MARGIN * scores[best]:
            best = i
    top = float(area2 @ np.abs(unit[:, 1]))
    if top > 10.0 * float(area2 @ np.abs(unit[:, [0, 2]]).max(axis=1)):  # lies flat in xz
        return (0.0, 90.0) if float(area2 @ unit[:, 1]) >= 0 else (0.0, -90.0)
    return cands[best]


def resolve_front(front: Any, V: FloatArray, F: Any) -> tuple[float, float]:
    """Angles of a ``front`` option: ``"auto"`` (:func:`front_view`), ``"world"`` or a view.

    Parameters
    ----------
    front : "auto", "world", a name in :data:`VIEWS` or (azimuth, elevation)
        The option as the renderer and the viewer take it.
    V : (n, 3) numpy.ndarray of float
        Vertex positions, validated and in a unit frame (``_frame.unit_frame``).
    F : (m, 3) numpy.ndarray of int
        Triangles (validated).

    Returns
    -------
    (azimuth, elevation) : tuple of float

    Raises
    ------
    ParameterError
        On any other value (names ``front``).

    Examples
    --------
    >>> resolve_front("world", None, None)
    (0.0, 0.0)
    """
    if isinstance(front, str) and front == "auto":
        return _front_of(V, F) if np.shape(F)[0] else _FRONTS[0]
    if isinstance(front, str) and front == "world":
        return _FRONTS[0]
    try:
        return view_angles(front)
    except ParameterError:
        raise ParameterError(
            f"`front` must be 'auto', 'world', a view name or (azimuth, elevation); got {front!r}",
            parameter="front") from None
