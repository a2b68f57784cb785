"""Several fields of one mesh in one picture, each with its own colour bar and title."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from .._typing import ArrayLike
from .._validate import as_count, as_mesh
from ..errors import ParameterError
from . import _font
from .camera import View
from .colormaps import color_limits
from .png import save_png
from .raster import _parse_background, render_mesh

__all__ = ["render_fields", "render_fields_png"]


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
    n, m = V.shape[0], F.shape[0]
    items = list(dict(fields).items())
    if not items:
        raise ParameterError("`fields` must hold at least one field", parameter="fields")
    labels = {} if labels is None else dict(labels)
    cols = as_count(columns, "columns", minimum=1) if columns is not None else min(
        4, math.ceil(math.sqrt(len(items)))
    )
    rows = math.ceil(len(items) / cols)
    width = as_count(width, "width", minimum=16)
    height = as_count(height, "height", minimum=16)
    bg = options.get("background", "white")
    if bg is None or (isinstance(bg, str) and bg == "transparent"):
        raise ParameterError("render_fields draws on an opaque background", parameter="background")
    paper = np.round(_parse_background(bg)[:3] * 255).astype(np.uint8)
    scale = max(1, round(height / 320))
    title_h = (_font.GLYPH_H + 4) * scale + 2 if titles else 0
    if height - title_h < 16:
        raise ParameterError(f"`height` {height} is too small for a title", parameter="height")
    panels = []
    for name, values in items:
        a = np.asarray(values)
        per: Literal["vertex", "face"] = (
            "face" if (a.ndim == 1 and a.shape[0] == m and m != n) else "vertex"
        )
        try:
            lo0, hi0 = color_limits(np.asarray(a, dtype=np.float64), limits)
        except (TypeError, ValueError):
            lo0, hi0 = 0.0, 1.0  # let render_mesh report the problem with the field's name
        div = (lo0 < 0.0 < hi0) if diverging is None else bool(diverging)
        try:
            img = render_mesh(V, F, a, per=per, limits=limits, diverging=div, views=views,
                              width=width, height=height - title_h,
                              label=labels.get(name, ""), **options)
        except ParameterError as exc:
            raise ParameterError(f"field {name!r}: {exc}", parameter="fields") from None
        panel = np.zeros((height, width, 3), dtype=np.uint8)
        panel[:] = paper
        panel[title_h:] = img
        if titles:
            lum = float(paper @ [0.299, 0.587, 0.114]) / 255
            ink = np.zeros(3) if lum > 0.5 else np.ones(3)
            fits = (width - 8) // (_font.ADVANCE * scale)
            text = name if len(name) <= fits else name[: max(fits - 2, 1)] + ".."
            fl = panel.astype(np.float64) / 255
            _font.draw_text(fl, text, max(4, (width - _font.text_width(text, scale)) // 2),
                            2 * scale, ink, scale)
            panel = np.round(fl * 255).astype(np.uint8)
        panels.append(panel)
    out = np.zeros((rows * height, cols * width, 3), dtype=np.uint8)
    out[:] = paper
    for i, panel in enumerate(panels):
        r, c = divmod(i, cols)
        out[r * height : (r + 1) * height, c * width : (c + 1) * width] = panel
    return out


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
