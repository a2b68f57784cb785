"""Software rendering of triangle meshes to images, in vectorised NumPy (no GL).

The pipeline, per view:

1. *Frame* the mesh: an exact power-of-two rescaling to unit size (so huge or
   tiny coordinates cannot overflow), the front measured from the mesh
   (:func:`ddgkit.render.camera.front_view`), and each named view taken
   relative to it. A view that sees the mesh edge-on (a flat mesh from the
   side) is tipped by 45 degrees and its title says so; a view in which the
   mesh would be tiny at the scale the views share (a needle seen end-on) is
   zoomed, and its title gives the factor.
2. *Project* the vertices orthographically into a supersampled pixel grid
   (camera frame of :mod:`ddgkit.render.camera`; larger camera ``z`` is nearer).
3. *Rasterise* with a z-buffer. Triangles are binned by the size of their
   pixel bounding box (on a ladder 1, 2, 3, 4, 6, 8, 12, ...), so that each bin
   tests all candidate pixel centres of many triangles at once with
   barycentric coordinates. Triangles thinner than a sample are widened to
   half a sample on each side, so slivers and needles still show. Depth is
   resolved with ``np.minimum.at`` on a depth buffer, and the buffer keeps
   only the id of the nearest face.
4. *Shade* every covered pixel (deferred shading): its barycentric
   coordinates are recomputed from the face id, and normals and scalars are
   interpolated per pixel. The colour map is therefore applied per pixel (not
   to vertex colours), which keeps isolines and colour gradients sharp.
   Lighting is two-sided Lambert from a head light above and left of the
   viewer plus ambient light; there is no specular term.
5. *Resolve* the supersampled image by box filtering (anti-aliasing), then
   write the words (view names, colour bar with quantity, range, clipping
   and unreachable values) and the marks (source vertices) with Pillow.

A view that would show fewer than :data:`MIN_MESH_PIXELS` mesh pixels is an
error, not a blank picture.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal, NamedTuple

import numpy as np
from PIL import Image, ImageDraw

from .._frame import unit_frame
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import (
    as_count,
    as_flag,
    as_indices,
    as_mesh,
    as_option,
    as_real,
    as_vertex_values,
    mesh_function,
)
from ..errors import MeshError, ParameterError
from . import _font
from .camera import View, parse_views, resolve_front, view_angles, view_rotation
from .colormaps import COLORMAPS, UNREACHABLE_COLOR, ColorScale, _lookup, color_scale
from .png import png_bytes, save_png

__all__ = ["MIN_MESH_PIXELS", "RenderedImage", "render_mesh", "render_mesh_png", "save_png"]

#: a view must show at least this many mesh pixels, or rendering fails
MIN_MESH_PIXELS = 5
#: a view whose projected area is below this fraction of the surface area is edge-on
_EDGE_ON = 0.02
#: tips tried, in order, for an edge-on view: (azimuth, elevation) added in degrees
_TIPS = ((0.0, 45.0), (45.0, 0.0), (45.0, 45.0))
#: a view is zoomed when the shared scale would draw it this many times too small
_ZOOM_AT = 4.0


class RenderedImage(np.ndarray):
    """A rendered picture: a ``uint8`` NumPy array that notebooks show inline.

    Everything an array does works as before; Jupyter and IPython call
    :meth:`_repr_png_` to display it.
    """

    def _repr_png_(self) -> bytes:
        """The picture as PNG bytes (for IPython's rich display)."""
        return png_bytes(np.asarray(self))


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
_OVERLAY_COLOR = (0.05, 0.05, 0.05)
#: the two colours of the checkerboard texture
_CHECKER = np.array([[0.93, 0.93, 0.93], [0.85, 0.33, 0.10]])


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


def _rasterize(
    P: FloatArray, F: IndexArray, W: int, H: int
) -> tuple[IndexArray, FloatArray, FloatArray]:
    """Z-buffer: id of the nearest face at each pixel centre (-1 if none).

    ``P`` holds pixel coordinates (x right, y down, pixel ``(i, j)`` has its
    centre at ``(i + 0.5, j + 0.5)``) and depth in column 2 (larger = nearer).
    Returns ``fid`` (H*W,), the barycentric coefficients of every face and the
    depth buffer (``-z`` of the nearest face, ``inf`` where none).

    A face whose smallest altitude is under one sample is widened: a centre
    within half a sample of it counts as inside (``l_k >= -|grad l_k| / 2``),
    so that slivers and needles cover pixels instead of slipping between them.
    """
    coef, det = _face_coefficients(P, F)
    T = P[F]  # (m, 3, 3)
    g1 = np.hypot(coef[:, 0, 0], coef[:, 0, 1])
    g2 = np.hypot(coef[:, 1, 0], coef[:, 1, 1])
    g0 = np.hypot(coef[:, 0, 0] + coef[:, 1, 0], coef[:, 0, 1] + coef[:, 1, 1])
    thin = np.maximum(np.maximum(g0, g1), g2) > 1.0  # 1 / |grad l_k| is altitude k
    grow = np.where(thin, 0.5, 0.0)
    M0, M1, M2 = grow * g0, grow * g1, grow * g2
    ix0 = np.ceil(T[:, :, 0].min(1) - 0.5 - grow)
    ix1 = np.floor(T[:, :, 0].max(1) - 0.5 + grow)
    iy0 = np.ceil(T[:, :, 1].min(1) - 0.5 - grow)
    iy1 = np.floor(T[:, :, 1].max(1) - 0.5 + grow)
    ix0, iy0 = np.maximum(ix0, 0), np.maximum(iy0, 0)
    ix1, iy1 = np.minimum(ix1, W - 1), np.minimum(iy1, H - 1)
    live = (ix1 >= ix0) & (iy1 >= iy0) & (det != 0) & np.isfinite(det)
    faces = np.flatnonzero(live)
    fid = np.full(H * W, -1, dtype=np.int64)
    depth = np.full(H * W, np.inf)
    if faces.size == 0:
        return fid, coef, depth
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
            coef[:, 1, 1], coef[:, 1, 2], za, zb, zc, M0 + 1e-9, M1 + 1e-9, M2 + 1e-9]
    X0, Y0, A1, B1, C1, A2, B2, C2, ZA, ZB, ZC, E0, E1, E2 = (c[faces] for c in cols)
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
            inside = (l1 >= -E1[sl, None]) & (l2 >= -E2[sl, None]) & (
                l1 + l2 <= 1.0 + E0[sl, None])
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
    return fid, coef, depth


def _texture_colors(u: FloatArray, v: FloatArray, p: float, style: str) -> FloatArray:
    """Checkerboard (two colours) or polar (hue by angle, dark rings by radius) colours."""
    if style == "checker":
        parity = (np.floor(u / p) + np.floor(v / p)).astype(np.int64) % 2
        return _CHECKER[parity].astype(np.float32)
    a = np.arctan2(v, u)
    col = 0.5 + 0.4 * np.cos(a[:, None] - np.array([0.0, 2.0944, 4.1888])[None, :])
    ring = np.floor(np.hypot(u, v) / p).astype(np.int64) % 2 == 1
    col[ring] *= 0.55
    return col.astype(np.float32)


def _draw_segments(rgb: FloatArray, cov: np.ndarray, depth: FloatArray, segs: FloatArray,
                   R: FloatArray, scale: float, W: int, H: int, color: FloatArray,
                   radius: float) -> None:
    """Paint 3D segments (unit frame) into the samples, hidden where behind the z-buffer.

    Each segment is sampled every half sample; a sample point is drawn (a disc
    of ``radius`` samples) where its depth is at most the surface's plus
    ``2 radius + 1`` samples.
    """
    A = segs[:, 0] @ R.T * scale
    B = segs[:, 1] @ R.T * scale
    A[:, 0] += W / 2
    A[:, 1] = H / 2 - A[:, 1]
    B[:, 0] += W / 2
    B[:, 1] = H / 2 - B[:, 1]
    steps = np.maximum(2, np.ceil(2.0 * np.hypot(*(B - A)[:, :2].T)).astype(np.int64) + 1)
    steps = np.minimum(steps, 4 * max(W, H))
    seg = np.repeat(np.arange(len(A)), steps)
    start = np.r_[0, np.cumsum(steps)[:-1]]
    t = (np.arange(seg.size) - np.repeat(start, steps)) / np.repeat(steps - 1, steps)
    Q = A[seg] + t[:, None] * (B[seg] - A[seg])
    r = int(np.ceil(radius))
    off = np.arange(-r, r + 1)
    ox, oy = np.meshgrid(off, off)
    disc = ox**2 + oy**2 <= radius**2 + 0.25
    ox, oy = ox[disc], oy[disc]
    xi = np.floor(Q[:, 0]).astype(np.int64)
    yi = np.floor(Q[:, 1]).astype(np.int64)
    inside = (xi >= 0) & (xi < W) & (yi >= 0) & (yi < H)
    xi, yi, zq = xi[inside], yi[inside], -Q[inside, 2]
    visible = zq <= depth[yi * W + xi] + 2.0 * radius + 1.0
    xi, yi = xi[visible], yi[visible]
    X = (xi[:, None] + ox[None, :]).ravel()
    Y = (yi[:, None] + oy[None, :]).ravel()
    ok = (X >= 0) & (X < W) & (Y >= 0) & (Y < H)
    pix = np.unique(Y[ok] * W + X[ok])
    rgb[pix] = color
    cov[pix] = True


def _as_segments(lines: ArrayLike) -> FloatArray:
    a = np.asarray(lines)
    if a.dtype.kind not in "biuf" or a.ndim != 3 or a.shape[1:] != (2, 3):
        raise ParameterError(f"`lines` must be a (k, 2, 3) array of segment end points; got "
                             f"shape {a.shape} of dtype {a.dtype}", parameter="lines")
    a = a.astype(np.float64)
    bad = ~np.isfinite(a).all(axis=(1, 2))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"`lines` segment {i} is not finite", parameter="lines", index=i)
    return a


def _as_texture(texture: ArrayLike, n: int) -> FloatArray:
    a = np.asarray(texture)
    if a.dtype.kind == "c" and a.shape == (n,):
        a = np.stack([a.real, a.imag], axis=1)
    if a.dtype.kind not in "biuf" or a.shape != (n, 2):
        raise ParameterError(f"`texture` must be {n} complex numbers or an ({n}, 2) array of "
                             f"surface coordinates; got shape {a.shape} of dtype {a.dtype}",
                             parameter="texture")
    a = a.astype(np.float64)
    bad = ~np.isfinite(a).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"`texture` at vertex {i} is not finite", parameter="texture",
                             vertex=i)
    return a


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
    scale: float,
    W: int,
    H: int,
    vs: FloatArray | None,
    fs: FloatArray | None,
    style: dict[str, Any],
    marks: IndexArray | None,
) -> tuple[FloatArray, FloatArray, list[tuple[float, float]]]:
    """Render one view at (H, W) samples (``V`` centred at the origin).

    Returns RGB (H, W, 3), coverage (H, W) and the sample positions of the
    marked vertices that are visible (not behind the surface).
    """
    C = V @ R.T
    P = np.zeros_like(C)
    P[:, 0] = W / 2 + C[:, 0] * scale
    P[:, 1] = H / 2 - C[:, 1] * scale
    P[:, 2] = C[:, 2] * scale
    fid, coef, depth = _rasterize(P, F, W, H)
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
        cs: ColorScale | None = style["scale"]
        unreachable = None
        s = None
        if vs is not None:
            bad = style["unreachable"]  # (n,) bool: +inf at the vertex
            vfin = style["finite_vs"]
            s = l0 * vfin[Fc[:, 0]] + l1 * vfin[Fc[:, 1]] + l2 * vfin[Fc[:, 2]]
            if bad is not None:  # a pixel takes the reach of its nearest corner
                k = np.argmax(np.stack([l0, l1, l2], axis=1), axis=1)
                unreachable = bad[Fc[np.arange(k.size), k]]
        if style["uv"] is not None:
            uvc = style["uv"][Fc]  # (k, 3, 2)
            u = l0 * uvc[:, 0, 0] + l1 * uvc[:, 1, 0] + l2 * uvc[:, 2, 0]
            v = l0 * uvc[:, 0, 1] + l1 * uvc[:, 1, 1] + l2 * uvc[:, 2, 1]
            col = _texture_colors(u, v, style["period"], style["texture"])
        elif fs is not None:
            col = style["face_rgb"][f]
        elif s is not None and cs is not None:
            col = _lookup(cs.cmap, (s - cs.lo) / (cs.hi - cs.lo))
            if unreachable is not None:
                col[unreachable] = UNREACHABLE_COLOR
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
            iv = style["finite_vs"][Fc]  # (k, 3) corner values
            gx = (iv[:, 1] - iv[:, 0]) * cf[:, 0, 0] + (iv[:, 2] - iv[:, 0]) * cf[:, 1, 0]
            gy = (iv[:, 1] - iv[:, 0]) * cf[:, 0, 1] + (iv[:, 2] - iv[:, 0]) * cf[:, 1, 1]
            g = np.hypot(gx, gy)
            dist = _level_distance(s, style["levels"])
            on = (g > 0) & (dist < half * g)
            if style["unreachable"] is not None:
                on &= ~style["unreachable"][Fc].any(axis=1)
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
    if style["segments"] is not None and style["segments"].size:
        _draw_segments(rgb, cov, depth, style["segments"], R, scale, W, H,
                       style["line_color"], style["line_radius"])
    seen: list[tuple[float, float]] = []
    if marks is not None and marks.size:
        x, y, z = P[marks, 0], P[marks, 1], P[marks, 2]
        inside = (x >= 0) & (x < W) & (y >= 0) & (y < H)
        for xi, yi, zi in zip(x[inside], y[inside], z[inside], strict=True):
            d = depth[int(yi) * W + int(xi)]
            if -zi <= d + 0.02 * max(W, H):  # in front of (or on) the nearest surface
                seen.append((float(xi), float(yi)))
    return rgb.reshape(H, W, 3), cov.reshape(H, W).astype(np.float64), seen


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


def _font_size(width: int, height: int) -> int:
    """Text height in pixels for a picture of this size (legible at 300 px, not loud at 2000)."""
    return int(np.clip(round(min(0.75 * width, height) / 38), 11, 40))


def _colorbar_layout(
    cs: ColorScale, label: str, width: int, height: int, mark_label: str = ""
) -> dict[str, Any]:
    """Where the colour bar's parts go: a column ``width`` wide on the right of the picture."""
    size = _font_size(width, height)
    ticks = _nice_ticks(cs.lo, cs.hi)
    texts = _format_ticks(ticks)
    pad = max(4, size // 2)
    bar_w = max(10, size)
    tick_w = max((_font.text_width(t, size) for t in texts), default=0)
    col_w = pad + bar_w + size // 3 + pad // 2 + tick_w + pad
    small = max(9, int(round(size * 0.8)))
    notes = cs.notes()
    want = max([_font.text_width(label, size)] + [_font.text_width(t, small) for t in notes])
    text_w = int(np.clip(want, col_w - 2 * pad, max(col_w - 2 * pad, 0.2 * width)))
    extra = []
    if cs.n_unreachable:
        extra.append(f"unreachable (inf): {cs.n_unreachable}")
    if mark_label:
        extra.append(mark_label)
    label_lines = _font.wrap_text(label, size, text_w) if label else []
    note_lines = [ln for t in notes for ln in _font.wrap_text(t, small, text_w)]
    swatch = small
    extra_lines = [_font.fit_text(t, small, text_w - swatch - 4) for t in extra]
    total = max(col_w, text_w + 2 * pad)
    return dict(size=size, small=small, ticks=ticks, texts=texts, bar_w=bar_w, pad=pad,
                width=total, label_lines=label_lines, note_lines=note_lines,
                extra_lines=extra_lines, extra_kinds=(["inf"] if cs.n_unreachable else [])
                + (["mark"] if mark_label else []), swatch=swatch)


def _bar_span(lay: dict[str, Any], cs: ColorScale, height: int) -> tuple[int, int]:
    """Top and bottom rows of the colour gradient."""
    lh, sh = _font.line_height(lay["size"]), _font.line_height(lay["small"])
    arrow = lay["bar_w"] if (cs.clipped_low or cs.clipped_high) else 0
    top = lay["pad"] + lh * len(lay["label_lines"]) + lay["size"] // 2 + arrow
    bottom = height - lay["pad"] - sh * (len(lay["note_lines"]) + len(lay["extra_lines"]))
    bottom -= lay["size"] // 2 + arrow
    return top, bottom


def _fill_colorbar(img: FloatArray, x0: int, lay: dict[str, Any], cs: ColorScale) -> None:
    """Paint the exact map colours of the gradient (before the words are drawn)."""
    top, bottom = _bar_span(lay, cs, img.shape[0])
    if bottom - top < 8:
        return
    bx = x0 + lay["pad"]
    t = np.linspace(1.0, 0.0, bottom - top)
    img[top:bottom, bx : bx + lay["bar_w"], :3] = _lookup(cs.cmap, t)[:, None, :]
    img[top:bottom, bx : bx + lay["bar_w"], 3] = 1.0


def _draw_colorbar(draw: ImageDraw.ImageDraw, height: int, x0: int, lay: dict[str, Any],
                   cs: ColorScale, ink: tuple[int, ...]) -> None:
    """The words and lines of the colour bar: label, frame, ticks, extended ends, notes."""
    top, bottom = _bar_span(lay, cs, height)
    size, small, pad, bw = lay["size"], lay["small"], lay["pad"], lay["bar_w"]
    lh, sh = _font.line_height(size), _font.line_height(small)
    for i, line in enumerate(lay["label_lines"]):
        _font.draw_text(draw, line, x0 + pad, pad + i * lh, size, ink)
    if bottom - top < 8:
        return
    bx = x0 + pad
    draw.rectangle((bx - 1, top - 1, bx + bw, bottom), outline=ink)

    def end(y0: int, sign: int, t: float) -> None:  # an extended end: a triangle of that colour
        c = tuple(int(round(255 * v)) for v in _lookup(cs.cmap, np.array([t]))[0])
        tip = (bx + bw / 2 - 0.5, y0 + sign * bw)
        tri = [(bx - 1, y0), (bx + bw, y0), tip]
        draw.polygon(tri, fill=c + ink[3:], outline=ink)

    if cs.clipped_high:
        end(top - 1, -1, 1.0)
    if cs.clipped_low:
        end(bottom, 1, 0.0)
    tick_len = max(3, size // 3)
    for tv, text in zip(lay["ticks"], lay["texts"], strict=True):
        y = int(round(bottom - 1 - (tv - cs.lo) / (cs.hi - cs.lo) * (bottom - top - 1)))
        draw.line((bx + bw, y, bx + bw + tick_len, y), fill=ink, width=max(1, size // 12))
        _font.draw_text(draw, text, bx + bw + tick_len + pad // 2, y, size, ink, anchor="lm")
    arrow = bw if (cs.clipped_low or cs.clipped_high) else 0
    y = bottom + arrow + size // 2
    for line in lay["note_lines"]:
        _font.draw_text(draw, line, x0 + pad, y, small, ink)
        y += sh
    for kind, line in zip(lay["extra_kinds"], lay["extra_lines"], strict=True):
        sw = lay["swatch"]
        if kind == "inf":
            c = tuple(int(round(255 * v)) for v in UNREACHABLE_COLOR)
            draw.rectangle((x0 + pad, y + 2, x0 + pad + sw - 2, y + sw), fill=c + ink[3:],
                           outline=ink)
        else:
            _draw_mark(draw, x0 + pad + sw / 2 - 1, y + sw / 2 + 1, sw / 2 - 1, ink)
        _font.draw_text(draw, line, x0 + pad + sw + 4, y, small, ink)
        y += sh


class _Frame(NamedTuple):
    """Where the views of a picture go: supersampling, tile sizes, grid, words."""

    ss: int
    pw: int
    ph: int
    th: int
    cols: int
    width: int
    height: int
    bar_w: int
    tsize: int
    titles: bool


def _layout(cs: ColorScale | None, label: str, width: int, height: int, mlabel: str,
            count: int, show_titles: bool
            ) -> tuple[dict[str, Any] | None, int, int, int, int, int, int]:
    """Colour-bar layout, its width, grid columns, tile width and height, title height, text size.

    ``cs`` is None when there is no colour bar.
    """
    lay = _colorbar_layout(cs, label, width, height, mlabel) if cs is not None else None
    bar_w = lay["width"] if lay else 0
    if width - bar_w < 8:
        raise ParameterError(
            f"`width` {width} leaves no room for the picture beside a {bar_w}-pixel colour bar",
            parameter="width",
        )
    rows, cols = _grid_shape(count)
    pw, ph = (width - bar_w) // cols, height // rows
    tsize = _font_size(width, height)
    th = _font.line_height(tsize) + 4 if show_titles else 0
    if pw < 4 or ph - th < 4:
        raise ParameterError(f"image too small for {count} views", parameter="views")
    return lay, bar_w, cols, pw, ph, th, tsize


def _compose(
    one_view: Any, names: list[str], own: list[float], shared: float, fr: _Frame,
    bg: FloatArray, lay: dict[str, Any] | None, cs: ColorScale | None, what: str,
    why: str | None,
) -> RenderedImage:
    """Render every view, tile them over the background, add colour bar, titles and marks.

    ``one_view(i, fit)`` gives a view's supersampled premultiplied RGB, its coverage
    and its visible marks. A view showing fewer than :data:`MIN_MESH_PIXELS` pixels
    raises MeshError (``why`` says the likely cause; None turns the check off).
    """
    ss, pw, ph, th, cols = fr.ss, fr.pw, fr.ph, fr.th, fr.cols
    mh = ph - th
    C = 3 if bg[3] == 1.0 else 4
    img = np.zeros((fr.height, fr.width, 4))
    img[:] = bg
    seen_marks: list[tuple[float, float]] = []
    for i in range(len(names)):
        r, c = divmod(i, cols)
        fit = shared
        if own[i] > _ZOOM_AT * shared:
            fit = own[i]
            names[i] += f" (zoomed {own[i] / shared:.3g}\u00d7)"
        rgb, cov, seen = one_view(i, fit)
        rgb = rgb.reshape(mh, ss, pw, ss, 3).mean(axis=(1, 3))
        cov = cov.reshape(mh, ss, pw, ss).mean(axis=(1, 3))
        shown = int(np.count_nonzero(cov >= 0.5))
        if why is not None and shown < MIN_MESH_PIXELS:
            raise MeshError(
                f"view {names[i]!r} would show only {shown} {what} pixels (fewer than "
                f"{MIN_MESH_PIXELS}): {why} ({pw} x {mh} pixels per view)")
        tile = img[r * ph + th : (r + 1) * ph, c * pw : (c + 1) * pw]
        # rgb is premultiplied (colour x coverage; empty samples are 0): "over" the background
        alpha = cov + (1.0 - cov) * bg[3]
        premult = rgb + ((1.0 - cov) * bg[3])[..., None] * bg[:3]
        tile[..., 3] = alpha
        safe = np.where(alpha > 0, alpha, 1.0)[..., None]  # PNG stores straight alpha
        tile[..., :3] = np.where(alpha[..., None] > 0, premult / safe, bg[:3])
        seen_marks += [(c * pw + x / ss, r * ph + th + y / ss) for x, y in seen]
    x_bar = fr.width - fr.bar_w
    if lay is not None and cs is not None:
        _fill_colorbar(img, x_bar, lay, cs)
    out = np.round(np.clip(img[..., :C], 0.0, 1.0) * 255.0).astype(np.uint8)
    if fr.titles or lay is not None or seen_marks:
        lum = float(bg[:3] @ [0.299, 0.587, 0.114]) if bg[3] > 0 else 1.0
        ink: tuple[int, ...] = (0, 0, 0) if lum > 0.5 else (255, 255, 255)
        if C == 4:
            ink = ink + (255,)
        pic = Image.fromarray(out)
        draw = ImageDraw.Draw(pic)
        for xm, ym in seen_marks:
            _draw_mark(draw, xm, ym, max(4.0, fr.tsize * 0.4), ink)
        if fr.titles:
            for i, name in enumerate(names):
                r, c = divmod(i, cols)
                text = _font.fit_text(name, fr.tsize, pw - 8)
                _font.draw_text(draw, text, c * pw + pw / 2, r * ph + 2, fr.tsize, ink,
                                anchor="ma")
        if lay is not None and cs is not None:
            _draw_colorbar(draw, fr.height, x_bar, lay, cs, ink)
        out = np.asarray(pic).copy()
    return out.view(RenderedImage)


def _draw_mark(draw: ImageDraw.ImageDraw, x: float, y: float, r: float,
               ink: tuple[int, ...]) -> None:
    """A marked vertex: a white disc in a dark ring, visible on every colour map."""
    white = (255, 255, 255) + ink[3:]
    draw.ellipse((x - r, y - r, x + r, y + r), fill=white, outline=(0, 0, 0) + ink[3:],
                 width=max(2, int(r / 2.5)))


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


def _view_name(view: View) -> str:
    if isinstance(view, str):
        return view
    az, el = view
    return f"az {az:g}\u00b0, el {el:g}\u00b0"


def _frame_views(
    V: FloatArray, F: IndexArray, view_list: list[View], front: tuple[float, float]
) -> tuple[list[FloatArray], list[str]]:
    """Rotation and title of each view, relative to the mesh's front; edge-on views tipped."""
    R0 = view_rotation(front)
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])  # 2 * area * unit normal
    total = float(np.linalg.norm(N, axis=1).sum())
    rotations, names = [], []
    for view in view_list:
        az, el = view_angles(view)
        R = view_rotation((az, el)) @ R0
        name = _view_name(view)
        # twice the projected area is sum |N_f . d| over faces, d the direction to the camera
        if total > 0 and np.abs(N @ R[2]).sum() < _EDGE_ON * total:
            for da, de in _TIPS:
                Rt = view_rotation((az + da, el + de)) @ R0
                if np.abs(N @ Rt[2]).sum() >= _EDGE_ON * total:
                    R = Rt
                    how = (f"turned {da:g}\u00b0 and tipped {de:g}\u00b0" if da and de
                           else f"turned {da:g}\u00b0" if da else f"tipped {de:g}\u00b0")
                    name += f" (edge-on: {how})"
                    break
        rotations.append(R)
        names.append(name)
    return rotations, names


@mesh_function
def render_mesh(
    V: ArrayLike,
    F: ArrayLike,
    scalars: ArrayLike | None = None,
    *,
    per: Literal["vertex", "face"] = "vertex",
    cmap: str | None = None,
    limits: None | str | Sequence[float] = "robust",
    diverging: bool | None = None,
    center: float = 0.0,
    zero_below: float | None = None,
    colorscale: ColorScale | None = None,
    isolines: int | Sequence[float] | None = None,
    wireframe: bool = False,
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
    lines: ArrayLike | None = None,
    line_color: Sequence[float] = _OVERLAY_COLOR,
    line_width: float = 2.0,
    texture: ArrayLike | None = None,
    texture_period: float | None = None,
    texture_style: Literal["checker", "polar"] = "checker",
) -> RenderedImage:
    r"""Picture of a triangle mesh, optionally coloured by a scalar field.

    A scalar ``s`` is mapped to colour through the normalised value

    .. math::

        t = \operatorname{clip}\!\left(\frac{s - \ell}{u - \ell}, 0, 1\right)

    per pixel, with ``s`` interpolated linearly across each triangle (or held
    constant on it with ``per="face"``) and ``(l, u)`` from
    :func:`~ddgkit.render.color_scale` (the same limits the viewer and the
    report use). Shading is two-sided Lambert,
    ``c \cdot (a + (1 - a) |n \cdot l|)`` with ambient ``a = 0.3`` and a head
    light ``l`` above and left of the viewer, using interpolated vertex
    normals. Projection is orthographic and the views share one scale (a view
    in which the mesh would be over four times too small is zoomed, and its
    title says so).

    Parameters
    ----------
    V : (n, 3) or (n, 2) array_like of float
        Vertex positions (2-D input lies in the ``z = 0`` plane).
    F : (m, 3) array_like of int
        Triangles.
    scalars : (n,) or (m,) array_like of float, optional
        A field to show as colour; without it the mesh is drawn in ``color``.
        ``+inf`` marks unreachable vertices (or faces): they are drawn in
        :data:`~ddgkit.render.colormaps.UNREACHABLE_COLOR` and named on the
        colour bar; NaN and ``-inf`` are errors.
    per : {"vertex", "face"}
        Where ``scalars`` lives. Isolines of a per-face field use the mean of
        the faces around each vertex.
    cmap : str, optional
        A map in :data:`ddgkit.render.COLORMAPS`; default ``"coolwarm"`` when
        diverging and ``"heat"`` otherwise.
    limits : None, "robust" or (lo, hi)
        Colour limits, see :func:`~ddgkit.render.color_scale`. Values outside
        take the end colours and the bar shows an extended end and the rule.
    diverging : bool, optional
        Symmetric limits about ``center`` with a diverging map; default: when
        the field has both signs.
    center : float
        The value shown in the map's middle colour when diverging.
    zero_below : float, optional
        Noise floor: values with ``|s| <= zero_below`` are drawn as zero (see
        :func:`~ddgkit.render.noise_floor`).
    colorscale : ColorScale, optional
        A scale made by :func:`~ddgkit.render.color_scale`; it replaces
        ``cmap``, ``limits``, ``diverging``, ``center`` and ``zero_below``.
    isolines : int or sequence of float, optional
        ``k`` draws ``k`` evenly spaced levels strictly inside the limits; a
        sequence gives the levels themselves.
    wireframe : bool
        Draw triangle edges.
    views : str, (azimuth, elevation) or sequence of them
        Named views (``"front"``, ``"side"``, ``"top"``, ``"iso"``, ...; see
        :data:`ddgkit.render.VIEWS`) or angles, relative to ``front``, tiled in
        a row (up to three) or a grid. A view that sees the mesh edge-on is
        tipped by 45 degrees (the title says so).
    front : "auto", "world", a view name or (azimuth, elevation)
        Where the mesh's front is: ``"auto"`` measures it
        (:func:`~ddgkit.render.front_view`), ``"world"`` is the camera on
        ``+z``.
    titles : bool, optional
        Write each view's name above it; default: when there are several views.
    marks : (k,) array_like of int, optional
        Vertices to mark with a white disc in a dark ring (a geodesic source),
        where the surface does not hide them; named on the colour bar.
    mark_label : str, optional
        The name of the marks on the colour bar (default ``"marked vertex"``;
        e.g. ``"source vertex"``).
    width, height : int
        Size of the whole image in pixels, colour bar included; at most
        ``2**28`` supersampled pixels (``width * height * supersample**2``).
    supersample : int
        Render at this many times the resolution per axis and box-filter down
        (anti-aliasing); 1 turns it off.
    colorbar : bool, optional
        Draw a colour bar with ticks, the ``label``, the data range, the
        clipping rule and the unreachable colour; default: when ``scalars`` is
        given.
    label : str
        Quantity and units above the colour bar, e.g. ``"K (1/m\u00b2)"``.
    background : "white", "black", "transparent", None or RGB(A) tuple
        ``"transparent"`` (or ``None``) returns RGBA with alpha = coverage.
    shading : bool
        Apply lighting; ``False`` shows the exact colour-map colours.
    color : (3,) sequence of float
        Mesh colour in ``[0, 1]`` when there are no scalars.
    lines : (k, 2, 3) array_like of float, optional
        Line segments in the coordinates of ``V`` drawn over the surface (the
        arrows of :func:`~ddgkit.render.tangent_arrows`, the polyline of
        :func:`~ddgkit.render.path_segments`). A segment point is drawn where
        it is not behind the surface (depth test with a tolerance of one
        line width), so arrows on the far side do not show.
    line_color : (3,) sequence of float
        Their colour in ``[0, 1]``.
    line_width : float
        Their width in output pixels.
    texture : (n,) array_like of complex or (n, 2) array_like of float, optional
        Surface coordinates per vertex (a log map, :meth:`ddgkit.VectorHeatSolver.log_map`),
        interpolated per pixel and drawn as a texture instead of ``scalars``:
        ``"checker"``, squares of side ``texture_period`` in two colours
        (parity of ``floor(u / p) + floor(v / p)``); ``"polar"``, hue by the
        angle ``atan2(v, u)`` (a periodic map) with dark rings where
        ``floor(|(u, v)| / p)`` is odd.
    texture_period : float, optional
        The period ``p`` (units of the coordinates); default a tenth of the
        largest ``|(u, v)|``.
    texture_style : {"checker", "polar"}
        The texture.

    Returns
    -------
    image : (height, width, 3) or (height, width, 4) RenderedImage of uint8
        A NumPy array (row 0 is the top; four channels only for a transparent
        background) that Jupyter displays as a picture.

    Raises
    ------
    MeshError
        On an invalid mesh (names the face or vertex), or when a view would
        show fewer than :data:`MIN_MESH_PIXELS` mesh pixels (all faces
        degenerate, or the picture too small).
    ParameterError
        On a wrong scalar length or a NaN value (names the vertex or face),
        an unknown option, bad limits or sizes.

    See Also
    --------
    render_mesh_png : Render and write a PNG file.
    write_viewer : An interactive WebGL page of the same mesh and fields.

    Notes
    -----
    Cost is linear in the number of faces plus the number of pixels. Faces
    that cover no pixel centre are dropped before rasterisation, so fine
    meshes cost little more than coarse ones at the same image size. A mesh
    with no faces draws the background only.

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
    if diverging is not None:
        diverging = as_flag(diverging, "diverging")
    center = as_real(center, "center")
    wireframe = as_flag(wireframe, "wireframe")
    shading = as_flag(shading, "shading")
    if cmap is not None:
        as_option(cmap, tuple(COLORMAPS), "cmap")
    bg = _parse_background(background)
    mesh_color = np.asarray(color, dtype=np.float64).ravel()
    if mesh_color.size != 3 or not np.all((mesh_color >= 0) & (mesh_color <= 1)):
        raise ParameterError(f"`color` must be RGB floats in [0, 1]; got {color!r}",
                             parameter="color")
    view_list = parse_views(views)
    color_scale(np.zeros(0), limits)  # validate `limits` even without scalars
    if not (isinstance(front, str) and front == "auto"):
        resolve_front(front, V, F)  # validate `front` before any work
    mark_ids = None
    if marks is not None:
        mark_ids = as_indices(marks, n, name="marks")
    segs = None if lines is None else _as_segments(lines)
    ink_rgb = np.asarray(line_color, dtype=np.float64).ravel()
    if ink_rgb.size != 3 or not np.all((ink_rgb >= 0) & (ink_rgb <= 1)):
        raise ParameterError(f"`line_color` must be RGB floats in [0, 1]; got {line_color!r}",
                             parameter="line_color")
    lw = as_real(line_width, "line_width")
    if not lw > 0:
        raise ParameterError(f"`line_width` must be positive; got {lw}", parameter="line_width")
    uv = None
    period = 1.0
    tstyle = as_option(texture_style, ("checker", "polar"), "texture_style")
    if texture is not None:
        if scalars is not None:
            raise ParameterError("give `scalars` or `texture`, not both", parameter="texture")
        uv = _as_texture(texture, n)
        if texture_period is None:
            rad = np.hypot(uv[:, 0], uv[:, 1])
            period = float(rad.max()) / 10.0 if rad.size and rad.max() > 0 else 1.0
        else:
            period = as_real(texture_period, "texture_period")
            if not period > 0:
                raise ParameterError(f"`texture_period` must be positive; got {period}",
                                     parameter="texture_period")

    vs = fs = None
    cs: ColorScale | None = None
    unreachable = None
    if scalars is not None:
        if where == "vertex":
            raw = _with_inf(scalars)
            vs = as_vertex_values(np.where(raw == np.inf, 0.0, raw) if raw is not None
                                  else scalars, n, name="scalars")
            if vs.ndim != 1:
                raise ParameterError(
                    f"`scalars` must be one value per vertex, shape ({n},); got {vs.shape}",
                    parameter="scalars",
                )
            if raw is not None:
                vs[raw == np.inf] = np.inf
            data = vs[_used_vertices(F, n)] if m else vs
        else:
            fs = _as_face_values(scalars, m)
            data = fs
            fin = np.where(np.isfinite(fs), fs, 0.0)
            cnt = np.bincount(F.ravel(), minlength=n).astype(np.float64)
            acc = np.bincount(F.ravel(), weights=np.repeat(fin, 3), minlength=n)
            vs = np.divide(acc, cnt, out=np.zeros(n), where=cnt > 0)
        cs = colorscale if colorscale is not None else color_scale(
            data, limits, diverging=diverging, center=center, cmap=cmap, zero_below=zero_below)
        if np.isinf(vs).any():
            unreachable = vs == np.inf
    elif isolines is not None:
        raise ParameterError("`isolines` need `scalars`", parameter="isolines")
    lo, hi = (cs.lo, cs.hi) if cs is not None else (0.0, 1.0)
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
    show_titles = len(view_list) > 1 if titles is None else bool(titles)

    mlabel = (mark_label or "marked vertex") if (mark_ids is not None and mark_ids.size) else ""
    lay, bar_w, cols, pw, ph, th, tsize = _layout(
        cs if show_bar else None, label, width, height, mlabel, len(view_list), show_titles)
    mh = ph - th  # the mesh's part of a tile

    # an exact power-of-two frame centred on the bounding box: no overflow, no underflow
    Vf, fscale = unit_frame(V, F, center=True) if m else (V, 1.0)
    if m:
        Vf = Vf.copy()
        mask = np.zeros(n, dtype=bool)
        mask[F.ravel()] = True
        used = np.flatnonzero(mask)
        Vf[~mask] = 0.0  # unused vertices may be anything
    else:
        used = np.arange(n)
    segf = None
    if segs is not None:
        u0 = int(used[0]) if used.size else 0
        sc = float(fscale)
        shift = V[u0] - Vf[u0] * sc if n else np.zeros(3)
        segf = (segs - shift) / sc
    rotations, names = _frame_views(Vf, F, view_list, resolve_front(front, Vf, F)) if m else (
        [view_rotation(v) for v in view_list], [_view_name(v) for v in view_list])
    Vu = Vf[used] if used.size else np.zeros((1, 3))
    own = []
    for R in rotations:
        ext = np.abs(Vu @ R[:2].T).max(axis=0)
        ext = np.where(ext > 0, ext, np.inf)
        fit = min(pw / (2.0 * ext[0]), mh / (2.0 * ext[1]))
        own.append(fit if np.isfinite(fit) else 1.0)
    shared = min(own)

    vfin = None
    if vs is not None:
        vfin = cs.prepare(vs) if cs is not None else vs
        if unreachable is not None:
            top = cs.data_max if cs is not None and np.isfinite(cs.data_max) else 0.0
            vfin = np.where(unreachable, top, vfin)
    style: dict[str, Any] = dict(
        scale=cs, levels=levels, wireframe=bool(wireframe), unreachable=unreachable,
        finite_vs=vfin, shading=bool(shading), color=mesh_color,
        normals=_vertex_normals(Vf, F) if m else V * 0,
        line_half_width=0.75 * ss, supersample=ss,
        face_rgb=cs.colors(fs) if (fs is not None and cs is not None) else None,
        segments=segf, line_color=ink_rgb, line_radius=0.5 * lw * ss, uv=uv,
        period=period, texture=tstyle,
    )
    def one_view(i: int, fit: float) -> tuple[FloatArray, FloatArray, list[tuple[float, float]]]:
        return _render_view(Vf, F, rotations[i], 0.92 * ss * fit, pw * ss, mh * ss,
                            vs, fs, style, mark_ids)

    frame = _Frame(ss=ss, pw=pw, ph=ph, th=th, cols=cols, width=width, height=height,
                   bar_w=bar_w, tsize=tsize, titles=show_titles)
    why = "the faces are degenerate (zero area) or the picture is too small" if m else None
    return _compose(one_view, names, own, shared, frame, bg, lay, cs, "mesh", why)


def _with_inf(values: Any) -> FloatArray | None:
    """The values as float if they hold ``+inf`` (unreachable), else None (validated later)."""
    try:
        a = np.asarray(values)
    except (TypeError, ValueError):
        return None
    if a.dtype.kind != "f" or not np.isposinf(a).any():
        return None
    return a.astype(np.float64)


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
        raise ParameterError(f"`scalars` at face {f} is not finite (unreachable values, "
                             "+inf, are per vertex)", parameter="scalars", face=f)
    return a


@mesh_function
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

