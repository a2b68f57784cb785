r"""Software rendering of point clouds as splats, in vectorised NumPy (SCOPE P6).

Each point is drawn as a small disc facing the camera (a *splat*) of radius
``r`` (default: twice the mean distance to the nearest neighbour, so
that the discs of a random surface sample close up), with the depth of
a ball of that radius (the near cap ``z + sqrt(r^2 - d^2)``), so that a near
splat hides a far one and overlapping splats meet along a curve instead of
flickering. Rasterisation is the mesh renderer's: a z-buffer over a
supersampled grid filled with ``np.minimum.at``, one batch of points times
the pixels of a disc stencil at a time (no loop over points). Framing
(exact power-of-two rescaling, shared scale, zoom and edge-on rules), the
colour scale (:func:`~ddgkit.render.color_scale`), the colour bar, titles
and marks are those of :func:`~ddgkit.render.render_mesh`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._frame import unit_frame
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_flag, as_indices, as_option, as_real, as_vertex_values
from ..errors import ParameterError
from ..pointcloud import as_points, k_nearest_neighbors, pca_normals
from .camera import View, parse_views, resolve_front, view_angles, view_rotation
from .colormaps import COLORMAPS, ColorScale, color_scale
from .png import save_png
from .raster import (
    _AMBIENT,
    _BATCH,
    _EDGE_ON,
    _LIGHT,
    _MAX_SAMPLES,
    _MESH_COLOR,
    _TIPS,
    RenderedImage,
    _compose,
    _Frame,
    _layout,
    _parse_background,
    _view_name,
    _with_inf,
)

__all__ = ["render_points", "render_points_png"]

#: default splat radius, as a multiple of the mean nearest-neighbour distance (discs of a
#: random surface sample of that radius cover about 96 % of the surface by themselves)
_SPACING_FRACTION = 2.0
#: the smallest splat radius, in output pixels (so that a sparse cloud still shows)
_MIN_RADIUS_PX = 0.75


def _as_normals(N: ArrayLike, n: int) -> FloatArray:
    a = np.asarray(N)
    if a.dtype.kind not in "biuf" or a.shape != (n, 3):
        raise ParameterError(f"`normals` must be an ({n}, 3) array; got shape {a.shape} of "
                             f"dtype {a.dtype}", parameter="normals")
    a = a.astype(np.float64)
    bad = ~np.isfinite(a).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"`normals` at point {i} is not finite", parameter="normals",
                             vertex=i)
    s = np.abs(a).max(axis=1, keepdims=True)  # scaled first: huge normals cannot overflow
    a = np.divide(a, s, out=np.zeros_like(a), where=s > 0)
    nrm = np.linalg.norm(a, axis=1, keepdims=True)
    return np.divide(a, nrm, out=np.zeros_like(a), where=nrm > 0)


def _stencil(rs: float) -> tuple[IndexArray, IndexArray]:
    """Pixel offsets that may hold a centre within ``rs`` of a point in pixel (0, 0)."""
    k = int(np.ceil(rs)) + 1
    off = np.arange(-k, k + 1)
    ox, oy = np.meshgrid(off, off)
    keep = (np.abs(ox) - 1.0) ** 2 * (ox != 0) + (np.abs(oy) - 1.0) ** 2 * (oy != 0) <= rs * rs
    return ox[keep].astype(np.int64), oy[keep].astype(np.int64)


def _splat_view(
    P: FloatArray, R: FloatArray, scale: float, W: int, H: int, rf: float, min_rs: float,
    rgb_pts: FloatArray, light: FloatArray, marks: IndexArray | None,
) -> tuple[FloatArray, FloatArray, list[tuple[float, float]]]:
    """Splat one view at (H, W) samples: premultiplied RGB, coverage, visible marks."""
    C = P @ R.T
    x = W / 2 + C[:, 0] * scale
    y = H / 2 - C[:, 1] * scale
    z = C[:, 2] * scale
    rs = max(rf * scale, min_rs)
    live = np.flatnonzero((x > -rs) & (x < W + rs) & (y > -rs) & (y < H + rs))
    fid = np.full(H * W, -1, dtype=np.int64)
    depth = np.full(H * W, np.inf)
    ox, oy = _stencil(rs)
    step = max(1, _BATCH // ox.size)
    for b in range(0, live.size, step):  # batches of points, never one point at a time
        pts = live[b : b + step]
        X = np.floor(x[pts])[:, None].astype(np.int64) + ox
        Y = np.floor(y[pts])[:, None].astype(np.int64) + oy
        dx = X + 0.5 - x[pts, None]
        dy = Y + 0.5 - y[pts, None]
        d2 = dx * dx + dy * dy
        inside = (d2 <= rs * rs) & (X >= 0) & (X < W) & (Y >= 0) & (Y < H)
        r, c = np.nonzero(inside)
        if r.size == 0:
            continue
        pix = Y[r, c] * W + X[r, c]
        d = -(z[pts[r]] + np.sqrt(rs * rs - d2[r, c]))  # the near cap of a ball of radius rs
        np.minimum.at(depth, pix, d)
        win = d <= depth[pix]
        fid[pix[win]] = pts[r[win]]
    cov = fid >= 0
    rgb = np.zeros((H * W, 3))
    idx = np.flatnonzero(cov)
    rgb[idx] = rgb_pts[fid[idx]] * light[fid[idx], None]
    seen: list[tuple[float, float]] = []
    if marks is not None and marks.size:
        for i in marks.tolist():  # a few marks, not the points
            if 0 <= x[i] < W and 0 <= y[i] < H:
                here = depth[int(y[i]) * W + int(x[i])]
                if -(z[i] + rs) <= here + 0.5 * rs + 1.0:
                    seen.append((float(x[i]), float(y[i])))
    return rgb.reshape(H, W, 3), cov.reshape(H, W).astype(np.float64), seen


def render_points(
    P: ArrayLike,
    values: ArrayLike | None = None,
    *,
    normals: ArrayLike | None = None,
    radius: float | None = None,
    cmap: str | None = None,
    limits: None | str | Sequence[float] = "robust",
    diverging: bool | None = None,
    center: float = 0.0,
    zero_below: float | None = None,
    colorscale: ColorScale | None = None,
    views: View | Sequence[View] = ("front",),
    front: Any = "auto",
    titles: bool | None = None,
    marks: ArrayLike | None = None,
    mark_label: str | None = None,
    width: int = 800,
    height: int = 600,
    supersample: int = 2,
    colorbar: bool | None = None,
    label: str = "",
    background: Any = "white",
    shading: bool = True,
    color: Sequence[float] = _MESH_COLOR,
) -> RenderedImage:
    r"""Picture of a point cloud as shaded splats, optionally coloured by a value per point.

    Point ``i`` is a disc of radius ``r`` facing the camera, in the colour of
    its value ``s_i`` through

    .. math::

        t_i = \operatorname{clip}\!\left(\frac{s_i - \ell}{u - \ell}, 0, 1\right)

    with ``(l, u)`` from :func:`~ddgkit.render.color_scale` (the rule of the
    mesh pictures, the viewer and the report), lit two-sided Lambert by its
    normal, ``c (a + (1 - a) |n_i \cdot l|)`` with ambient ``a = 0.3`` and the
    head light of :func:`~ddgkit.render.render_mesh`. Depth is that of a ball
    of radius ``r`` about the point, so the nearest splat wins at each pixel.

    Parameters
    ----------
    P : (n, 3) array_like of float
        The points (finite, distinct; ``n >= 2``).
    values : (n,) array_like of float, optional
        A value per point shown as colour (``+inf``: unreachable, grey and
        named on the colour bar; NaN and ``-inf`` are errors). Without it the
        splats are drawn in ``color``.
    normals : (n, 3) array_like of float, optional
        Normals for the shading (any length; a zero row is drawn unlit).
        Default: PCA normals of the 10 nearest neighbours
        (:func:`~ddgkit.pca_normals`, unoriented: the light is two-sided);
        a cloud of fewer than 4 points is drawn unlit.
    radius : float, optional
        Splat radius ``r`` in the units of ``P``; default twice the mean
        distance to the nearest neighbour. Every splat is at least
        0.75 output pixels wide in radius.
    cmap, limits, diverging, center, zero_below, colorscale
        The colour scale, as in :func:`~ddgkit.render.render_mesh`.
    views : str, (azimuth, elevation) or sequence of them
        As in :func:`~ddgkit.render.render_mesh`. A view that sees a flat cloud
        edge-on (``sum |n_i . d| < 0.02 n`` for the camera direction ``d``) is
        tipped by 45 degrees, and its title says so.
    front : "auto", "world", a view name or (azimuth, elevation)
        Where the views are taken from. ``"auto"`` is ``"world"`` (the camera
        on ``+z``) for a cloud: it has no faces to measure a front on.
    titles, marks, mark_label, width, height, supersample, colorbar, label, background
        As in :func:`~ddgkit.render.render_mesh` (``marks`` are point indices).
    shading : bool
        Light the splats; ``False`` shows the exact colour-map colours.
    color : (3,) sequence of float
        Splat colour in ``[0, 1]`` when there are no values.

    Returns
    -------
    image : (height, width, 3) or (height, width, 4) RenderedImage of uint8
        Row 0 is the top; four channels only for a transparent background.

    Raises
    ------
    MeshError
        On an invalid cloud (fewer than 2 points, a non-finite or repeated
        point: names it), or when a view would show fewer than
        :data:`~ddgkit.render.raster.MIN_MESH_PIXELS` pixels of points.
    ParameterError
        On a wrong length or a NaN in ``values`` or ``normals`` (names the
        point), a non-positive ``radius``, an unknown option, bad limits or
        sizes.

    See Also
    --------
    render_points_png : Render and write a PNG file.
    render_mesh : The same picture of a triangle mesh.

    Notes
    -----
    The cloud is first scaled by an exact power of two to unit size, so
    clouds near ``1e-300`` or ``1e300`` draw as well as unit ones. A single
    point is refused, as by every point-cloud function: it has no spacing to
    size a splat by (give two points and ``radius``). Cost:
    ``O(n log n)`` for the spacing and the normals (k-d tree), plus
    ``O(n r_s^2)`` for splats ``r_s`` samples in radius, plus the pixels.

    Examples
    --------
    >>> import numpy as np
    >>> from ddgkit.shapes import icosphere
    >>> V, _ = icosphere(1.0, 2)
    >>> img = render_points(V, V[:, 2], width=64, height=48, colorbar=False)
    >>> img.shape, img.dtype
    ((48, 64, 3), dtype('uint8'))
    >>> bool((img[24, 32] != 255).any()), bool((img[0, 0] == 255).all())
    (True, True)
    """
    Pv = as_points(P)  # at least 2 points: one has no spacing to size its splat
    n = Pv.shape[0]
    width = as_count(width, "width", minimum=8)
    height = as_count(height, "height", minimum=8)
    ss = as_count(supersample, "supersample", minimum=1)
    if ss > 8:
        raise ParameterError(f"`supersample` must be at most 8; got {ss}", parameter="supersample")
    if width * height * ss * ss > _MAX_SAMPLES:
        raise ParameterError(
            f"image too large: `width` x `height` x `supersample`^2 = {width} x {height} x "
            f"{ss}^2 exceeds {_MAX_SAMPLES} samples; choose a smaller width/height",
            parameter="width")
    if diverging is not None:
        diverging = as_flag(diverging, "diverging")
    center = as_real(center, "center")
    shading = as_flag(shading, "shading")
    if cmap is not None:
        as_option(cmap, tuple(COLORMAPS), "cmap")
    bg = _parse_background(background)
    base = np.asarray(color, dtype=np.float64).ravel()
    if base.size != 3 or not np.all((base >= 0) & (base <= 1)):
        raise ParameterError(f"`color` must be RGB floats in [0, 1]; got {color!r}",
                             parameter="color")
    view_list = parse_views(views)
    color_scale(np.zeros(0), limits)  # validate `limits` even without values
    front_angles = (0.0, 0.0) if isinstance(front, str) and front == "auto" else \
        resolve_front(front, np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    mark_ids = None if marks is None else as_indices(marks, n, name="marks")
    N = None if normals is None else _as_normals(normals, n)
    rad = None
    if radius is not None:
        rad = as_real(radius, "radius")
        if not (rad > 0 and np.isfinite(rad)):
            raise ParameterError(f"`radius` must be positive and finite; got {rad}",
                                 parameter="radius")

    cs: ColorScale | None = None
    if values is not None:
        raw = _with_inf(values)
        vs = as_vertex_values(np.where(raw == np.inf, 0.0, raw) if raw is not None else values,
                              n, name="values")
        if vs.ndim != 1:
            raise ParameterError(f"`values` must be one value per point, shape ({n},); got "
                                 f"{vs.shape}", parameter="values")
        if raw is not None:
            vs[raw == np.inf] = np.inf
        cs = colorscale if colorscale is not None else color_scale(
            vs, limits, diverging=diverging, center=center, cmap=cmap, zero_below=zero_below)
        rgb_pts = cs.colors(vs)
    else:
        rgb_pts = np.broadcast_to(base, (n, 3))
    show_bar = (values is not None) if colorbar is None else bool(colorbar)
    if show_bar and values is None:
        raise ParameterError("`colorbar` needs `values`", parameter="colorbar")
    show_titles = len(view_list) > 1 if titles is None else bool(titles)
    mlabel = (mark_label or "marked point") if (mark_ids is not None and mark_ids.size) else ""
    lay, bar_w, cols, pw, ph, th, tsize = _layout(
        cs if show_bar else None, label, width, height, mlabel, len(view_list), show_titles)
    mh = ph - th

    # an exact power-of-two frame centred on the bounding box (every point is "used")
    Pf, fscale = unit_frame(Pv, np.arange(n)[:, None], center=True)
    if rad is not None:
        rf = rad / fscale
        if not (np.isfinite(rf) and rf > 0):
            raise ParameterError(f"`radius` {rad} is out of range for points of size "
                                 f"{fscale:g}", parameter="radius")
        rf = min(rf, 4.0)  # beyond twice the cloud's size a disc shows nothing new
    else:
        rf = _SPACING_FRACTION * float(k_nearest_neighbors(Pf, 1).distances.mean())
    if N is None and n >= 4:
        N = pca_normals(Pf, min(10, n - 1), orient=False)
    if shading and N is not None:
        light_of = lambda R: _AMBIENT + (1.0 - _AMBIENT) * np.abs(N @ R.T @ _LIGHT)  # noqa: E731
    else:
        light_of = lambda R: np.ones(n)  # noqa: E731

    rotations, names = [], []
    R0 = view_rotation(front_angles)
    for view in view_list:
        az, el = view_angles(view)
        R = view_rotation((az, el)) @ R0
        name = _view_name(view)
        if N is not None and n >= 3 and np.abs(N @ R[2]).sum() < _EDGE_ON * n:
            for da, de in _TIPS:
                Rt = view_rotation((az + da, el + de)) @ R0
                if np.abs(N @ Rt[2]).sum() >= _EDGE_ON * n:
                    R = Rt
                    how = (f"turned {da:g}\u00b0 and tipped {de:g}\u00b0" if da and de
                           else f"turned {da:g}\u00b0" if da else f"tipped {de:g}\u00b0")
                    name += f" (edge-on: {how})"
                    break
        rotations.append(R)
        names.append(name)
    own = []
    for R in rotations:
        ext = np.abs(Pf @ R[:2].T).max(axis=0) + rf  # the discs stay inside
        own.append(min(pw / (2.0 * ext[0]), mh / (2.0 * ext[1])))
    shared = min(own)
    min_rs = _MIN_RADIUS_PX * ss
    rgb_arr = np.asarray(rgb_pts, dtype=np.float64)

    def one_view(i: int, fit: float) -> tuple[FloatArray, FloatArray, list[tuple[float, float]]]:
        R = rotations[i]
        return _splat_view(Pf, R, 0.92 * ss * fit, pw * ss, mh * ss, rf, min_rs, rgb_arr,
                           light_of(R), mark_ids)

    frame = _Frame(ss=ss, pw=pw, ph=ph, th=th, cols=cols, width=width, height=height,
                   bar_w=bar_w, tsize=tsize, titles=show_titles)
    return _compose(one_view, names, own, shared, frame, bg, lay, cs, "point",
                    "the picture is too small")


def render_points_png(
    path: str | os.PathLike[str], P: ArrayLike, values: ArrayLike | None = None,
    **options: Any,
) -> Path:
    """Render a point cloud with :func:`render_points` and write the picture as PNG.

    Parameters
    ----------
    path : str or path-like
        Output file.
    P : (n, 3) array_like of float
        The points.
    values : (n,) array_like of float, optional
        A value per point shown as colour.
    **options
        Keyword options of :func:`render_points`.

    Returns
    -------
    path : pathlib.Path
        The file written.

    Raises
    ------
    MeshError, ParameterError
        As :func:`render_points`.
    OSError
        If the file cannot be written.

    Examples
    --------
    >>> import os, tempfile
    >>> from ddgkit.shapes import torus
    >>> V, _ = torus(2.0, 0.7, 24, 12)
    >>> out = render_points_png(os.path.join(tempfile.mkdtemp(), "t.png"), V, V[:, 2],
    ...                         width=96, height=64)
    >>> out.stat().st_size > 0
    True
    """
    return save_png(path, render_points(P, values, **options))
