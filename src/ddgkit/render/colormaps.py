"""Colour maps and colour limits for scalar fields (NumPy only).

Each map is a short table of control colours at evenly spaced positions in
``[0, 1]``, linearly interpolated in sRGB. The tables are nine samples of the
well-known perceptual maps (viridis and magma by van der Walt and Smith,
cividis by Nuñez et al., and Moreland's cool-warm diverging map), rounded to
three decimals; nine stops keep the maps' lightness monotone (or, for the
diverging maps, monotone on each side of the centre) to within the rounding.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_option
from ..errors import ParameterError

__all__ = ["COLORMAPS", "DIVERGING", "apply_colormap", "color_limits", "colormap_table"]

#: control colours (sRGB in [0, 1]) at positions linspace(0, 1, len(table))
COLORMAPS: dict[str, tuple[tuple[float, float, float], ...]] = {
    "viridis": (
        (0.267, 0.005, 0.329), (0.279, 0.175, 0.483), (0.230, 0.322, 0.546),
        (0.173, 0.449, 0.558), (0.128, 0.567, 0.551), (0.158, 0.684, 0.502),
        (0.369, 0.789, 0.383), (0.678, 0.864, 0.190), (0.993, 0.906, 0.144),
    ),
    "magma": (
        (0.001, 0.000, 0.014), (0.113, 0.065, 0.277), (0.317, 0.072, 0.485),
        (0.513, 0.148, 0.508), (0.716, 0.215, 0.475), (0.904, 0.320, 0.388),
        (0.987, 0.536, 0.382), (0.997, 0.770, 0.535), (0.987, 0.991, 0.750),
    ),
    "cividis": (
        (0.000, 0.135, 0.305), (0.103, 0.220, 0.436), (0.264, 0.308, 0.423),
        (0.381, 0.395, 0.436), (0.489, 0.485, 0.471), (0.609, 0.580, 0.464),
        (0.736, 0.681, 0.424), (0.871, 0.790, 0.343), (0.996, 0.909, 0.218),
    ),
    "coolwarm": (
        (0.230, 0.299, 0.754), (0.384, 0.510, 0.918), (0.554, 0.690, 0.996),
        (0.724, 0.815, 0.976), (0.867, 0.864, 0.863), (0.960, 0.767, 0.674),
        (0.957, 0.598, 0.477), (0.865, 0.371, 0.296), (0.706, 0.016, 0.150),
    ),
    "rdbu": (
        (0.020, 0.188, 0.380), (0.163, 0.445, 0.698), (0.421, 0.676, 0.819),
        (0.761, 0.869, 0.925), (0.969, 0.966, 0.965), (0.982, 0.801, 0.706),
        (0.895, 0.504, 0.400), (0.728, 0.155, 0.197), (0.404, 0.000, 0.122),
    ),
    "gray": ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),
}

#: maps meant for signed data, centred on their middle colour
DIVERGING = ("coolwarm", "rdbu")


def colormap_table(cmap: str = "viridis", n: int = 256) -> FloatArray:
    """Colours of a named map sampled at ``n`` evenly spaced positions.

    Parameters
    ----------
    cmap : {"viridis", "magma", "cividis", "coolwarm", "rdbu", "gray"}
        The map's name (see :data:`COLORMAPS`).
    n : int
        Number of samples, at least 2.

    Returns
    -------
    table : (n, 3) numpy.ndarray of float64
        sRGB colours in ``[0, 1]``; row 0 is the colour of the lower limit and
        row ``n - 1`` that of the upper limit.

    Raises
    ------
    ParameterError
        If ``cmap`` is not a known map or ``n < 2``.

    Examples
    --------
    >>> colormap_table("gray", 3)
    array([[0. , 0. , 0. ],
           [0.5, 0.5, 0.5],
           [1. , 1. , 1. ]])
    """
    as_option(cmap, tuple(COLORMAPS), "cmap")
    if int(n) != n or n < 2:
        raise ParameterError(f"`n` must be an integer >= 2, got {n!r}", parameter="n")
    return _lookup(cmap, np.linspace(0.0, 1.0, int(n)))


def _lookup(cmap: str, t: FloatArray) -> FloatArray:
    """Interpolate the control table of ``cmap`` at positions ``t`` (clipped to [0, 1])."""
    table = np.asarray(COLORMAPS[cmap], dtype=np.float64)
    pos = np.linspace(0.0, 1.0, len(table))
    t = np.clip(t, 0.0, 1.0)
    return np.stack([np.interp(t, pos, table[:, c]) for c in range(3)], axis=-1)


def color_limits(
    values: ArrayLike,
    limits: None | str | Sequence[float] = None,
    *,
    diverging: bool = False,
    center: float = 0.0,
) -> tuple[float, float]:
    r"""Lower and upper colour limits for a scalar field.

    With ``diverging``, the limits are made symmetric about ``center``:

    .. math::

        (\ell, u) \mapsto (c - h, c + h), \qquad h = \max(|\ell - c|, |u - c|).

    Parameters
    ----------
    values : (k,) array_like of float
        The field (any shape; flattened). Non-finite entries are ignored.
    limits : None, "robust" or (lo, hi)
        ``None`` uses the minimum and maximum, ``"robust"`` the 2nd and 98th
        percentiles (so that a few spikes, common in discrete curvature, do not
        wash out the picture), and a pair is used as given.
    diverging : bool
        Centre the limits on ``center``, for signed data.
    center : float
        The value that maps to the middle colour when ``diverging``.

    Returns
    -------
    (lo, hi) : tuple of float
        With ``lo < hi``; a constant field gets a unit-wide interval around it.

    Raises
    ------
    ParameterError
        If ``limits`` is not one of the forms above, or is a pair with
        ``lo >= hi``.

    Examples
    --------
    >>> color_limits([-1.0, 0.5, 3.0])
    (-1.0, 3.0)
    >>> color_limits([-1.0, 0.5, 3.0], diverging=True)
    (-3.0, 3.0)
    """
    v = np.asarray(values, dtype=np.float64).ravel()
    v = v[np.isfinite(v)]
    if limits is None or (isinstance(limits, str) and limits == "robust"):
        if v.size == 0:
            lo, hi = 0.0, 1.0
        elif limits is None:
            lo, hi = float(v.min()), float(v.max())
        else:
            lo, hi = (float(x) for x in np.percentile(v, [2.0, 98.0]))
    elif isinstance(limits, str):
        raise ParameterError(
            f"`limits` must be None, 'robust' or a pair (lo, hi); got {limits!r}",
            parameter="limits",
        )
    else:
        lo, hi = _as_pair(limits)
        if not lo < hi:
            raise ParameterError(
                f"`limits` must satisfy lo < hi; got ({lo}, {hi})", parameter="limits"
            )
    if diverging:
        c = float(center)
        h = max(abs(lo - c), abs(hi - c))
        lo, hi = c - h, c + h
    if not hi > lo:  # constant field
        mid = 0.5 * (lo + hi)
        lo, hi = mid - 0.5, mid + 0.5
    return lo, hi


def _as_pair(limits: Any) -> tuple[float, float]:
    try:
        lo, hi = (float(x) for x in limits)
    except (TypeError, ValueError):
        raise ParameterError(
            f"`limits` must be None, 'robust' or a pair (lo, hi); got {limits!r}",
            parameter="limits",
        ) from None
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise ParameterError(f"`limits` must be finite; got ({lo}, {hi})", parameter="limits")
    return lo, hi


def apply_colormap(
    values: ArrayLike,
    cmap: str = "viridis",
    limits: None | str | Sequence[float] = None,
    *,
    diverging: bool = False,
    center: float = 0.0,
) -> FloatArray:
    r"""Colours of a scalar field under a colour map (pointwise).

    Each value is normalised by the colour limits,

    .. math::

        t = \operatorname{clip}\!\left(\frac{s - \ell}{u - \ell}, 0, 1\right),

    and ``t`` is looked up in the map's table by linear interpolation.

    Parameters
    ----------
    values : (k,) array_like of float
        The field. NaN maps to mid-grey.
    cmap : str
        A name in :data:`COLORMAPS`.
    limits, diverging, center
        As in :func:`color_limits`.

    Returns
    -------
    colors : (k, 3) numpy.ndarray of float64
        sRGB in ``[0, 1]``.

    Raises
    ------
    ParameterError
        On an unknown map or bad limits.

    Examples
    --------
    >>> apply_colormap([0.0, 1.0, 2.0], "gray")
    array([[0. , 0. , 0. ],
           [0.5, 0.5, 0.5],
           [1. , 1. , 1. ]])
    """
    as_option(cmap, tuple(COLORMAPS), "cmap")
    v = np.asarray(values, dtype=np.float64).ravel()
    lo, hi = color_limits(v, limits, diverging=diverging, center=center)
    out = _lookup(cmap, (v - lo) / (hi - lo))
    out[~np.isfinite(v)] = 0.5
    return out
