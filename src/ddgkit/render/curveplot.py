"""Plane and space curve plots coloured by curvature (matplotlib, imported lazily)."""

from __future__ import annotations

import os
import sys
from typing import Any

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_flag, as_polyline, as_positive
from ..errors import ParameterError
from .colormaps import COLORMAPS, color_limits, colormap_table

__all__ = ["plot_curve"]


def _require_matplotlib() -> None:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise ImportError(
            "plot_curve needs matplotlib, which is not installed; install it with "
            "`pip install matplotlib` or `pip install ddgkit[plot]`"
        ) from None


def _new_figure() -> Any:
    """A new figure: through pyplot if the caller uses pyplot, else a bare Figure.

    A bare :class:`matplotlib.figure.Figure` needs no GUI backend and is not
    kept alive by pyplot's figure manager, so scripts and servers can make
    many plots without a display and without leaking figures.
    """
    if "matplotlib.pyplot" in sys.modules:
        return sys.modules["matplotlib.pyplot"].figure(figsize=(6, 5))
    from matplotlib.figure import Figure

    return Figure(figsize=(6, 5))


def _default_values(P: FloatArray, closed: bool, planar: bool) -> FloatArray:
    from ..curves.curvature import curve_curvature

    return curve_curvature(P[:, :2] if planar else P, closed=closed)


def plot_curve(
    P: ArrayLike,
    values: ArrayLike | None = None,
    *,
    closed: bool = False,
    ax: Any = None,
    path: str | os.PathLike[str] | None = None,
    cmap: str | None = None,
    limits: None | str | tuple[float, float] = None,
    diverging: bool | None = None,
    label: str = "curvature (1/length)",
    linewidth: float = 2.5,
    title: str | None = None,
    colorbar: bool = True,
    color: str | tuple[float, float, float] | None = None,
) -> Any:
    r"""Matplotlib axes with a polyline drawn in colour by a per-point value.

    By default the colour is the pointwise curvature
    ``ddgkit.curves.curvature.curve_curvature`` (turning angle over dual
    length, :math:`\kappa_i = \alpha_i / \bar\ell_i`), signed for a plane
    curve and non-negative for a space curve. Each edge gets the mean of its
    two end values.

    Parameters
    ----------
    P : (k, 2) or (k, 3) array_like of float
        Points of the curve. ``(k, 3)`` input with all ``z == 0`` is drawn as
        a plane curve; otherwise a 3-D axes is used.
    values : (k,) array_like of float, optional
        Per-point values to show (default: curvature).
    closed : bool
        Whether the last point joins the first.
    ax : matplotlib Axes, optional
        Draw into this axes (a 3-D one for a space curve); by default a new
        figure is made.
    path : str or path-like, optional
        Save the figure there (any format matplotlib writes, e.g. ``.png``).
    cmap : str, optional
        A map of :data:`ddgkit.render.COLORMAPS`; default ``"coolwarm"`` for
        signed values and ``"viridis"`` otherwise.
    limits : None, "robust" or (lo, hi)
        Colour limits, see :func:`~ddgkit.render.color_limits`.
    diverging : bool, optional
        Centre the limits on zero; default when the values change sign.
    label : str
        Colour-bar caption.
    linewidth : float
        Line width in points.
    title : str, optional
        Axes title.
    colorbar : bool
        Add a colour bar (turn off when drawing several curves into one axes).
    color : matplotlib colour, optional
        Draw the whole curve in this one colour instead (``values`` and the
        colour map are then ignored and no colour bar is drawn), e.g. to show
        the input curve in grey under its smoothed versions.

    Returns
    -------
    ax : matplotlib.axes.Axes
        The axes drawn into (``Axes3D`` for a space curve).

    Raises
    ------
    ImportError
        If matplotlib is not installed (the message says how to install it).
    CurveError
        If ``P`` is not a valid polyline (names the point).
    ParameterError
        If ``values`` has the wrong length or is not finite, or on an unknown
        ``cmap``.

    See Also
    --------
    render_mesh : Pictures of meshes (no matplotlib needed).

    Examples
    --------
    >>> import os, tempfile
    >>> from ddgkit.shapes import ellipse
    >>> ax = plot_curve(ellipse(64, 2.0, 1.0), closed=True,
    ...                 path=os.path.join(tempfile.mkdtemp(), "e.png"))
    >>> ax.get_aspect()
    1.0
    """
    _require_matplotlib()
    Q = as_polyline(P, closed=closed)
    linewidth = as_positive(linewidth, "linewidth")
    colorbar = as_flag(colorbar, "colorbar")
    if diverging is not None:
        diverging = as_flag(diverging, "diverging")
    k = Q.shape[0]
    planar = Q.shape[1] == 2 or bool(np.all(Q[:, 2] == 0.0))
    if values is None and color is not None:
        vals = np.zeros(k)  # one colour: nothing to compute
    elif values is None:
        vals = _default_values(Q if Q.shape[1] == 3 else np.c_[Q, np.zeros(k)], closed, planar)
    else:
        vals = np.asarray(values, dtype=np.float64)
        if vals.shape != (k,):
            raise ParameterError(
                f"`values` must have shape ({k},) (one per point); got {vals.shape}",
                parameter="values",
            )
        if not np.isfinite(vals).all():
            i = int(np.flatnonzero(~np.isfinite(vals))[0])
            raise ParameterError(f"`values` at point {i} is not finite", parameter="values",
                                 index=i)
    div = bool(vals.min() < 0.0 < vals.max()) if diverging is None else diverging
    cmap = cmap if cmap is not None else ("coolwarm" if div else "viridis")
    if cmap not in COLORMAPS:
        opts = ", ".join(repr(c) for c in COLORMAPS)
        raise ParameterError(f"`cmap` must be one of {opts}; got {cmap!r}", parameter="cmap")
    lo, hi = color_limits(vals, limits, diverging=div)

    from matplotlib.colors import ListedColormap, Normalize

    mpl_cmap = ListedColormap(colormap_table(cmap, 256), name=f"ddgkit-{cmap}")
    idx = np.arange(k)
    nxt = (idx + 1) % k
    if not closed:
        idx, nxt = idx[:-1], nxt[:-1]
    seg_vals = 0.5 * (vals[idx] + vals[nxt])
    XYZ = Q if Q.shape[1] == 3 else np.c_[Q, np.zeros(k)]
    norm = Normalize(vmin=lo, vmax=hi)
    single = color is not None
    if planar:
        from matplotlib.collections import LineCollection

        if ax is None:
            ax = _new_figure().add_subplot()
        segs = np.stack([XYZ[idx, :2], XYZ[nxt, :2]], axis=1)
        coll = LineCollection(list(segs), cmap=mpl_cmap, norm=norm, linewidths=linewidth,
                              capstyle="round")
        if color is not None:
            coll.set_color(color)
        else:
            coll.set_array(seg_vals)
        ax.add_collection(coll)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    else:
        from mpl_toolkits.mplot3d.art3d import Line3DCollection

        if ax is None:
            ax = _new_figure().add_subplot(projection="3d")
        segs = np.stack([XYZ[idx], XYZ[nxt]], axis=1)
        coll = Line3DCollection(segs, cmap=mpl_cmap, norm=norm, linewidths=linewidth)
        if color is not None:
            coll.set_color(color)
        else:
            coll.set_array(seg_vals)
        ax.add_collection(coll)
        lo_b, hi_b = XYZ.min(0), XYZ.max(0)
        half = 0.5 * float((hi_b - lo_b).max()) or 1.0
        mid = 0.5 * (lo_b + hi_b)
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
    if colorbar and not single:
        ax.figure.colorbar(coll, ax=ax, label=label, shrink=0.8)
    if title:
        ax.set_title(title)
    if path is not None:
        ax.figure.savefig(path, dpi=120, bbox_inches="tight")
    return ax
