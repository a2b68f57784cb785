"""Several fields of one mesh in one picture, each with its own colour bar and title."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw

from .._typing import ArrayLike
from .._validate import as_count, as_flag, as_mesh, mesh_function
from ..errors import ParameterError
from . import _font
from .camera import View
from .png import save_png
from .raster import _parse_background, render_mesh

__all__ = ["render_fields", "render_fields_png", "tile_images"]


def _title_size(scale: int) -> int:
    """Text height in pixels of a title at ``scale`` (12 px per step)."""
    return 12 * scale


def _title_strip(scale: int) -> int:
    """Height in pixels of the strip that holds a title at ``scale``."""
    return _font.line_height(_title_size(scale)) + 6


def tile_images(
    images: Sequence[ArrayLike],
    *,
    columns: int | None = None,
    titles: Sequence[str] | None = None,
    background: Any = "white",
    title_scale: int | None = None,
) -> NDArray[np.uint8]:
    """One image made of several pictures in a grid, each under an optional title.

    Parameters
    ----------
    images : sequence of (h, w, 3) array_like of uint8
        The pictures, placed left to right and top to bottom. Cells are as
        large as the largest picture; smaller ones are centred.
    columns : int, optional
        Pictures per row (default: up to 4, as square as possible).
    titles : sequence of str, optional
        One caption per picture, drawn above it with Pillow's font (too long
        a caption is shortened with an ellipsis).
    background : "white", "black" or RGB tuple in [0, 1]
        Colour of the gaps and the title strips.
    title_scale : int, optional
        Title text height in steps of 12 pixels (default: one step per 320
        pixels of picture height).

    Returns
    -------
    image : (rows * H, columns * W, 3) numpy.ndarray of uint8
        ``H`` is the tallest picture plus the title strip, ``W`` the widest.

    Raises
    ------
    ParameterError
        If ``images`` is empty, a picture is not (h, w, 3) uint8, ``titles``
        has the wrong length, or ``background`` is transparent.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.zeros((20, 30, 3), np.uint8); b = np.full((10, 10, 3), 200, np.uint8)
    >>> tile_images([a, b, a]).shape
    (40, 60, 3)
    >>> tile_images([a, b], titles=["a", "b"]).shape[0] > 20
    True
    """
    pics = [np.asarray(im) for im in images]
    if not pics:
        raise ParameterError("`images` must hold at least one picture", parameter="images")
    for i, im in enumerate(pics):
        if im.dtype != np.uint8 or im.ndim != 3 or im.shape[2] != 3:
            raise ParameterError(
                f"`images` item {i} must be an (h, w, 3) uint8 array; got shape {im.shape} "
                f"of dtype {im.dtype}", parameter="images", index=i)
    if titles is not None and len(titles) != len(pics):
        raise ParameterError(
            f"`titles` has {len(titles)} entries for {len(pics)} images", parameter="titles")
    if background is None or (isinstance(background, str) and background == "transparent"):
        raise ParameterError("tiles are drawn on an opaque background", parameter="background")
    paper = np.round(_parse_background(background)[:3] * 255).astype(np.uint8)
    cols = as_count(columns, "columns", minimum=1) if columns is not None else min(
        4, math.ceil(math.sqrt(len(pics))))
    rows = math.ceil(len(pics) / cols)
    ph = max(im.shape[0] for im in pics)
    pw = max(im.shape[1] for im in pics)
    scale = (as_count(title_scale, "title_scale", minimum=1) if title_scale is not None
             else max(1, round(ph / 320)))
    th = _title_strip(scale) if titles is not None else 0
    out = np.empty((rows * (ph + th), cols * pw, 3), dtype=np.uint8)
    out[:] = paper
    lum = float(paper @ [0.299, 0.587, 0.114]) / 255
    ink = (0, 0, 0) if lum > 0.5 else (255, 255, 255)
    for i, im in enumerate(pics):
        r, c = divmod(i, cols)
        y0, x0 = r * (ph + th), c * pw
        h, w = im.shape[:2]
        oy, ox = y0 + th + (ph - h) // 2, x0 + (pw - w) // 2
        out[oy : oy + h, ox : ox + w] = im
    if titles is not None:
        pic = Image.fromarray(out)
        draw = ImageDraw.Draw(pic)
        size = _title_size(scale)
        for i, title in enumerate(titles):
            r, c = divmod(i, cols)
            text = _font.fit_text(title, size, pw - 8)
            _font.draw_text(draw, text, c * pw + pw / 2, r * (ph + th) + 3, size, ink,
                            anchor="ma")
        out = np.asarray(pic).copy()
    return out


@mesh_function
def render_fields(
    V: ArrayLike,
    F: ArrayLike,
    fields: Mapping[str, ArrayLike],
    *,
    views: View | Sequence[View] = ("iso",),
    columns: int | None = None,
    width: int = 480,
    height: int = 400,
    limits: None | str | Sequence[float] = "robust",
    diverging: bool | None = None,
    labels: Mapping[str, str] | None = None,
    titles: bool = True,
    **options: Any,
) -> NDArray[np.uint8]:
    r"""One picture with a panel per field: the mesh coloured by it, its colour bar and title.

    Each panel is :func:`render_mesh` of one field, normalised by that field's
    own limits (``t = (s - l) / (u - l)``, clipped), so fields of different
    units sit side by side (curvatures, eigenfunctions, heat at several times).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    fields : mapping of str to (n,) or (m,) array_like of float
        Named fields, drawn in order, left to right and top to bottom. A field
        with ``m`` values (and ``m != n``) is drawn per face.
    views : str, (azimuth, elevation) or sequence of them
        Views inside each panel (see :func:`render_mesh`).
    columns : int, optional
        Panels per row (default: up to 4, as square as possible).
    width, height : int
        Size of each panel in pixels.
    limits : None, "robust" or (lo, hi)
        Colour limits of every field (see :func:`~ddgkit.render.color_limits`).
    diverging : bool, optional
        Centre on zero with a diverging map; default: per field, when its
        limits straddle zero.
    labels : mapping of str to str, optional
        Colour-bar caption per field (default: none; the title names it).
    titles : bool
        Write each field's name above its panel.
    **options
        Other keyword options of :func:`render_mesh` (``isolines``,
        ``cmap``, ``supersample``, ``wireframe``, ...).

    Returns
    -------
    image : (rows * height, columns * width, 3) numpy.ndarray of uint8
        Unused cells of the last row are background.

    Raises
    ------
    MeshError
        On an invalid mesh.
    ParameterError
        If ``fields`` is empty, a field has the wrong length or non-finite
        values (names the field), or an option is invalid.

    See Also
    --------
    render_mesh : One field, several views.

    Examples
    --------
    >>> from ddgkit.shapes import torus
    >>> V, F = torus(2.0, 0.7, 24, 12)
    >>> img = render_fields(V, F, {"x": V[:, 0], "z": V[:, 2], "y": V[:, 1]},
    ...                     width=120, height=100, columns=2)
    >>> img.shape
    (200, 240, 3)
    """
    V, F = as_mesh(V, F)
    titles = as_flag(titles, "titles")
    n, m = V.shape[0], F.shape[0]
    items = list(dict(fields).items())
    if not items:
        raise ParameterError("`fields` must hold at least one field", parameter="fields")
    labels = {} if labels is None else dict(labels)
    cols = as_count(columns, "columns", minimum=1) if columns is not None else min(
        4, math.ceil(math.sqrt(len(items)))
    )
    width = as_count(width, "width", minimum=16)
    height = as_count(height, "height", minimum=16)
    bg = options.get("background", "white")
    if bg is None or (isinstance(bg, str) and bg == "transparent"):
        raise ParameterError("render_fields draws on an opaque background", parameter="background")
    title_scale = max(1, round(height / 320))
    title_h = _title_strip(title_scale) if titles else 0
    if height - title_h < 16:
        raise ParameterError(f"`height` {height} is too small for a title", parameter="height")
    panels = []
    for name, values in items:
        a = np.asarray(values)
        per: Literal["vertex", "face"] = (
            "face" if (a.ndim == 1 and a.shape[0] == m and m != n) else "vertex"
        )
        try:
            img = render_mesh(V, F, a, per=per, limits=limits, diverging=diverging, views=views,
                              width=width, height=height - title_h,
                              label=labels.get(name, ""), **options)
        except ParameterError as exc:
            raise ParameterError(f"field {name!r}: {exc}", parameter="fields") from None
        panels.append(img)
    return tile_images(panels, columns=cols, titles=[k for k, _ in items] if titles else None,
                       background=bg, title_scale=title_scale)


@mesh_function
def render_fields_png(
    path: str | os.PathLike[str],
    V: ArrayLike,
    F: ArrayLike,
    fields: Mapping[str, ArrayLike],
    **options: Any,
) -> Path:
    """Render several fields with :func:`render_fields` and write the picture as PNG.

    Parameters
    ----------
    path : str or path-like
        Output file.
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    fields : mapping of str to (n,) or (m,) array_like of float
        Named fields.
    **options
        Keyword options of :func:`render_fields`.

    Returns
    -------
    path : pathlib.Path
        The file written.

    Raises
    ------
    MeshError, ParameterError
        As :func:`render_fields`.
    OSError
        If the file cannot be written.

    Examples
    --------
    >>> import os, tempfile
    >>> from ddgkit.shapes import icosphere
    >>> V, F = icosphere(1.0, 2)
    >>> out = render_fields_png(os.path.join(tempfile.mkdtemp(), "f.png"), V, F,
    ...                         {"x": V[:, 0], "y": V[:, 1]}, width=100, height=90)
    >>> out.suffix
    '.png'
    """
    return save_png(path, render_fields(V, F, fields, **options))
