"""Software rendering of triangle meshes to images, in vectorised NumPy (no GL).

The pipeline, per view:

1. *Project* the vertices orthographically into a supersampled pixel grid
   (camera frame of :mod:`ddgkit.render.camera`; larger camera ``z`` is nearer).
2. *Rasterise* with a z-buffer. Triangles are binned by the size of their
   pixel bounding box (on a ladder 1, 2, 3, 4, 6, 8, 12, ...), so that each bin
   tests all candidate pixel centres of many triangles at once with
   barycentric coordinates. Depth is resolved with ``np.minimum.at`` on a
   depth buffer, and the buffer keeps only the id of the nearest face.
3. *Shade* every covered pixel (deferred shading): its barycentric
   coordinates are recomputed from the face id, and normals and scalars are
   interpolated per pixel. The colour map is therefore applied per pixel (not
   to vertex colours), which keeps isolines and colour gradients sharp.
   Lighting is two-sided Lambert from a head light above and left of the
   viewer plus ambient light; there is no specular term.
4. *Resolve* the supersampled image by box filtering (anti-aliasing), then
   draw the colour bar at the final resolution with a built-in bitmap font.

The core needs only NumPy: PNG files are written with :mod:`zlib` (see
:mod:`ddgkit.render.png`) and text uses :mod:`ddgkit.render._font`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_flag, as_mesh, as_option, as_real, as_vertex_values
from ..errors import ParameterError
from . import _font
from .camera import View, parse_views, view_rotation
from .colormaps import COLORMAPS, _lookup, color_limits
from .png import save_png

__all__ = ["render_mesh", "render_mesh_png", "save_png"]

#: bounding-box side lengths used to bin triangles (about 1.5x apart)
_LADDER = np.array(
    [1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256, 384, 512, 768, 1024,
     1536, 2048, 3072, 4096, 6144, 8192, 12288, 16384, 24576, 32768],
    dtype=np.int64,
)
#: candidate pixels tested per batch (bounds temporary memory to ~100 MB)
_BATCH = 1 << 20
_AMBIENT = 0.3
_LIGHT = np.array([-0.35, 0.45, 1.0]) / np.linalg.norm([-0.35, 0.45, 1.0])
_MESH_COLOR = (0.78, 0.78, 0.80)
_LINE_COLOR = np.array([0.08, 0.08, 0.08])
_WIRE_COLOR = np.array([0.15, 0.15, 0.15])


# --------------------------------------------------------------------------- #
# rasterisation                                                               #
# --------------------------------------------------------------------------- #


def _face_coefficients(P: FloatArray, F: IndexArray) -> tuple[FloatArray, FloatArray]:
    """Affine maps pixel -> barycentric (l1, l2) per face: l = a x + b y + c.

    Returns ``coef`` (m, 2, 3) with rows (a, b, c) for l1 and l2, and the signed
    doubled screen area ``det`` (m,). Faces with ``det == 0`` get zeros.
    """
    x0, y0 = P[F[:, 0], 0], P[F[:, 0], 1]
    x1, y1 = P[F[:, 1], 0], P[F[:, 1], 1]
    x2, y2 = P[F[:, 2], 0], P[F[:, 2], 1]
    det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    ok = det != 0
    inv = np.zeros_like(det)
    inv[ok] = 1.0 / det[ok]
    a1, b1 = (y2 - y0) * inv, -(x2 - x0) * inv
    a2, b2 = -(y1 - y0) * inv, (x1 - x0) * inv
    c1 = -(a1 * x0 + b1 * y0)
    c2 = -(a2 * x0 + b2 * y0)
    coef = np.stack([np.stack([a1, b1, c1], 1), np.stack([a2, b2, c2], 1)], 1)
    return coef, det


def _rasterize(P: FloatArray, F: IndexArray, W: int, H: int) -> tuple[IndexArray, FloatArray]:
    """Z-buffer: id of the nearest face at each pixel centre (-1 if none).

    ``P`` holds pixel coordinates (x right, y down, pixel ``(i, j)`` has its
    centre at ``(i + 0.5, j + 0.5)``) and depth in column 2 (larger = nearer).
    Returns ``fid`` (H*W,) and the barycentric coefficients of every face.
    """
    coef, det = _face_coefficients(P, F)
    T = P[F]  # (m, 3, 3)
    ix0 = np.ceil(T[:, :, 0].min(1) - 0.5)
    ix1 = np.floor(T[:, :, 0].max(1) - 0.5)
    iy0 = np.ceil(T[:, :, 1].min(1) - 0.5)
    iy1 = np.floor(T[:, :, 1].max(1) - 0.5)
    ix0, iy0 = np.maximum(ix0, 0), np.maximum(iy0, 0)
    ix1, iy1 = np.minimum(ix1, W - 1), np.minimum(iy1, H - 1)
    live = (ix1 >= ix0) & (iy1 >= iy0) & (det != 0) & np.isfinite(det)
    faces = np.flatnonzero(live)
    fid = np.full(H * W, -1, dtype=np.int64)
    depth = np.full(H * W, np.inf)
    if faces.size == 0:
        return fid, coef
    bw = (ix1[faces] - ix0[faces]).astype(np.int64) + 1
    bh = (iy1[faces] - iy0[faces]).astype(np.int64) + 1
    kw = np.searchsorted(_LADDER, bw)
    kh = np.searchsorted(_LADDER, bh)
    key = kw * len(_LADDER) + kh
    order = np.argsort(key, kind="stable")
    faces, key, bw, bh = faces[order], key[order], bw[order], bh[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    ends = np.r_[starts[1:], key.size]
    # depth is affine in the pixel too: z = z0 + (z1 - z0) l1 + (z2 - z0) l2
    z = T[:, :, 2]
    dz1, dz2 = z[:, 1] - z[:, 0], z[:, 2] - z[:, 0]
    za = dz1 * coef[:, 0, 0] + dz2 * coef[:, 1, 0]
    zb = dz1 * coef[:, 0, 1] + dz2 * coef[:, 1, 1]
    zc = z[:, 0] + dz1 * coef[:, 0, 2] + dz2 * coef[:, 1, 2]
    # per-face rows in the bin order, so each batch is a contiguous slice
    cols = [ix0, iy0, coef[:, 0, 0], coef[:, 0, 1], coef[:, 0, 2], coef[:, 1, 0],
            coef[:, 1, 1], coef[:, 1, 2], za, zb, zc]
    X0, Y0, A1, B1, C1, A2, B2, C2, ZA, ZB, ZC = (c[faces] for c in cols)
    eps = 1e-9
    # one iteration per (width, height) bin and batch, never per face
    for s, e in zip(starts, ends, strict=True):
        sw = int(_LADDER[key[s] // len(_LADDER)])
        sh = int(_LADDER[key[s] % len(_LADDER)])
        dx = np.tile(np.arange(sw), sh)
        dy = np.repeat(np.arange(sh), sw)
        step = max(1, _BATCH // (sw * sh))
        for b in range(s, e, step):
            sl = slice(b, min(b + step, e))
            X = X0[sl, None] + (dx + 0.5)
            Y = Y0[sl, None] + (dy + 0.5)
            l1 = A1[sl, None] * X + B1[sl, None] * Y + C1[sl, None]
            l2 = A2[sl, None] * X + B2[sl, None] * Y + C2[sl, None]
            inside = (l1 >= -eps) & (l2 >= -eps) & (l1 + l2 <= 1.0 + eps)
            if sw > 1 or sh > 1:
                inside &= (dx < bw[sl, None]) & (dy < bh[sl, None])
            r, c = np.nonzero(inside)
            if r.size == 0:
                continue
            Xi, Yi = X[r, c], Y[r, c]
            rr = r + b
            d = -(ZA[rr] * Xi + ZB[rr] * Yi + ZC[rr])
            pix = (Yi - 0.5).astype(np.int64) * W + (Xi - 0.5).astype(np.int64)
            np.minimum.at(depth, pix, d)
            win = d <= depth[pix]
            fid[pix[win]] = faces[rr[win]]
    return fid, coef


def _vertex_normals(V: FloatArray, F: IndexArray) -> FloatArray:
    """Area-weighted vertex normals (unit; zero where undefined)."""
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    idx = F.ravel()
    out = np.stack(
        [np.bincount(idx, weights=np.repeat(N[:, c], 3), minlength=V.shape[0]) for c in range(3)],
        axis=1,
    )
    nrm = np.linalg.norm(out, axis=1, keepdims=True)
    return np.divide(out, nrm, out=np.zeros_like(out), where=nrm > 0)


def _level_distance(s: FloatArray, levels: FloatArray) -> FloatArray:
    """Distance in scalar units from each ``s`` to the nearest of the sorted ``levels``."""
    if len(levels) == 1:
        return np.abs(s - levels[0])
    i = np.clip(np.searchsorted(levels, s), 1, len(levels) - 1)
    return np.minimum(np.abs(s - levels[i - 1]), np.abs(s - levels[i]))


def _render_view(
    V: FloatArray,
    F: IndexArray,
    R: FloatArray,
    center: FloatArray,
    scale: float,
    W: int,
    H: int,
    vs: FloatArray | None,
    fs: FloatArray | None,
    style: dict[str, Any],
) -> tuple[FloatArray, FloatArray]:
    """Render one view at (H, W) pixels; returns RGB (H, W, 3) and coverage (H, W)."""
    C = (V - center) @ R.T
    P = np.zeros_like(C)
    P[:, 0] = W / 2 + C[:, 0] * scale
    P[:, 1] = H / 2 - C[:, 1] * scale
    P[:, 2] = C[:, 2] * scale
    fid, coef = _rasterize(P, F, W, H)
    rgb = np.zeros((H * W, 3))
    cov = fid >= 0
    idx = np.flatnonzero(cov)
    if idx.size:
        # float32 is plenty for shading and halves the memory traffic of the gathers
        f = fid[idx]
        xc = (idx % W).astype(np.float32) + np.float32(0.5)
        yc = (idx // W).astype(np.float32) + np.float32(0.5)
        cf = coef.astype(np.float32)[f]
        l1 = cf[:, 0, 0] * xc + cf[:, 0, 1] * yc + cf[:, 0, 2]
        l2 = cf[:, 1, 0] * xc + cf[:, 1, 1] * yc + cf[:, 1, 2]
        l0 = 1.0 - l1 - l2
        Fc = F[f]
        # colour
        if vs is not None:
            s = l0 * vs[Fc[:, 0]] + l1 * vs[Fc[:, 1]] + l2 * vs[Fc[:, 2]]
        else:
            s = None
        if fs is not None:
            col = style["face_rgb"][f]
        elif s is not None:
            lo, hi = style["limits"]
            col = _lookup(style["cmap"], (s - lo) / (hi - lo))
        else:
            col = np.broadcast_to(style["color"], (idx.size, 3)).copy()
        # lighting
        if style["shading"]:
            Nv = (style["normals"] @ R.T).astype(np.float32)
            n = l0[:, None] * Nv[Fc[:, 0]] + l1[:, None] * Nv[Fc[:, 1]] + l2[:, None] * Nv[Fc[:, 2]]
            nn = np.linalg.norm(n, axis=1)
            lam = np.abs(n @ _LIGHT) / np.where(nn > 0, nn, 1.0)
            lam[nn == 0] = 1.0
            col = col * (_AMBIENT + (1.0 - _AMBIENT) * lam)[:, None]
        half = style["line_half_width"]
        # isolines: pixel distance = scalar distance / |screen gradient of s|
        if style["levels"] is not None and s is not None and vs is not None:
            iv = vs[Fc]  # (k, 3) corner values
            gx = (iv[:, 1] - iv[:, 0]) * cf[:, 0, 0] + (iv[:, 2] - iv[:, 0]) * cf[:, 1, 0]
            gy = (iv[:, 1] - iv[:, 0]) * cf[:, 0, 1] + (iv[:, 2] - iv[:, 0]) * cf[:, 1, 1]
            g = np.hypot(gx, gy)
            dist = _level_distance(s, style["levels"])
            on = (g > 0) & (dist < half * g)
            col[on] = _LINE_COLOR
        # wireframe: distance to the edge opposite corner k is l_k / |grad l_k|
        if style["wireframe"]:
            g1 = np.hypot(cf[:, 0, 0], cf[:, 0, 1])
            g2 = np.hypot(cf[:, 1, 0], cf[:, 1, 1])
            g0 = np.hypot(cf[:, 0, 0] + cf[:, 1, 0], cf[:, 0, 1] + cf[:, 1, 1])
            dmin = np.minimum(np.minimum(l0 / g0, l1 / g1), l2 / g2)
            # fade the lines of triangles only a few pixels across, so that a dense mesh
            # reads as a light texture instead of a black blot (1 / |grad l_k| = altitude k)
            altitude = 1.0 / np.maximum(np.maximum(g0, g1), g2) / style["supersample"]
            strength = np.clip((altitude - 2.0) / 6.0, 0.15, 1.0)
            on = dmin < 0.5 * style["supersample"]  # one output pixel wide
            col[on] += (_WIRE_COLOR - col[on]) * strength[on, None]
        rgb[idx] = col
    return rgb.reshape(H, W, 3), cov.reshape(H, W).astype(np.float64)


# --------------------------------------------------------------------------- #
# colour bar                                                                  #
# --------------------------------------------------------------------------- #


def _nice_ticks(lo: float, hi: float, target: int = 5) -> FloatArray:
    """Round tick values inside [lo, hi]: steps 1, 2, 5 (or 2.5) x 10^k, about ``target`` ticks."""
    mag = 10.0 ** math.floor(math.log10((hi - lo) / max(target - 1, 1)))
    best: tuple[float, float] | None = None
    for base in (mag / 10, mag, mag * 10):
        for mult, penalty in ((1.0, 0.0), (2.0, 0.0), (5.0, 0.0), (2.5, 0.5)):
            step = base * mult
            count = math.floor(hi / step + 1e-9) - math.ceil(lo / step - 1e-9) + 1
            if count < 2:
                continue
            # closest to the target count; on a tie prefer more ticks (smaller step)
            score = abs(count - target) + penalty - 1e-3 * count
            if best is None or score < best[0]:
                best = (score, step)
    step = best[1] if best is not None else hi - lo
    first = math.ceil(lo / step - 1e-9) * step
    ticks = np.arange(first, hi + step * 1e-9, step)
    ticks[np.abs(ticks) < step * 1e-9] = 0.0
    return ticks


def _format_ticks(ticks: FloatArray) -> list[str]:
    """Labels with the fewest digits that still show every tick value exactly."""
    big = float(np.max(np.abs(ticks))) if ticks.size else 0.0
    step = float(np.min(np.diff(ticks))) if ticks.size > 1 else max(big, 1.0)
    exponent = big >= 1e4 or (0 < big < 1e-2)
    e = math.floor(math.log10(big)) if exponent else 0
    mant = ticks / 10.0**e
    tol = 1e-6 * step / 10.0**e
    digits = next((d for d in range(9) if np.abs(np.round(mant, d) - mant).max() <= tol), 8)
    if exponent:
        return [f"{t:.{digits}e}" for t in ticks]
    return [f"{t:.{digits}f}" for t in ticks]


_MAX_SAMPLES = 2**28  # supersampled pixels per image (about 6 GiB of float buffers)


def _colorbar_layout(lo: float, hi: float, label: str, height: int) -> dict[str, Any]:
    scale = max(1, round(height / 320))
    ticks = _nice_ticks(lo, hi)
    texts = _format_ticks(ticks)
    bar_w = 14 * scale
    tick_w = max((_font.text_width(t, scale) for t in texts), default=0)
    pad = 6 * scale
    width = pad + bar_w + 3 * scale + pad // 2 + tick_w + pad
    width = max(width, _font.text_width(label, scale) + 2 * pad)
    return dict(scale=scale, ticks=ticks, texts=texts, bar_w=bar_w, pad=pad, width=width)


def _draw_colorbar(
    img: FloatArray, x0: int, lay: dict[str, Any], lo: float, hi: float, cmap: str, label: str,
    ink: FloatArray,
) -> None:
    H = img.shape[0]
    s, pad, bw = lay["scale"], lay["pad"], lay["bar_w"]
    top = pad + (_font.GLYPH_H * s + pad if label else 0) + _font.GLYPH_H * s // 2
    bottom = H - pad - _font.GLYPH_H * s // 2
    if bottom - top < 8:
        return
    bx = x0 + pad
    t = np.linspace(1.0, 0.0, bottom - top)
    img[top:bottom, bx : bx + bw, :3] = _lookup(cmap, t)[:, None, :]
    if img.shape[2] == 4:
        img[top:bottom, bx : bx + bw, 3] = 1.0
    # frame
    for r0, r1, c0, c1 in (
        (top - 1, top, bx - 1, bx + bw + 1), (bottom, bottom + 1, bx - 1, bx + bw + 1),
        (top - 1, bottom + 1, bx - 1, bx), (top - 1, bottom + 1, bx + bw, bx + bw + 1),
    ):
        img[max(r0, 0) : r1, max(c0, 0) : c1] = ink[: img.shape[2]]
    if label:
        lx = x0 + max(pad, (lay["width"] - _font.text_width(label, s)) // 2)
        _font.draw_text(img, label, lx, pad, ink, s)
    for tv, text in zip(lay["ticks"], lay["texts"], strict=True):
        y = int(round(bottom - 1 - (tv - lo) / (hi - lo) * (bottom - top - 1)))
        img[y : y + max(1, s // 2 + 1), bx + bw : bx + bw + 3 * s] = ink[: img.shape[2]]
        _font.draw_text(img, text, bx + bw + 3 * s + pad // 2, y - _font.GLYPH_H * s // 2, ink, s)


# --------------------------------------------------------------------------- #
# public API                                                                  #
# --------------------------------------------------------------------------- #


def _parse_background(background: Any) -> FloatArray:
    if background is None or (isinstance(background, str) and background == "transparent"):
        return np.array([1.0, 1.0, 1.0, 0.0])
    if isinstance(background, str):
        named = {"white": (1.0, 1.0, 1.0), "black": (0.0, 0.0, 0.0)}
        if background not in named:
            raise ParameterError(
                "`background` must be 'white', 'black', 'transparent', None or an RGB(A) "
                f"tuple in [0, 1]; got {background!r}",
                parameter="background",
            )
        return np.array([*named[background], 1.0])
    try:
        c = np.asarray(background, dtype=np.float64).ravel()
    except (TypeError, ValueError):
        c = np.zeros(0)
    if c.size not in (3, 4) or not np.all((c >= 0) & (c <= 1)):
        raise ParameterError(
            f"`background` must be an RGB(A) tuple of floats in [0, 1]; got {background!r}",
            parameter="background",
        )
    return np.r_[c, 1.0] if c.size == 3 else c


def _grid_shape(n: int) -> tuple[int, int]:
    if n <= 3:
        return 1, n
    cols = math.ceil(math.sqrt(n))
    return math.ceil(n / cols), cols


def render_mesh(
    V: ArrayLike,
    F: ArrayLike,
    scalars: ArrayLike | None = None,
    *,
    per: Literal["vertex", "face"] = "vertex",
    cmap: str | None = None,
    limits: None | str | Sequence[float] = None,
    diverging: bool = False,
    center: float = 0.0,
    isolines: int | Sequence[float] | None = None,
    wireframe: bool = False,
    views: View | Sequence[View] = ("front",),
    width: int = 800,
    height: int = 600,
    supersample: int = 2,
    colorbar: bool | None = None,
    label: str = "",
    background: Any = "white",
    shading: bool = True,
    color: Sequence[float] = _MESH_COLOR,
) -> NDArray[np.uint8]:
    r"""Picture of a triangle mesh, optionally coloured by a scalar field.

    A scalar ``s`` is mapped to colour through the normalised value

    .. math::

        t = \operatorname{clip}\!\left(\frac{s - \ell}{u - \ell}, 0, 1\right)

    per pixel, with ``s`` interpolated linearly across each triangle (or held
    constant on it with ``per="face"``). Shading is two-sided Lambert,
    ``c \cdot (a + (1 - a) |n \cdot l|)`` with ambient ``a = 0.3`` and a head
    light ``l`` above and left of the viewer, using interpolated vertex
    normals. Projection is orthographic and all views share one scale.

    Parameters
    ----------
    V : (n, 3) or (n, 2) array_like of float
        Vertex positions (2-D input lies in the ``z = 0`` plane).
    F : (m, 3) array_like of int
        Triangles.
    scalars : (n,) or (m,) array_like of float, optional
        A field to show as colour; without it the mesh is drawn in ``color``.
    per : {"vertex", "face"}
        Where ``scalars`` lives. Isolines of a per-face field use the mean of
        the faces around each vertex.
    cmap : str, optional
        A map in :data:`ddgkit.render.COLORMAPS`; default ``"coolwarm"`` when
        ``diverging`` and ``"viridis"`` otherwise.
    limits : None, "robust" or (lo, hi)
        Colour limits, see :func:`~ddgkit.render.color_limits`. Values outside
        are clipped to the end colours.
    diverging : bool
        Make the limits symmetric about ``center`` (signed curvature).
    center : float
        The value shown in the map's middle colour when ``diverging``.
    isolines : int or sequence of float, optional
        ``k`` draws ``k`` evenly spaced levels strictly inside the limits; a
        sequence gives the levels themselves.
    wireframe : bool
        Draw triangle edges.
    views : str, (azimuth, elevation) or sequence of them
        Named views (``"front"``, ``"side"``, ``"top"``, ``"iso"``, ...; see
        :data:`ddgkit.render.VIEWS`), tiled in a row (up to three) or a grid.
    width, height : int
        Size of the whole image in pixels, colour bar included; at most
        ``2**28`` supersampled pixels (``width * height * supersample**2``).
    supersample : int
        Render at this many times the resolution per axis and box-filter down
        (anti-aliasing); 1 turns it off.
    colorbar : bool, optional
        Draw a colour bar with tick labels; default: when ``scalars`` is given.
    label : str
        Text above the colour bar, e.g. ``"K (1/m^2)"``. The built-in font has
        ASCII letters, digits and common punctuation.
    background : "white", "black", "transparent", None or RGB(A) tuple
        ``"transparent"`` (or ``None``) returns RGBA with alpha = coverage.
    shading : bool
        Apply lighting; ``False`` shows the exact colour-map colours.
    color : (3,) sequence of float
        Mesh colour in ``[0, 1]`` when there are no scalars.

    Returns
    -------
    image : (height, width, 3) or (height, width, 4) numpy.ndarray of uint8
        Row 0 is the top. Four channels only for a transparent background.

    Raises
    ------
    MeshError
        On an invalid mesh (names the face or vertex).
    ParameterError
        On a wrong scalar length or a non-finite value (names the vertex or
        face), an unknown option, bad limits or sizes.

    See Also
    --------
    render_mesh_png : Render and write a PNG file.
    write_viewer : An interactive WebGL page of the same mesh and fields.

    Notes
    -----
    Cost is linear in the number of faces plus the number of pixels. Faces
    that cover no pixel centre are dropped before rasterisation, so fine
    meshes cost little more than coarse ones at the same image size.

    Examples
    --------
    >>> import numpy as np
    >>> from ddgkit.shapes import icosphere
    >>> V, F = icosphere(1.0, 2)
    >>> img = render_mesh(V, F, V[:, 2], width=64, height=48, colorbar=False)
    >>> img.shape, img.dtype
    ((48, 64, 3), dtype('uint8'))
    >>> bool((img[24, 32] != 255).any()), bool((img[0, 0] == 255).all())
    (True, True)
    """
    V, F = as_mesh(V, F)
    n, m = V.shape[0], F.shape[0]
    where = as_option(per, ("vertex", "face"), "per")
    width = as_count(width, "width", minimum=8)
    height = as_count(height, "height", minimum=8)
    ss = as_count(supersample, "supersample", minimum=1)
    if ss > 8:
        raise ParameterError(f"`supersample` must be at most 8; got {ss}", parameter="supersample")
    if width * height * ss * ss > _MAX_SAMPLES:
        raise ParameterError(
            f"image too large: `width` x `height` x `supersample`^2 = {width} x {height} x "
            f"{ss}^2 exceeds {_MAX_SAMPLES} samples; choose a smaller width/height",
            parameter="width",
        )
    diverging = as_flag(diverging, "diverging")
    center = as_real(center, "center")
    wireframe = as_flag(wireframe, "wireframe")
    shading = as_flag(shading, "shading")
    if cmap is None:
        cmap = "coolwarm" if diverging else "viridis"
    as_option(cmap, tuple(COLORMAPS), "cmap")
    bg = _parse_background(background)
    mesh_color = np.asarray(color, dtype=np.float64).ravel()
    if mesh_color.size != 3 or not np.all((mesh_color >= 0) & (mesh_color <= 1)):
        raise ParameterError(f"`color` must be RGB floats in [0, 1]; got {color!r}",
                             parameter="color")
    view_list = parse_views(views)

    vs = fs = None
    lo = hi = 0.0
    if scalars is not None:
        if where == "vertex":
            vs = as_vertex_values(scalars, n, name="scalars")
            if vs.ndim != 1:
                raise ParameterError(
                    f"`scalars` must be one value per vertex, shape ({n},); got {vs.shape}",
                    parameter="scalars",
                )
            data = vs[_used_vertices(F, n)] if m else vs
        else:
            fs = _as_face_values(scalars, m)
            data = fs
            cnt = np.bincount(F.ravel(), minlength=n).astype(np.float64)
            acc = np.bincount(F.ravel(), weights=np.repeat(fs, 3), minlength=n)
            vs = np.divide(acc, cnt, out=np.zeros(n), where=cnt > 0)
        lo, hi = color_limits(data, limits, diverging=diverging, center=center)
    elif isolines is not None:
        raise ParameterError("`isolines` need `scalars`", parameter="isolines")
    levels: FloatArray | None = None
    if isolines is not None:
        if isinstance(isolines, int | np.integer) and not isinstance(isolines, bool):
            k = as_count(isolines, "isolines", minimum=1)
            levels = lo + (hi - lo) / (k + 1) * np.arange(1, k + 1, dtype=np.float64)
        else:
            lv: FloatArray = np.sort(np.asarray(isolines, dtype=np.float64).ravel())
            if lv.size == 0 or not np.isfinite(lv).all():
                raise ParameterError("`isolines` must be a count or finite levels",
                                     parameter="isolines")
            levels = lv
    show_bar = (scalars is not None) if colorbar is None else bool(colorbar)
    if show_bar and scalars is None:
        raise ParameterError("`colorbar` needs `scalars`", parameter="colorbar")

    lay = _colorbar_layout(lo, hi, label, height) if show_bar else None
    bar_w = lay["width"] if lay else 0
    if width - bar_w < 8:
        raise ParameterError(
            f"`width` {width} leaves no room for the mesh beside a {bar_w}-pixel colour bar",
            parameter="width",
        )
    rows, cols = _grid_shape(len(view_list))
    pw, ph = (width - bar_w) // cols, height // rows
    if pw < 4 or ph < 4:
        raise ParameterError(f"image too small for {len(view_list)} views", parameter="views")

    used = _used_vertices(F, n) if m else np.arange(n)
    Vu = V[used] if used.size else np.zeros((1, 3))
    ctr = 0.5 * (Vu.min(0) + Vu.max(0))
    rotations = [view_rotation(v) for v in view_list]
    # one scale for all views: the largest that fits every view's projection
    fit = np.inf
    for R in rotations:
        ext = np.abs((Vu - ctr) @ R[:2].T).max(axis=0)
        ext = np.where(ext > 0, ext, np.inf)
        fit = min(fit, pw / (2.0 * ext[0]), ph / (2.0 * ext[1]))
    if not np.isfinite(fit):  # a single point
        fit = 1.0
    scale = 0.92 * ss * fit

    style: dict[str, Any] = dict(
        cmap=cmap, limits=(lo, hi), levels=levels, wireframe=bool(wireframe),
        shading=bool(shading), color=mesh_color, normals=_vertex_normals(V, F) if m else V * 0,
        line_half_width=0.75 * ss, supersample=ss,
        face_rgb=_lookup(cmap, (fs - lo) / (hi - lo)) if fs is not None else None,
    )
    C = 3 if bg[3] == 1.0 else 4
    img = np.zeros((height, width, 4))
    img[:] = bg
    for i in range(len(view_list)):
        r, c = divmod(i, cols)
        rgb, cov = _render_view(V, F, rotations[i], ctr, scale, pw * ss, ph * ss, vs, fs, style)
        rgb = rgb.reshape(ph, ss, pw, ss, 3).mean(axis=(1, 3))
        cov = cov.reshape(ph, ss, pw, ss).mean(axis=(1, 3))
        tile = img[r * ph : (r + 1) * ph, c * pw : (c + 1) * pw]
        # rgb is premultiplied (colour x coverage; empty samples are 0): "over" the background
        alpha = cov + (1.0 - cov) * bg[3]
        premult = rgb + ((1.0 - cov) * bg[3])[..., None] * bg[:3]
        tile[..., 3] = alpha
        safe = np.where(alpha > 0, alpha, 1.0)[..., None]  # PNG stores straight alpha
        tile[..., :3] = np.where(alpha[..., None] > 0, premult / safe, bg[:3])
    if lay is not None:
        lum = float(bg[:3] @ [0.299, 0.587, 0.114]) if bg[3] > 0 else 1.0
        ink = np.array([0.0, 0.0, 0.0, 1.0]) if lum > 0.5 else np.array([1.0, 1.0, 1.0, 1.0])
        _draw_colorbar(img, width - bar_w, lay, lo, hi, cmap, label, ink)
    return np.round(np.clip(img[..., :C], 0.0, 1.0) * 255.0).astype(np.uint8)


def _used_vertices(F: IndexArray, n: int) -> IndexArray:
    mask = np.zeros(n, dtype=bool)
    mask[F.ravel()] = True
    return np.flatnonzero(mask)


def _as_face_values(values: ArrayLike, m: int) -> FloatArray:
    a = np.asarray(values)
    if a.dtype.kind not in "biuf" or a.shape != (m,):
        raise ParameterError(
            f"`scalars` with per='face' must have shape ({m},) (one per face); got "
            f"{a.shape} of dtype {a.dtype}",
            parameter="scalars",
        )
    a = a.astype(np.float64)
    bad = ~np.isfinite(a)
    if bad.any():
        f = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"`scalars` at face {f} is not finite", parameter="scalars", face=f)
    return a


def render_mesh_png(
    path: str | os.PathLike[str],
    V: ArrayLike,
    F: ArrayLike,
    scalars: ArrayLike | None = None,
    **options: Any,
) -> Path:
    """Render a mesh with :func:`render_mesh` and write the picture as PNG.

    Parameters
    ----------
    path : str or path-like
        Output file.
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    scalars : (n,) or (m,) array_like of float, optional
        Field shown as colour.
    **options
        Keyword options of :func:`render_mesh` (``views``, ``cmap``,
        ``isolines``, ``label``, ...).

    Returns
    -------
    path : pathlib.Path
        The file written.

    Raises
    ------
    MeshError, ParameterError
        As :func:`render_mesh`.
    OSError
        If the file cannot be written.

    Examples
    --------
    >>> import os, tempfile
    >>> from ddgkit.shapes import torus
    >>> V, F = torus(2.0, 0.7, 24, 12)
    >>> out = render_mesh_png(os.path.join(tempfile.mkdtemp(), "t.png"), V, F, V[:, 2],
    ...                       width=96, height=64, views=("front", "top"))
    >>> out.stat().st_size > 0
    True
    """
    return save_png(path, render_mesh(V, F, scalars, **options))

