"""Colour maps and colour scales for scalar fields (NumPy only).

Each map is a short table of control colours at evenly spaced positions in
``[0, 1]``, linearly interpolated in sRGB. The tables are nine samples of the
well-known perceptual maps (viridis and magma by van der Walt and Smith,
cividis by Nuñez et al., and Moreland's cool-warm diverging map), rounded to
three decimals; nine stops keep the maps' lightness monotone (or, for the
diverging maps, monotone on each side of the centre) to within the rounding.
``"heat"`` is ddgkit's own sequential map, the default for non-negative
fields: its lightness falls from L* 93 (a pale cream, still distinct from a
white background) to L* 24, so the low end, which covers most of a heat or
distance picture, stays light under shading instead of turning into a black
silhouette.

:func:`color_scale` is the one place where colour limits are decided; the
PNG renderer, the viewer page and the report all take their limits, map and
colour-bar words from the :class:`ColorScale` it returns.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_option
from ..errors import ParameterError

__all__ = [
    "COLORMAPS",
    "DIVERGING",
    "NOISE_RTOL",
    "ROBUST_PERCENTILES",
    "UNREACHABLE_COLOR",
    "ColorScale",
    "apply_colormap",
    "color_limits",
    "color_scale",
    "colormap_table",
    "noise_floor",
]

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
    "heat": (
        (0.988, 0.925, 0.700), (0.980, 0.840, 0.540), (0.975, 0.730, 0.400),
        (0.955, 0.600, 0.300), (0.905, 0.465, 0.245), (0.820, 0.340, 0.225),
        (0.700, 0.230, 0.240), (0.560, 0.150, 0.270), (0.420, 0.090, 0.290),
    ),
    "gray": ((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),
}

#: colour of unreachable vertices (``+inf``, e.g. the distance to another piece
#: of the mesh): a neutral grey that none of the maps uses, named on the colour bar
UNREACHABLE_COLOR = (0.55, 0.55, 0.55)

#: the default map of fields that are not signed
SEQUENTIAL_DEFAULT = "heat"

#: percentiles of the ``"robust"`` limits
ROBUST_PERCENTILES = (2.0, 98.0)


#: relative noise floor: a value ``v`` of a quantity of natural scale ``s`` with
#: ``|v| <= NOISE_RTOL * s`` is rounding noise and is drawn as zero
NOISE_RTOL = 1e-9

#: maps meant for signed data, centred on their middle colour
DIVERGING = ("coolwarm", "rdbu")


def colormap_table(cmap: str = "viridis", n: int = 256) -> FloatArray:
    """Colours of a named map sampled at ``n`` evenly spaced positions.

    Parameters
    ----------
    cmap : {"viridis", "magma", "cividis", "coolwarm", "rdbu", "heat", "gray"}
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


def noise_floor(length: float, power: int) -> float:
    r"""Magnitude below which a quantity of units ``length**power`` is rounding noise.

    .. math::

        \varepsilon = \texttt{NOISE\_RTOL} \cdot L^{p},

    with :data:`NOISE_RTOL` ``= 1e-9`` and ``L`` a length of the mesh (ddgkit
    uses the diagonal of its bounding box). A flat mesh's Gaussian curvature
    (``p = -2``) of about ``1e-17`` is then zero, while any curvature a real
    surface has (at least ``1/L**2`` times a small factor) stays.

    Parameters
    ----------
    length : float
        The mesh's length scale, positive and finite.
    power : int
        Exponent of length in the quantity's units (``-2`` for Gaussian
        curvature, ``-1`` for mean curvature, ``1`` for distance).

    Returns
    -------
    float
        The absolute noise floor, to pass as ``zero_below``.

    Raises
    ------
    ParameterError
        If ``length`` is not positive and finite.

    Examples
    --------
    >>> noise_floor(2.0, -2)
    2.5e-10
    """
    L = float(length)
    if not (np.isfinite(L) and L > 0):
        raise ParameterError(f"`length` must be positive and finite; got {length!r}",
                             parameter="length")
    return float(NOISE_RTOL * L ** int(power))


@dataclass(frozen=True)
class ColorScale:
    """How a scalar field becomes colour: limits, map and the words for its colour bar.

    Made by :func:`color_scale`; the renderer, the viewer and the report use
    the same object, so the same field gets the same colours everywhere.

    Attributes
    ----------
    lo, hi : float
        Colour limits, ``lo < hi``; values outside take the end colours.
    cmap : str
        Name of the map in :data:`COLORMAPS`.
    diverging : bool
        Limits symmetric about ``center`` (signed data).
    center : float
        The value of the map's middle colour when ``diverging``.
    data_min, data_max : float
        Range of the finite values after the noise floor (NaN if none).
    rule : str
        How the limits were chosen: ``"min-max"``, ``"given"`` or the
        percentiles, e.g. ``"2nd-98th percentile"``.
    clipped_low, clipped_high : bool
        Some values lie below ``lo`` (above ``hi``): the bar shows an
        extended end.
    zero_below : float
        Noise floor: values with ``|v| <= zero_below`` are drawn as zero.
    n_zeroed : int
        Non-zero values that the noise floor drew as zero.
    n_unreachable : int
        Values equal to ``+inf``, drawn in :data:`UNREACHABLE_COLOR`.
    """

    lo: float
    hi: float
    cmap: str
    diverging: bool
    center: float
    data_min: float
    data_max: float
    rule: str
    clipped_low: bool
    clipped_high: bool
    zero_below: float
    n_zeroed: int
    n_unreachable: int

    def prepare(self, values: ArrayLike) -> FloatArray:
        """The values as drawn: noise set to zero (``+inf`` and NaN kept)."""
        v = np.array(values, dtype=np.float64).ravel()
        if self.zero_below > 0:
            v[np.abs(v) <= self.zero_below] = 0.0
        return v

    def colors(self, values: ArrayLike) -> FloatArray:
        """Colours (sRGB, ``(k, 3)``) of values: the map's, grey for ``+inf``, mid-grey for NaN."""
        v = self.prepare(values)
        out = _lookup(self.cmap, (v - self.lo) / (self.hi - self.lo))
        out[np.isnan(v) | (v == -np.inf)] = 0.5
        out[v == np.inf] = UNREACHABLE_COLOR
        return out

    def notes(self) -> list[str]:
        """Short sentences for the colour bar: range, clipping, noise floor, unreachable."""
        out = []
        if np.isnan(self.data_min):
            out.append("no finite values")
        elif self.data_min == self.data_max:
            out.append(f"all values {_g(self.data_min)}")
        else:
            out.append(f"data {_g(self.data_min)} to {_g(self.data_max)}")
        if self.clipped_low or self.clipped_high:
            ends = ("both ends" if self.clipped_low and self.clipped_high
                    else "low end" if self.clipped_low else "high end")
            out.append(f"clipped at the {self.rule} ({ends})")
        if self.n_zeroed:
            out.append(f"|v| <= {_g(self.zero_below)} drawn as 0")
        return out

    def to_dict(self) -> dict[str, Any]:
        """The scale as plain JSON-ready values (for the viewer page)."""
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        for k in ("data_min", "data_max"):
            d[k] = None if np.isnan(d[k]) else d[k]
        d["notes"] = self.notes()
        return d


def _g(x: float) -> str:
    return f"{x:.3g}"


def _ordinal(p: float) -> str:
    k = int(round(p))
    suffix = "th" if 10 <= k % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")
    return f"{k}{suffix}"


def color_scale(
    values: ArrayLike,
    limits: None | str | Sequence[float] = "robust",
    *,
    diverging: bool | None = None,
    center: float = 0.0,
    cmap: str | None = None,
    zero_below: float | None = None,
) -> ColorScale:
    r"""Colour limits and map of a scalar field: the one rule PNGs, viewer and report share.

    1. *Noise floor*: values with :math:`|v| \le \varepsilon` (``zero_below``,
       see :func:`noise_floor`) are zero.
    2. *Limits* from the finite values: ``"robust"`` takes the
       :data:`ROBUST_PERCENTILES` (2nd and 98th) on a side only where the
       tail beyond it is longer than the distance from it to the median (the
       spikes of discrete curvature; a smooth field, a distance or an
       eigenfunction keeps its full range); ``None`` takes the minimum and
       maximum; a pair is used as given.
    3. *Diverging* (signed data): the limits become symmetric about ``center``,

       .. math::

           (\ell, u) \mapsto (c - h, c + h), \qquad h = \max(|\ell - c|, |u - c|).

       The default decides per field: diverging when the values after step 1
       have both signs (or are all ``center``).

    ``+inf`` marks unreachable vertices and is counted, not used for limits.

    Parameters
    ----------
    values : (k,) array_like of float
        The field (any shape; flattened). NaN and ``-inf`` are ignored.
    limits : None, "robust" or (lo, hi)
        As above.
    diverging : bool, optional
        Force (or forbid) a diverging scale.
    center : float
        The value of the middle colour when diverging.
    cmap : str, optional
        A map in :data:`COLORMAPS`; default ``"coolwarm"`` when diverging and
        ``"heat"`` otherwise.
    zero_below : float, optional
        Noise floor (absolute, non-negative); default none.

    Returns
    -------
    ColorScale
        With ``lo < hi``; a constant field gets a unit-wide interval around its
        value (a zero field diverging gets ``(-1, 1)``).

    Raises
    ------
    ParameterError
        If ``limits`` is not one of the forms above, a pair has
        ``lo >= hi``, ``cmap`` is unknown or ``zero_below`` is negative.

    Examples
    --------
    >>> s = color_scale([-1.0, 0.5, 3.0])
    >>> s.lo, s.hi, s.cmap, s.diverging
    (-3.0, 3.0, 'coolwarm', True)
    >>> color_scale([1e-17, -2e-17, 3e-17], zero_below=1e-9).notes()
    ['all values 0', '|v| <= 1e-09 drawn as 0']
    """
    v = np.array(values, dtype=np.float64).ravel()
    eps = 0.0
    if zero_below is not None:
        eps = float(zero_below)
        if not (np.isfinite(eps) and eps >= 0):
            raise ParameterError(f"`zero_below` must be finite and >= 0; got {zero_below!r}",
                                 parameter="zero_below")
    n_unreachable = int(np.count_nonzero(v == np.inf))
    fin = v[np.isfinite(v)]
    n_zeroed = 0
    if eps > 0:
        small = np.abs(fin) <= eps
        n_zeroed = int(np.count_nonzero(small & (fin != 0)))
        fin = np.where(small, 0.0, fin)
    dmin = float(fin.min()) if fin.size else np.nan
    dmax = float(fin.max()) if fin.size else np.nan
    rule = "min-max"
    if limits is None or (isinstance(limits, str) and limits == "robust"):
        if fin.size == 0:
            lo, hi = 0.0, 1.0
        else:
            lo, hi = dmin, dmax
            if limits is not None:
                plo, med, phi = (float(x) for x in np.percentile(
                    fin, [ROBUST_PERCENTILES[0], 50.0, ROBUST_PERCENTILES[1]]))
                if plo - dmin > med - plo:  # a spiky tail: longer than the bulk's half
                    lo = plo
                if dmax - phi > phi - med:
                    hi = phi
                a, b = ROBUST_PERCENTILES
                rule = f"{_ordinal(a)}-{_ordinal(b)} percentile"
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
        rule = "given limits"
    c = float(center)
    zero = fin.size > 0 and dmin == dmax == c  # all zero (after the noise floor)
    div = (lo < c < hi or zero) if diverging is None else bool(diverging)
    if div:
        h = max(abs(lo - c), abs(hi - c))
        lo, hi = (c - h, c + h) if h > 0 else (c - 1.0, c + 1.0)
    if not hi > lo:  # constant field
        mid = 0.5 * (lo + hi)
        lo, hi = mid - 0.5, mid + 0.5
    name = cmap if cmap is not None else ("coolwarm" if div else SEQUENTIAL_DEFAULT)
    as_option(name, tuple(COLORMAPS), "cmap")
    return ColorScale(
        lo=float(lo), hi=float(hi), cmap=name, diverging=div, center=c,
        data_min=dmin, data_max=dmax, rule=rule,
        clipped_low=bool(fin.size and dmin < lo), clipped_high=bool(fin.size and dmax > hi),
        zero_below=eps, n_zeroed=n_zeroed, n_unreachable=n_unreachable,
    )


def color_limits(
    values: ArrayLike,
    limits: None | str | Sequence[float] = None,
    *,
    diverging: bool = False,
    center: float = 0.0,
) -> tuple[float, float]:
    r"""Lower and upper colour limits for a scalar field (the limits of :func:`color_scale`).

    With ``diverging``, the limits are made symmetric about ``center``:

    .. math::

        (\ell, u) \mapsto (c - h, c + h), \qquad h = \max(|\ell - c|, |u - c|).

    Parameters
    ----------
    values : (k,) array_like of float
        The field (any shape; flattened). Non-finite entries are ignored.
    limits : None, "robust" or (lo, hi)
        ``None`` uses the minimum and maximum, ``"robust"`` the 2nd and 98th
        percentiles on each side where the tail beyond is longer than the
        distance to the median (so that a few spikes, common in discrete
        curvature, do not wash out the picture), and a pair is used as given.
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
    s = color_scale(values, limits, diverging=bool(diverging), center=center, cmap="gray")
    return s.lo, s.hi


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
