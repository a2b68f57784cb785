r"""A self-contained interactive WebGL page for a mesh and its scalar fields.

:func:`write_viewer` writes one HTML file that needs no network and no
library. The mesh and every field are embedded compactly: positions and
field values quantised to 14 bits, triangle indices as 32-bit integers, each
array delta-coded (differences of consecutive entries, modulo the integer
range), split into byte planes, compressed with zlib and written as base64;
the page inflates them with the browser's own ``DecompressionStream``. A
140k-vertex mesh with ten fields takes under a quarter of the float32 page.

A point cloud (no faces) is drawn as splats (``gl.POINTS`` cut to discs, as
large as :func:`~ddgkit.render.render_points` draws them, shaded by PCA
normals), polygon edges (``edges=``) and vector arrows (``vectors=``) as
depth-tested lines over the surface.

The page's script (written for ddgkit, below) draws them with WebGL 2. It
opens on the mesh's front (:func:`ddgkit.render.front_view`, the view the PNG
renderer calls ``"front"``); drag orbits, the wheel zooms, double-click
returns to the front, a ``<select>`` switches the field, two number boxes
change the colour limits, a checkbox toggles isolines (drawn where the
normalised value crosses a level, widened by ``fwidth`` so that they stay
about one pixel wide at any zoom), and a click on the mesh reads out the
vertex under the pointer and the field's value there. Colour limits, maps
and the colour-bar notes come from :func:`~ddgkit.render.color_scale`, as in
the PNGs; unreachable vertices (``+inf``) are grey and named on the legend.

Every string embedded in the page is escaped: ``<``, ``>``, ``&``, U+2028 and
U+2029 become JSON ``\uXXXX`` escapes, so no file name, title, field name or
label can end the data element or start markup.

For programs and tests the page exposes ``window.ddgkitViewer`` with
``ready`` (true after the first frame), ``error`` (a message, or null),
``fields`` (the names), ``field`` (the current name), ``setField(name)``,
``setIsolines(on)``, ``setView(yaw, pitch, zoom)``, ``front`` (the front's
``[yaw, pitch]``), ``view()`` (the current ``[yaw, pitch, zoom]``),
``setLimits(lo, hi)`` (``null`` restores the field's own),
``pick(x, y)`` (the vertex and value under canvas pixel ``(x, y)``, also
shown in the panel, or null), ``pixels()`` (the canvas as base64 RGBA,
bottom row first), ``frames`` (frames drawn), ``kind`` (``"mesh"`` or
``"points"``), ``counts`` (vertices, faces, edges, arrows, lines) and
``showEdges(on)`` / ``showVectors(on)`` (the overlays). Opening
``page.html#field=NAME`` starts on that field.
"""

from __future__ import annotations

import base64
import html
import json
import os
import zlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._frame import unit_frame
from .._typing import ArrayLike, FloatArray
from .._validate import as_count, as_mesh, as_vertex_values, mesh_function
from ..errors import ParameterError
from .camera import resolve_front
from .colormaps import COLORMAPS, UNREACHABLE_COLOR, ColorScale, color_scale

__all__ = ["write_viewer", "viewer_html"]

#: quantisation steps of field values (14 bits; code _Q + 1 marks unreachable) and of
#: positions (14 bits: 1/8192 of the radius, a third of a pixel at the largest zoom)
_Q = 16382
_QP = 16383


def _pack(a: np.ndarray, dtype: str, *, delta: bool = True) -> dict[str, Any]:
    """Delta-code (modulo the integer range), split into byte planes, deflate, base64."""
    x = np.ascontiguousarray(a, dtype=dtype).ravel()
    d = np.diff(x, prepend=np.zeros(1, dtype=x.dtype)) if (delta and x.size) else x  # wraps
    w = x.dtype.itemsize
    planes = np.frombuffer(d.astype(dtype).tobytes(), dtype=np.uint8).reshape(-1, w).T
    return {"type": dtype[1:], "count": int(x.size), "delta": bool(delta),
            "data": base64.b64encode(zlib.compress(planes.tobytes(), 6)).decode("ascii")}


def _unpack(entry: dict[str, Any]) -> np.ndarray:
    """Inverse of :func:`_pack` (what the page's script does), for tests and tools."""
    dtype = "<" + entry["type"]
    w = np.dtype(dtype).itemsize
    raw = np.frombuffer(zlib.decompress(base64.b64decode(entry["data"])), dtype=np.uint8)
    d = np.frombuffer(raw.reshape(w, -1).T.tobytes(), dtype=dtype)
    return np.cumsum(d, dtype=d.dtype) if entry["delta"] else d.copy()


def _pack_faces(F: np.ndarray) -> list[dict[str, Any]]:
    """Triangles in an order that compresses well, as three packed columns.

    Each face starts at its smallest vertex (orientation kept) and the faces
    are sorted; the first corners are delta-coded, the other two stored as
    offsets from the first. The page draws faces in any order, so only the
    vertex numbering must be kept.
    """
    k = np.argmin(F, axis=1)
    rot = F[np.arange(F.shape[0])[:, None], (k[:, None] + np.arange(3)) % 3].astype(np.uint32)
    order = np.lexsort((rot[:, 1], rot[:, 0]))
    rot = rot[order]
    return [_pack(rot[:, 0], "<u4"), _pack(rot[:, 1] - rot[:, 0], "<u4", delta=False),
            _pack(rot[:, 2] - rot[:, 0], "<u4", delta=False)]


def _unpack_faces(entries: list[dict[str, Any]]) -> np.ndarray:
    """Inverse of :func:`_pack_faces`, up to the order of the faces."""
    a, b, c = (_unpack(e) for e in entries)
    return np.stack([a, a + b, a + c], axis=1)


def _json(data: Any) -> str:
    """JSON text safe inside a ``<script>`` element and as JavaScript."""
    text = json.dumps(data, separators=(",", ":"), ensure_ascii=True)
    for ch, esc in (("&", "\\u0026"), ("<", "\\u003c"), (">", "\\u003e"),
                    ("\u2028", "\\u2028"), ("\u2029", "\\u2029")):
        text = text.replace(ch, esc)
    return text


def _field_entry(name: str, values: FloatArray, cs: ColorScale, label: str) -> dict[str, Any]:
    v = cs.prepare(values)
    fin = np.isfinite(v)
    lo = float(v[fin].min()) if fin.any() else 0.0
    hi = float(v[fin].max()) if fin.any() else 0.0
    span = hi - lo
    q = np.full(v.shape, _Q + 1, dtype=np.uint16)  # unreachable
    q[fin] = np.round((v[fin] - lo) / span * _Q) if span > 0 else 0
    return {
        "name": name,
        "label": label or name,
        "values": _pack(q, "<u2"),
        "qlo": lo,
        "qhi": hi,
        "lo": cs.lo,
        "hi": cs.hi,
        "min": lo,
        "max": hi,
        "cmap": cs.cmap,
        "scale": cs.to_dict(),
    }


@mesh_function
def viewer_html(
    V: ArrayLike,
    F: ArrayLike,
    fields: Mapping[str, ArrayLike] | None = None,
    *,
    title: str = "ddgkit viewer",
    default_field: str | None = None,
    limits: None | str | Sequence[float] = "robust",
    diverging: bool | None = None,
    cmap: str | None = None,
    isolines: int = 10,
    labels: Mapping[str, str] | None = None,
    scales: Mapping[str, ColorScale] | None = None,
    front: Any = "auto",
    edges: ArrayLike | None = None,
    vectors: ArrayLike | None = None,
    lines: ArrayLike | None = None,
    normals: ArrayLike | None = None,
    point_radius: float | None = None,
) -> str:
    """Text of the viewer page that :func:`write_viewer` writes.

    Parameters
    ----------
    V, F, fields, title, default_field, limits, diverging, cmap, isolines, labels, scales, front
        As in :func:`write_viewer`.
    edges, vectors, lines, normals, point_radius
        As in :func:`write_viewer`.

    Returns
    -------
    page : str
        A complete HTML document.

    Raises
    ------
    MeshError, ParameterError
        As :func:`write_viewer`.

    Examples
    --------
    >>> page = viewer_html([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], {"x": [0, 1, 0]})
    >>> page.startswith("<!DOCTYPE html>"), "ddgkitViewer" in page, "http" in page
    (True, True, False)
    """
    V, F = as_mesh(V, F)
    n = V.shape[0]
    fields = {} if fields is None else dict(fields)
    labels = {} if labels is None else dict(labels)
    scales = {} if scales is None else dict(scales)
    isolines = as_count(isolines, "isolines", minimum=1)
    color_scale(np.zeros(0), limits)  # validate `limits` even when there are no fields
    if cmap is not None and cmap not in COLORMAPS:
        opts = ", ".join(repr(c) for c in COLORMAPS)
        raise ParameterError(f"`cmap` must be one of {opts}; got {cmap!r}", parameter="cmap")
    entries = []
    for name, values in fields.items():
        if not isinstance(name, str) or not name:
            raise ParameterError(f"field names must be non-empty strings; got {name!r}",
                                 parameter="fields")
        try:
            raw = np.asarray(values)
        except (TypeError, ValueError):
            raw = None  # as_vertex_values names the problem
        inf = None
        if raw is not None and raw.dtype.kind == "f" and raw.shape == (n,):
            inf = raw == np.inf
            values = np.where(inf, 0.0, raw)
        u = as_vertex_values(values, n, name=f"fields[{name!r}]")
        if u.ndim != 1:
            raise ParameterError(
                f"`fields[{name!r}]` must be one value per vertex, shape ({n},); got {u.shape}",
                parameter="fields",
            )
        if inf is not None:
            u[inf] = np.inf
        cs = scales.get(name) or color_scale(u, limits, diverging=diverging, cmap=cmap)
        entries.append(_field_entry(name, u, cs, labels.get(name, "")))
    if default_field is None:
        default_field = str(entries[0]["name"]) if entries else None
    elif default_field not in fields:
        raise ParameterError(
            f"`default_field` {default_field!r} is not one of the fields {list(fields)}",
            parameter="default_field",
        )
    # centre on the bounding box, scale to unit radius, quantise to 16 bits per coordinate;
    # without faces the vertices are a point cloud, every one of them drawn
    cloud = F.shape[0] == 0 and n > 0
    used = np.zeros(n, dtype=bool)
    used[F.ravel()] = True
    if cloud:
        used[:] = True
    Fu = np.arange(n)[:, None] if cloud else F  # the rows the frame is measured on
    Vf, fscale = unit_frame(V, Fu, center=True) if Fu.shape[0] else (V, 1.0)
    Vu = Vf[used] if used.any() else np.zeros((1, 3))
    ctr = 0.5 * (Vu.min(0) + Vu.max(0))
    radius = float(np.linalg.norm(Vu - ctr, axis=1).max()) or 1.0
    P = np.where(used[:, None], (Vf - ctr) / radius, 0.0)
    Pq = np.round((np.clip(P, -1.0, 1.0) + 1.0) * (_QP / 2)).astype(np.uint16)
    az, el = (0.0, 0.0) if cloud and isinstance(front, str) and front == "auto" else \
        resolve_front(front, Vf, F)
    u0 = int(np.flatnonzero(used)[0]) if used.any() else 0
    shift = V[u0] - Vf[u0] * fscale if n else np.zeros(3)

    def to_page(X: FloatArray) -> FloatArray:  # positions of V's units -> the page's frame
        return ((X - shift) / fscale - ctr) / radius

    overlay = _overlays(V, F, n, cloud, edges, vectors, lines, to_page)
    extra: dict[str, Any] = dict(overlay)
    if cloud:
        extra.update(_cloud_data(Vf, n, normals, point_radius, fscale, radius))
    data = {
        "title": title,
        "n": n,
        "m": int(F.shape[0]),
        "positions": _pack(Pq.T, "<u2"),  # planar: all x, then all y, then all z
        "levels": _Q,
        "plevels": _QP,
        "indices": _pack_faces(F),
        "fields": entries,
        "default": default_field,
        "isolines": isolines,
        "front": [float(-np.radians(az)), float(np.radians(el))],
        "unreachable": list(UNREACHABLE_COLOR),
        "colormaps": {k: [list(c) for c in v] for k, v in COLORMAPS.items()},
        "cloud": bool(cloud),
        **extra,
    }
    return (
        _PAGE.replace("@TITLE@", html.escape(title))
        .replace("@DATA@", _json(data))
        .replace("@SCRIPT@", _SCRIPT)
    )


def _overlays(V: FloatArray, F: Any, n: int, cloud: bool, edges: Any, vectors: Any,
              lines: Any, to_page: Any) -> dict[str, Any]:
    """The packed edges (vertex pairs) and segments (arrows, then lines) of the page."""
    out: dict[str, Any] = {"n_edges": 0, "n_arrows": 0, "n_lines": 0}
    if edges is not None:
        E = np.asarray(edges)
        if E.dtype.kind not in "iu" or E.ndim != 2 or E.shape[1] != 2:
            raise ParameterError(f"`edges` must be an (e, 2) array of vertex indices; got "
                                 f"shape {E.shape} of dtype {E.dtype}", parameter="edges")
        bad = (E < 0) | (E >= n)
        if bad.any():
            i = int(np.flatnonzero(bad.any(axis=1))[0])
            raise ParameterError(f"`edges` row {i} has a vertex outside 0..{n - 1}: "
                                 f"{E[i].tolist()}", parameter="edges", index=i)
        E = np.sort(E.astype(np.int64), axis=1)
        E = E[np.lexsort((E[:, 1], E[:, 0]))]
        out["n_edges"] = int(E.shape[0])
        out["edges"] = [_pack(E[:, 0], "<u4"), _pack(E[:, 1] - E[:, 0], "<u4", delta=False)]
    segs = []
    if vectors is not None:
        from .._frame import pow2_scale

        a = np.asarray(vectors)
        if a.dtype.kind in "biuf" and a.size and np.isfinite(a).all() and np.abs(a).max() > 0:
            # only directions and relative sizes matter: huge vectors cannot overflow
            vectors = a / pow2_scale(float(np.abs(a).max()))
        if cloud:
            arrows = _cloud_arrows(V, vectors)
        else:
            from .overlays import tangent_arrows

            arrows = tangent_arrows(V, F, vectors)
        out["n_arrows"] = int(arrows.shape[0])
        segs.append(arrows)
    if lines is not None:
        from .raster import _as_segments

        L = _as_segments(lines)
        out["n_lines"] = int(L.shape[0])
        segs.append(L)
    if segs:
        S = to_page(np.concatenate(segs).reshape(-1, 3))
        if not np.isfinite(S).all():
            raise ParameterError("`vectors`/`lines` leave the float64 range in the page's "
                                 "frame", parameter="lines")
        out["segments"] = _pack(S.astype(np.float32).T, "<f4", delta=False)
    return out


def _cloud_arrows(P: FloatArray, X: Any, count: int = 300) -> FloatArray:
    """Arrows of a per-point vector field: one per cell of side ``h``, about ``count``.

    ``h = d sqrt(n / count)`` for the mean nearest-neighbour distance ``d`` (the
    spacing of a surface sample), arrows of length ``0.7 h`` for the longest vector,
    heads as :func:`~ddgkit.render.tangent_arrows` draws them (in the plane of the
    arrow and the view-independent ``z``-axis cross product).
    """
    from .._frame import pow2_scale
    from ..pointcloud import k_nearest_neighbors

    n = P.shape[0]
    A = np.asarray(X)
    if A.dtype.kind not in "biuf" or A.shape != (n, 3):
        raise ParameterError(f"`vectors` must be an ({n}, 3) array; got shape {A.shape} of "
                             f"dtype {A.dtype}", parameter="vectors")
    A = A.astype(np.float64)
    bad = ~np.isfinite(A).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"`vectors` at point {i} is not finite", parameter="vectors",
                             vertex=i)
    size = np.linalg.norm(A, axis=1)
    top = float(size.max()) if n else 0.0
    if top == 0.0 or n < 2:
        return np.zeros((0, 2, 3))
    sc = pow2_scale(float(np.abs(P).max()))
    Ps = P / sc
    d = float(k_nearest_neighbors(Ps, 1).distances.mean())
    h = d * np.sqrt(max(n / count, 1.0))
    cells = np.floor((Ps - Ps.min(axis=0)) / h).astype(np.int64)
    _, first = np.unique(cells, axis=0, return_index=True)
    pick = np.sort(first)
    pick = pick[size[pick] > 0]
    D = A[pick] / top * (0.7 * h)
    Q = Ps[pick]
    side = np.cross(D, np.array([0.0, 0.0, 1.0]))
    sn = np.linalg.norm(side, axis=1, keepdims=True)
    side = np.where(sn > 0, side / np.where(sn > 0, sn, 1.0), 0.0) * np.linalg.norm(
        D, axis=1, keepdims=True)
    tip = Q + D
    back, wing = 0.35 * np.cos(0.45) * D, 0.35 * np.sin(0.45) * side
    out = np.empty((3 * pick.size, 2, 3))
    out[0::3, 0], out[0::3, 1] = Q, tip
    out[1::3, 0], out[1::3, 1] = tip, tip - back + wing
    out[2::3, 0], out[2::3, 1] = tip, tip - back - wing
    return out * sc


def _cloud_data(Vf: FloatArray, n: int, normals: Any, point_radius: Any, fscale: float,
                radius: float) -> dict[str, Any]:
    """Splat radius (page units) and packed unit normals (14-bit) of a point cloud."""
    from .._validate import as_real
    from ..pointcloud import k_nearest_neighbors, pca_normals
    from .points import _SPACING_FRACTION, _as_normals

    if point_radius is not None:
        r = as_real(point_radius, "point_radius")
        if not (r > 0 and np.isfinite(r)):
            raise ParameterError(f"`point_radius` must be positive; got {r}",
                                 parameter="point_radius")
        rp = min(r / fscale / radius, 1.0)
    elif n >= 2:
        rp = _SPACING_FRACTION * float(k_nearest_neighbors(Vf, 1).distances.mean()) / radius
    else:
        rp = 0.05
    if normals is not None:
        N = _as_normals(normals, n)
    elif n >= 4:
        N = pca_normals(Vf, min(10, n - 1), orient=False)
    else:
        N = np.zeros((n, 3))
    Nq = np.round((np.clip(N, -1.0, 1.0) + 1.0) * (_QP / 2)).astype(np.uint16)
    return {"point_radius": float(rp), "normals": _pack(Nq.T, "<u2"),
            "has_normals": bool(np.any(N != 0))}


@mesh_function
def write_viewer(
    path: str | os.PathLike[str],
    V: ArrayLike,
    F: ArrayLike,
    fields: Mapping[str, ArrayLike] | None = None,
    *,
    title: str = "ddgkit viewer",
    default_field: str | None = None,
    limits: None | str | Sequence[float] = "robust",
    diverging: bool | None = None,
    cmap: str | None = None,
    isolines: int = 10,
    labels: Mapping[str, str] | None = None,
    scales: Mapping[str, ColorScale] | None = None,
    front: Any = "auto",
    edges: ArrayLike | None = None,
    vectors: ArrayLike | None = None,
    lines: ArrayLike | None = None,
    normals: ArrayLike | None = None,
    point_radius: float | None = None,
) -> Path:
    r"""Write one self-contained HTML page that shows a mesh and its fields in 3-D.

    Each field ``s`` is coloured per fragment from its normalised value

    .. math::

        t = \operatorname{clip}\!\left(\frac{s - \ell}{u - \ell}, 0, 1\right),

    with ``s`` interpolated linearly across each triangle and ``(l, u)`` the
    field's colour limits from :func:`~ddgkit.render.color_scale` (the rule
    the PNG renderer uses; the page's limit boxes change them). Isolines sit
    at ``l + k (u - l) / (K + 1)`` for ``k = 1..K``.

    Parameters
    ----------
    path : str or path-like
        Output ``.html`` file.
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles. With no rows (``np.zeros((0, 3), int)``) ``V`` is a point
        cloud, drawn as splats: discs facing the camera, shaded by
        ``normals``.
    fields : mapping of str to (n,) array_like of float, optional
        Named per-vertex fields, shown in this order in the selector. With no
        fields the mesh is drawn plain grey. ``+inf`` marks unreachable
        vertices (drawn grey).
    title : str
        Page title and heading.
    default_field : str, optional
        Field shown first (default: the first one).
    limits : None, "robust" or (lo, hi)
        Colour limits of every field, see
        :func:`~ddgkit.render.color_scale`; ``"robust"`` (the 2nd and 98th
        percentiles where a tail is spiky) is the default, as in the PNGs.
    diverging : bool, optional
        Centre the limits on zero with a diverging map. Default: per field,
        when it has both signs.
    cmap : str, optional
        One map for all fields (default ``"coolwarm"`` for diverging fields
        and ``"heat"`` otherwise).
    isolines : int
        Number of isolines ``K`` when they are switched on.
    labels : mapping of str to str, optional
        Colour-bar caption per field, e.g. units (default: the name).
    scales : mapping of str to ColorScale, optional
        The colour scale of some fields, as made by
        :func:`~ddgkit.render.color_scale` (the report passes the scales of
        its PNGs, so that both show the same colours); they replace
        ``limits``, ``diverging`` and ``cmap`` for those fields.
    front : "auto", "world", a view name or (azimuth, elevation)
        The view the page opens on (and returns to on double-click), as in
        :func:`~ddgkit.render.render_mesh`; ``"auto"`` is ``"world"`` for a
        point cloud.
    edges : (e, 2) array_like of int, optional
        Vertex pairs drawn as dark lines over the surface, e.g. the polygon
        edges of a :class:`~ddgkit.PolygonMesh` (``P.edges``) with ``F`` its
        :func:`~ddgkit.render.fan_triangles`.
    vectors : (n, 3) array_like of float, optional
        A vector per vertex drawn as arrows: on a mesh those of
        :func:`~ddgkit.render.tangent_arrows` (about 300, lifted off the
        surface); on a point cloud one arrow per cell of side
        ``h = d sqrt(n / 300)`` (``d`` the mean nearest-neighbour distance),
        ``0.7 h`` long for the longest vector.
    lines : (k, 2, 3) array_like of float, optional
        More segments in the coordinates of ``V`` (a path), drawn with the arrows.
    normals : (n, 3) array_like of float, optional
        Point cloud only: normals for the shading (default PCA normals of 10
        neighbours; fewer than 4 points are drawn unlit).
    point_radius : float, optional
        Point cloud only: splat radius in the units of ``V`` (default twice the
        mean nearest-neighbour distance, as :func:`~ddgkit.render.render_points`).

    Returns
    -------
    path : pathlib.Path
        The file written.

    Raises
    ------
    MeshError
        On an invalid mesh (names the face or vertex).
    ParameterError
        On a field of the wrong length or with a non-finite value (names the
        field and the vertex), an unknown ``default_field`` or ``cmap``, an
        edge outside the vertices (names the row), ``vectors`` not ``(n, 3)``
        finite.
    OSError
        If the file cannot be written.

    See Also
    --------
    render_mesh : A static PNG picture of the same data.

    Notes
    -----
    The page needs a browser with WebGL 2 and ``DecompressionStream``
    (Chrome 80, Firefox 113, Safari 16.4 or later; headless Chromium with
    SwiftShader works). Positions are centred, scaled to unit radius and
    quantised to 1/8192 of it; field values to 1/16382 of their range (the
    read-out shows four significant digits). A 140k-vertex mesh with ten
    fields takes 3.4 MB (the float32 page took 14.2 MB).

    Examples
    --------
    >>> import os, tempfile
    >>> from ddgkit.shapes import icosphere
    >>> V, F = icosphere(1.0, 2)
    >>> out = write_viewer(os.path.join(tempfile.mkdtemp(), "s.html"), V, F,
    ...                    {"height": V[:, 2], "x": V[:, 0]}, title="sphere")
    >>> "sphere" in out.read_text()
    True
    """
    page = viewer_html(
        V, F, fields, title=title, default_field=default_field, limits=limits,
        diverging=diverging, cmap=cmap, isolines=isolines, labels=labels, scales=scales,
        front=front, edges=edges, vectors=vectors, lines=lines, normals=normals,
        point_radius=point_radius,
    )
    out = Path(path)
    out.write_text(page, encoding="utf-8")
    return out


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="ddgkit">
<title>@TITLE@</title>
<style>
  html, body { margin: 0; height: 100%; overflow: hidden; background: #ffffff;
               font: 14px/1.35 system-ui, sans-serif; color: #222; }
  #view { position: absolute; inset: 0; width: 100%; height: 100%; display: block;
          cursor: grab; }
  #panel { position: absolute; left: 10px; top: 8px; background: rgba(255,255,255,0.88);
           padding: 6px 8px; border-radius: 4px; max-width: 46%; }
  #panel h1 { font-size: 15px; margin: 0 0 4px 0; overflow-wrap: anywhere; }
  #panel input[type=number] { width: 6.5em; }
  #tools { position: absolute; left: 10px; bottom: 8px; background: rgba(255,255,255,0.88);
           padding: 4px 8px; border-radius: 4px; font-size: 13px; }
  #readout { font-variant-numeric: tabular-nums; }
  #legend { position: absolute; right: 14px; top: 40px; bottom: 40px; width: 150px; }
  #legend canvas { position: absolute; right: 100px; top: 40px; width: 20px;
                   height: calc(100% - 130px); border: 1px solid #333; }
  #legend .max { position: absolute; left: 56px; top: 32px; }
  #legend .min { position: absolute; left: 56px; bottom: 82px; }
  #legend .name { position: absolute; right: 0; top: 0; text-align: right; }
  #legend .notes { position: absolute; right: 0; bottom: 0; font-size: 12px; text-align: right; }
  #message { position: absolute; left: 10px; bottom: 64px; color: #a00; }
</style>
</head>
<body>
<canvas id="view"></canvas>
<div id="panel">
  <h1>@TITLE@</h1>
  <label>field <select id="field"></select></label>
  <label><input type="checkbox" id="isolines"> isolines</label>
</div>
<div id="tools">
  <div id="readout">click the mesh to read a value</div>
  <label>colour limits <input type="number" id="lo" step="any"></label>
  <label>to <input type="number" id="hi" step="any"></label>
  <button id="reset" type="button">reset</button>
</div>
<div id="legend"><div class="name" id="legend-name"></div><canvas id="legend-bar" width="1"
  height="256"></canvas><div class="max" id="legend-max"></div><div class="min"
  id="legend-min"></div><div class="notes" id="legend-notes"></div></div>
<div id="message"></div>
<script type="application/json" id="ddgkit-data">@DATA@</script>
<script>
@SCRIPT@
</script>
</body>
</html>
"""

# The viewer script (WebGL 2, no libraries). Kept small and readable on purpose.
_SCRIPT = r"""
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("ddgkit-data").textContent);
  var api = { ready: false, fields: data.fields.map(function (f) { return f.name; }),
              field: null, isolines: false, frames: 0, error: null, front: data.front };
  window.ddgkitViewer = api;

  function fail(msg) {
    api.error = String(msg);
    document.getElementById("message").textContent = api.error;
  }
  var TYPES = { u2: Uint16Array, u4: Uint32Array, f4: Float32Array };
  // inverse of ddgkit's packing: base64 -> inflate -> byte planes -> running sum
  function unpack(entry) {
    var bin = atob(entry.data), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Response(stream).arrayBuffer().then(function (buf) {
      var planes = new Uint8Array(buf), Type = TYPES[entry.type], n = entry.count;
      var w = Type.BYTES_PER_ELEMENT, raw = new Uint8Array(n * w);
      for (var k = 0; k < w; k++)
        for (var j = 0; j < n; j++) raw[j * w + k] = planes[k * n + j];
      var out = new Type(raw.buffer);
      if (entry.delta)
        for (var j2 = 1; j2 < n; j2++) out[j2] = out[j2] + out[j2 - 1];  // wraps like NumPy
      return out;
    });
  }

  var canvas = document.getElementById("view");
  var gl = canvas.getContext("webgl2", { antialias: true, preserveDrawingBuffer: true });
  if (!gl) { fail("This page needs WebGL 2, which this browser does not provide."); return; }
  if (typeof DecompressionStream === "undefined") {
    fail("This page needs DecompressionStream (a current browser)."); return;
  }

  var n = data.n, m = data.m, P, I, N;
  // overlays: polygon edges (vertex pairs) and segments (arrows, then lines)
  var edgeVao = null, segVao = null, nSeg = (data.n_arrows || 0) + (data.n_lines || 0);
  api.kind = data.cloud ? "points" : "mesh";
  api.counts = { vertices: n, faces: m, edges: data.n_edges || 0,
                 arrows: data.n_arrows || 0, lines: data.n_lines || 0 };
  api.edges = (data.n_edges || 0) > 0; api.vectors = nSeg > 0;
  var VS = "#version 300 es\n" +
    "in vec3 aPos; in vec3 aNor; in float aVal; in float aBad;\n" +
    "uniform mat4 uModelView; uniform mat4 uProj; uniform float uPointPx;\n" +
    "out vec3 vNor; out float vVal; out float vBad;\n" +
    "void main() {\n" +
    "  vNor = mat3(uModelView) * aNor; vVal = aVal; vBad = aBad;\n" +
    "  gl_Position = uProj * (uModelView * vec4(aPos, 1.0));\n" +
    "  gl_PointSize = max(uPointPx / gl_Position.w, 1.5);\n" +
    "}\n";
  var FS = "#version 300 es\nprecision highp float;\n" +
    "in vec3 vNor; in float vVal; in float vBad;\n" +
    "uniform sampler2D uMap; uniform float uLo; uniform float uHi; uniform vec3 uBadColor;\n" +
    "uniform bool uHasField; uniform bool uIso; uniform float uLevels;\n" +
    "uniform int uMode; uniform vec3 uLineColor;\n" +
    "out vec4 outColor;\n" +
    "void main() {\n" +
    "  if (uMode == 2) { outColor = vec4(uLineColor, 1.0); return; }\n" +
    "  if (uMode == 1) { vec2 q = gl_PointCoord * 2.0 - 1.0; if (dot(q, q) > 1.0) discard; }\n" +
    "  float lam = 1.0;\n" +
    "  if (length(vNor) > 1e-6)\n" +
    "    lam = abs(dot(normalize(vNor), normalize(vec3(-0.35, 0.45, 1.0))));\n" +
    "  vec3 col = vec3(0.78, 0.78, 0.80);\n" +
    "  if (uHasField) {\n" +
    "    float t = (vVal - uLo) / (uHi - uLo);\n" +
    "    col = texture(uMap, vec2(clamp(t, 0.0, 1.0), 0.5)).rgb;\n" +
    "    if (uIso && vBad < 0.5) {\n" +
    "      float q = t * (uLevels + 1.0);\n" +
    "      float d = abs(fract(q + 0.5) - 0.5);\n" +
    "      float w = max(fwidth(q), 1e-6);\n" +
    "      float on = 1.0 - smoothstep(0.5 * w, 1.5 * w, d);\n" +
    "      if (q < 0.5 || q > uLevels + 0.5) on = 0.0;\n" +
    "      col = mix(col, vec3(0.08), on);\n" +
    "    }\n" +
    "    if (vBad >= 0.5) col = uBadColor;\n" +
    "  }\n" +
    "  outColor = vec4(col * (0.3 + 0.7 * lam), 1.0);\n" +
    "}\n";

  function shader(type, src) {
    var s = gl.createShader(type);
    gl.shaderSource(s, src); gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }
  var prog = gl.createProgram();
  try {
    gl.attachShader(prog, shader(gl.VERTEX_SHADER, VS));
    gl.attachShader(prog, shader(gl.FRAGMENT_SHADER, FS));
  } catch (e) { fail("shader error: " + e.message); return; }
  gl.linkProgram(prog);
  if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) { fail(gl.getProgramInfoLog(prog)); return; }
  gl.useProgram(prog);
  var loc = {};
  ["uModelView", "uProj", "uMap", "uLo", "uHi", "uHasField", "uIso", "uLevels",
   "uBadColor", "uMode", "uPointPx", "uLineColor"].forEach(function (u) {
    loc[u] = gl.getUniformLocation(prog, u); });

  function buffer(target, array) {
    var buf = gl.createBuffer();
    gl.bindBuffer(target, buf); gl.bufferData(target, array, gl.STATIC_DRAW);
    return buf;
  }
  var vao = gl.createVertexArray();
  function attribute(name, buf, size) {
    var l = gl.getAttribLocation(prog, name);
    if (l < 0) return;
    gl.bindBuffer(gl.ARRAY_BUFFER, buf);
    gl.enableVertexAttribArray(l);
    gl.vertexAttribPointer(l, size, gl.FLOAT, false, 0, 0);
  }
  var valueBuffers = {}, fieldValues = {}, zeroVals = null;

  // colour maps: control colours at even positions, interpolated to 256 texels
  function mapTexels(name) {
    var stops = data.colormaps[name], k = stops.length - 1, out = new Uint8Array(256 * 4);
    for (var i = 0; i < 256; i++) {
      var t = i / 255 * k, j = Math.min(Math.floor(t), k - 1), s = t - j;
      for (var ch = 0; ch < 3; ch++)
        out[4 * i + ch] = Math.round(255 * ((1 - s) * stops[j][ch] + s * stops[j + 1][ch]));
      out[4 * i + 3] = 255;
    }
    return out;
  }
  var tex = gl.createTexture();
  gl.activeTexture(gl.TEXTURE0);
  gl.bindTexture(gl.TEXTURE_2D, tex);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  gl.uniform1i(loc.uMap, 0);
  gl.uniform1f(loc.uLevels, data.isolines);
  gl.uniform3fv(loc.uBadColor, data.unreachable);

  function fmt(x) {
    if (x === 0) return "0";
    if (!isFinite(x)) return x > 0 ? "unreachable (inf)" : String(x);
    var a = Math.abs(x);
    return (a >= 1e4 || a < 1e-3) ? x.toExponential(3) : String(Number(x.toPrecision(4)));
  }
  var legend = document.getElementById("legend"), current = null, limits = null;
  function drawLegend() {
    var field = current;
    if (!field) { legend.style.display = "none"; return; }
    legend.style.display = "block";
    var bar = document.getElementById("legend-bar"), ctx = bar.getContext("2d");
    var texels = mapTexels(field.cmap), img = ctx.createImageData(1, 256);
    for (var i = 0; i < 256; i++)
      for (var ch = 0; ch < 4; ch++) img.data[4 * i + ch] = texels[4 * (255 - i) + ch];
    ctx.putImageData(img, 0, 0);
    var sc = field.scale;
    document.getElementById("legend-max").textContent =
      (sc.clipped_high && limits[1] === field.hi ? "\u25b2 " : "") + fmt(limits[1]);
    document.getElementById("legend-min").textContent =
      (sc.clipped_low && limits[0] === field.lo ? "\u25bc " : "") + fmt(limits[0]);
    document.getElementById("legend-name").textContent = field.label;
    var notes = sc.notes.slice();
    if (limits[0] !== field.lo || limits[1] !== field.hi) notes.push("limits set by hand");
    if (sc.n_unreachable) notes.push("grey: unreachable (inf), " + sc.n_unreachable);
    document.getElementById("legend-notes").textContent = notes.join("; ");
    document.getElementById("lo").value = Number(limits[0].toPrecision(6));
    document.getElementById("hi").value = Number(limits[1].toPrecision(6));
  }

  // camera: orbit (yaw, pitch) about the origin at distance dist
  // zoom 1 fits the unit ball in the narrower side of the canvas
  var yaw = data.front[0], pitch = data.front[1], zoom = 1, dist = 3.4;
  var fov = 35 * Math.PI / 180;
  function fitDistance(aspect) { return 1.08 / Math.tan(fov / 2) / Math.min(1, aspect); }
  function mul(A, B) {
    var C = new Float32Array(16);
    for (var i = 0; i < 4; i++) for (var j = 0; j < 4; j++) {
      var s = 0;
      for (var k = 0; k < 4; k++) s += A[k * 4 + j] * B[i * 4 + k];
      C[i * 4 + j] = s;
    }
    return C;
  }
  function rotX(t) { var c = Math.cos(t), s = Math.sin(t);
    return new Float32Array([1, 0, 0, 0, 0, c, s, 0, 0, -s, c, 0, 0, 0, 0, 1]); }
  function rotY(t) { var c = Math.cos(t), s = Math.sin(t);
    return new Float32Array([c, 0, -s, 0, 0, 1, 0, 0, s, 0, c, 0, 0, 0, 0, 1]); }
  function perspective(aspect) {
    var f = 1 / Math.tan(fov / 2), near = Math.max(dist - 1.5, 0.01), far = dist + 1.5;
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0,
      0, 0, (far + near) / (near - far), -1, 0, 0, 2 * far * near / (near - far), 0]);
  }
  function rotation() { return mul(rotX(pitch), rotY(yaw)); }

  var pending = false;
  function draw() {
    pending = false;
    var dpr = window.devicePixelRatio || 1;
    var w = Math.max(1, Math.round(canvas.clientWidth * dpr));
    var h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    dist = zoom * fitDistance(w / h);
    gl.clearColor(1, 1, 1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    var view = mul(new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -dist, 1]),
                   rotation());
    gl.uniformMatrix4fv(loc.uModelView, false, view);
    gl.uniformMatrix4fv(loc.uProj, false, perspective(w / h));
    gl.uniform1i(loc.uIso, api.isolines ? 1 : 0);
    gl.bindVertexArray(vao);
    if (data.cloud) {
      // splat diameter in pixels: 2 r (f / w) (h / 2), f = 1 / tan(fov / 2)
      gl.uniform1i(loc.uMode, 1);
      gl.uniform1f(loc.uPointPx, data.point_radius * h / Math.tan(fov / 2));
      gl.drawArrays(gl.POINTS, 0, n);
    } else {
      gl.uniform1i(loc.uMode, 0);
      gl.enable(gl.POLYGON_OFFSET_FILL); gl.polygonOffset(1, 1);  // lines on top
      gl.drawElements(gl.TRIANGLES, 3 * m, gl.UNSIGNED_INT, 0);
      gl.disable(gl.POLYGON_OFFSET_FILL);
    }
    if (edgeVao && api.edges) {
      gl.uniform1i(loc.uMode, 2); gl.uniform3f(loc.uLineColor, 0.12, 0.12, 0.12);
      gl.bindVertexArray(edgeVao);
      gl.drawElements(gl.LINES, 2 * data.n_edges, gl.UNSIGNED_INT, 0);
    }
    if (segVao && api.vectors) {
      gl.uniform1i(loc.uMode, 2); gl.uniform3f(loc.uLineColor, 0.05, 0.05, 0.05);
      gl.bindVertexArray(segVao);
      gl.drawArrays(gl.LINES, 0, 2 * nSeg);
    }
    gl.bindVertexArray(vao);
    gl.finish();
    api.frames += 1;
  }
  function redraw() { if (!pending) { pending = true; requestAnimationFrame(draw); } }

  // a field's values (float32, unreachable as +inf) from its 16-bit codes
  function values(field) {
    if (fieldValues[field.name]) return Promise.resolve(fieldValues[field.name]);
    return unpack(field.values).then(function (q) {
      var out = new Float32Array(n), step = (field.qhi - field.qlo) / data.levels;
      for (var i = 0; i < n; i++)
        out[i] = q[i] > data.levels ? Infinity : field.qlo + q[i] * step;
      fieldValues[field.name] = out;
      return out;
    });
  }
  function fieldBuffers(field, vals) {
    if (!valueBuffers[field.name]) {
      var drawn = new Float32Array(n), bad = new Float32Array(n), top = field.qhi;
      for (var i = 0; i < n; i++) {
        if (vals[i] === Infinity) { bad[i] = 1; drawn[i] = top; } else drawn[i] = vals[i];
      }
      valueBuffers[field.name] = [buffer(gl.ARRAY_BUFFER, drawn), buffer(gl.ARRAY_BUFFER, bad)];
    }
    return valueBuffers[field.name];
  }
  function applyLimits() {
    gl.uniform1f(loc.uLo, limits[0]); gl.uniform1f(loc.uHi, limits[1]);
  }

  var select = document.getElementById("field");
  function showField(field, vals) {
    gl.bindVertexArray(vao);
    var bufs = field ? fieldBuffers(field, vals) : [zeroVals, zeroVals];
    attribute("aVal", bufs[0], 1);
    attribute("aBad", bufs[1], 1);
    gl.uniform1i(loc.uHasField, field ? 1 : 0);
    current = field;
    if (field) {
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, 256, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE,
                    mapTexels(field.cmap));
      limits = [field.lo, field.hi];
      applyLimits();
      select.value = field.name;
    }
    api.field = field ? field.name : null;
    drawLegend();
    readout(null);
    draw();
    return api.field;
  }
  function byName(name) {
    var field = null;
    data.fields.forEach(function (f) { if (f.name === name) field = f; });
    if (name !== null && !field) throw new Error("no field named " + name);
    return field;
  }
  api.setField = function (name) {
    var field = byName(name);
    if (!field) return showField(null, null);
    if (fieldValues[name]) return showField(field, fieldValues[name]);
    return values(field).then(function (v) { return showField(field, v); });
  };
  api.setLimits = function (lo, hi) {
    if (!current) return null;
    if (lo === null || lo === undefined) limits = [current.lo, current.hi];
    else {
      lo = Number(lo); hi = Number(hi);
      if (!(isFinite(lo) && isFinite(hi) && lo < hi)) return limits.slice();
      limits = [lo, hi];
    }
    applyLimits(); drawLegend(); draw();
    return limits.slice();
  };
  api.setIsolines = function (on) {
    api.isolines = !!on;
    document.getElementById("isolines").checked = api.isolines;
    draw();
    return api.isolines;
  };
  api.setView = function (y, p, z) {
    yaw = y; pitch = p; if (z) zoom = z; draw();
  };
  api.view = function () { return [yaw, pitch, zoom]; };
  api.showEdges = function (on) { api.edges = !!on && !!edgeVao; draw(); return api.edges; };
  api.showVectors = function (on) { api.vectors = !!on && !!segVao; draw(); return api.vectors; };

  // picking: a ray through the pixel, nearest triangle hit (Moller-Trumbore), nearest corner
  var picked = document.getElementById("readout");
  function readout(hit) {
    if (!hit) { picked.textContent = "click the mesh to read a value"; return; }
    var text = "vertex " + hit.vertex;
    if (current) text += ": " + current.label + " = " + fmt(hit.value);
    picked.textContent = text;
  }
  api.pick = function (x, y) {
    var w = canvas.clientWidth, h = canvas.clientHeight, aspect = w / h;
    var tn = Math.tan(fov / 2), dx = (2 * x / w - 1) * tn * aspect, dy = (1 - 2 * y / h) * tn;
    var R = rotation();  // column-major: model -> camera rotation; its transpose maps back
    function back(v) {
      return [R[0] * v[0] + R[1] * v[1] + R[2] * v[2], R[4] * v[0] + R[5] * v[1] + R[6] * v[2],
              R[8] * v[0] + R[9] * v[1] + R[10] * v[2]];
    }
    var o = back([0, 0, dist]), d = back([dx, dy, -1]);
    var best = Infinity, bf = -1, bu = 0, bv = 0;
    if (data.cloud) {  // the nearest point whose splat the ray passes through
      var dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], r2 = Math.pow(data.point_radius, 2);
      var bi = -1;
      for (var i = 0; i < n; i++) {
        var wx = P[3 * i] - o[0], wy = P[3 * i + 1] - o[1], wz = P[3 * i + 2] - o[2];
        var tt = (wx * d[0] + wy * d[1] + wz * d[2]) / dd;
        var ex = wx - tt * d[0], ey = wy - tt * d[1], ez = wz - tt * d[2];
        if (tt > 0 && ex * ex + ey * ey + ez * ez <= r2 * 2.25 && tt < best) { best = tt; bi = i; }
      }
      if (bi < 0) { readout(null); return null; }
      var phit = { vertex: bi, face: -1, value: current ? fieldValues[current.name][bi] : null };
      readout(phit);
      return phit;
    }
    for (var f = 0; f < m; f++) {
      var a = 3 * I[3 * f], b = 3 * I[3 * f + 1], c = 3 * I[3 * f + 2];
      var e1x = P[b] - P[a], e1y = P[b + 1] - P[a + 1], e1z = P[b + 2] - P[a + 2];
      var e2x = P[c] - P[a], e2y = P[c + 1] - P[a + 1], e2z = P[c + 2] - P[a + 2];
      var px = d[1] * e2z - d[2] * e2y, py = d[2] * e2x - d[0] * e2z, pz = d[0] * e2y - d[1] * e2x;
      var det = e1x * px + e1y * py + e1z * pz;
      if (Math.abs(det) < 1e-14) continue;
      var inv = 1 / det, tx = o[0] - P[a], ty = o[1] - P[a + 1], tz = o[2] - P[a + 2];
      var u = (tx * px + ty * py + tz * pz) * inv;
      if (u < 0 || u > 1) continue;
      var qx = ty * e1z - tz * e1y, qy = tz * e1x - tx * e1z, qz = tx * e1y - ty * e1x;
      var v = (d[0] * qx + d[1] * qy + d[2] * qz) * inv;
      if (v < 0 || u + v > 1) continue;
      var t = (e2x * qx + e2y * qy + e2z * qz) * inv;
      if (t > 0 && t < best) { best = t; bf = f; bu = u; bv = v; }
    }
    if (bf < 0) { readout(null); return null; }
    var ws = [1 - bu - bv, bu, bv], k = ws.indexOf(Math.max.apply(null, ws));
    var vertex = I[3 * bf + k];
    var hit = { vertex: vertex, face: bf,
                value: current ? fieldValues[current.name][vertex] : null };
    readout(hit);
    return hit;
  };

  var dragging = false, moved = 0, lastX = 0, lastY = 0;
  canvas.addEventListener("pointerdown", function (e) {
    dragging = true; moved = 0; lastX = e.clientX; lastY = e.clientY;
    canvas.setPointerCapture(e.pointerId); canvas.style.cursor = "grabbing"; });
  canvas.addEventListener("pointerup", function (e) {
    dragging = false; canvas.style.cursor = "grab";
    if (moved < 4) {
      var r = canvas.getBoundingClientRect();
      api.pick(e.clientX - r.left, e.clientY - r.top);
    }
  });
  canvas.addEventListener("pointermove", function (e) {
    if (!dragging) return;
    moved += Math.abs(e.clientX - lastX) + Math.abs(e.clientY - lastY);
    yaw += (e.clientX - lastX) * 0.01;
    pitch = Math.max(-1.55, Math.min(1.55, pitch + (e.clientY - lastY) * 0.01));
    lastX = e.clientX; lastY = e.clientY; redraw(); });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    zoom = Math.max(0.3, Math.min(6, zoom * Math.exp(e.deltaY * 0.001))); redraw();
  }, { passive: false });
  canvas.addEventListener("dblclick", function () {
    yaw = data.front[0]; pitch = data.front[1]; zoom = 1; redraw(); });
  window.addEventListener("resize", redraw);

  // pixels of the WebGL canvas as base64 RGBA rows, bottom row first (for tests)
  api.pixels = function () {
    var w = canvas.width, h = canvas.height, px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    var s = "";
    for (var i = 0; i < px.length; i += 8192)
      s += String.fromCharCode.apply(null, px.subarray(i, i + 8192));
    return { width: w, height: h, rgba: btoa(s) };
  };

  data.fields.forEach(function (f) {
    var opt = document.createElement("option");
    opt.value = f.name; opt.textContent = f.name; select.appendChild(opt);
  });
  if (!data.fields.length) select.disabled = true;
  select.addEventListener("change", function () { api.setField(select.value); });
  document.getElementById("isolines").addEventListener("change", function (e) {
    api.setIsolines(e.target.checked); });
  function typed() {
    api.setLimits(document.getElementById("lo").value, document.getElementById("hi").value);
  }
  document.getElementById("lo").addEventListener("change", typed);
  document.getElementById("hi").addEventListener("change", typed);
  document.getElementById("reset").addEventListener("click", function () {
    api.setLimits(null); });

  // decode the mesh, build normals and buffers, then show the first field
  var more = [data.normals ? unpack(data.normals) : Promise.resolve(null),
              data.edges ? Promise.all(data.edges.map(unpack)) : Promise.resolve(null),
              data.segments ? unpack(data.segments) : Promise.resolve(null)];
  Promise.all([unpack(data.positions)].concat(data.indices.map(unpack), more))
  .then(function (arrays) {
    var q = arrays[0], scale = 2 / data.plevels;
    P = new Float32Array(3 * n);
    for (var i = 0; i < n; i++)
      for (var c = 0; c < 3; c++) P[3 * i + c] = q[c * n + i] * scale - 1;
    var first = arrays[1], second = arrays[2], third = arrays[3];
    I = new Uint32Array(3 * m);  // each face: first corner, then offsets (uint32 wraps)
    for (var g = 0; g < m; g++) {
      I[3 * g] = first[g]; I[3 * g + 1] = first[g] + second[g]; I[3 * g + 2] = first[g] + third[g];
    }
    N = new Float32Array(3 * n);  // area-weighted vertex normals
    for (var f = 0; f < m; f++) {
      var a = 3 * I[3 * f], b = 3 * I[3 * f + 1], cc = 3 * I[3 * f + 2];
      var ux = P[b] - P[a], uy = P[b + 1] - P[a + 1], uz = P[b + 2] - P[a + 2];
      var vx = P[cc] - P[a], vy = P[cc + 1] - P[a + 1], vz = P[cc + 2] - P[a + 2];
      var nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
      N[a] += nx; N[a + 1] += ny; N[a + 2] += nz;
      N[b] += nx; N[b + 1] += ny; N[b + 2] += nz;
      N[cc] += nx; N[cc + 1] += ny; N[cc + 2] += nz;
    }
    var nq = arrays[4], eq = arrays[5], sq = arrays[6];
    if (nq) {  // a point cloud's normals, 14-bit like the positions
      for (var i2 = 0; i2 < n; i2++)
        for (var c2 = 0; c2 < 3; c2++) N[3 * i2 + c2] = nq[c2 * n + i2] * scale - 1;
      if (!data.has_normals) N = new Float32Array(3 * n);
    }
    gl.bindVertexArray(vao);
    var posBuf = buffer(gl.ARRAY_BUFFER, P);
    attribute("aPos", posBuf, 3);
    attribute("aNor", buffer(gl.ARRAY_BUFFER, N), 3);
    buffer(gl.ELEMENT_ARRAY_BUFFER, I);
    if (eq) {
      var E = new Uint32Array(2 * data.n_edges);
      for (var e = 0; e < data.n_edges; e++) {
        E[2 * e] = eq[0][e]; E[2 * e + 1] = eq[0][e] + eq[1][e];
      }
      edgeVao = gl.createVertexArray(); gl.bindVertexArray(edgeVao);
      attribute("aPos", posBuf, 3);
      buffer(gl.ELEMENT_ARRAY_BUFFER, E);
    }
    if (sq) {  // planar: all x, then all y, then all z
      var k = 2 * nSeg, S = new Float32Array(3 * k);
      for (var j = 0; j < k; j++) for (var c3 = 0; c3 < 3; c3++) S[3 * j + c3] = sq[c3 * k + j];
      segVao = gl.createVertexArray(); gl.bindVertexArray(segVao);
      attribute("aPos", buffer(gl.ARRAY_BUFFER, S), 3);
    }
    gl.bindVertexArray(vao);
    zeroVals = buffer(gl.ARRAY_BUFFER, new Float32Array(n));
    // "page.html#field=NAME" opens on that field
    var start = data.default, hash = decodeURIComponent(location.hash.slice(1));
    if (hash.indexOf("field=") === 0 && api.fields.indexOf(hash.slice(6)) >= 0)
      start = hash.slice(6);
    return api.setField(start);
  }).then(function () { api.ready = true; }, function (e) { fail(e && e.message || e); });
})();
"""
