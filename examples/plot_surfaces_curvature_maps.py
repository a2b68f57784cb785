"""Curvature maps of spot and a torus
==================================

Thesis Sec. 3.6, Figs. 3.5 to 3.8: the four pointwise curvatures of a triangle
mesh, each drawn as a colour map with a diverging palette centred at zero
(red positive, blue negative, white zero):

* Gaussian curvature :math:`K_i = (2\\pi - \\sum_j \\theta_i^j) / A_i`, the angle
  defect over the Voronoi area (:func:`ddgkit.gaussian_curvature`);
* mean curvature :math:`H_i = (HN)_i \\cdot N_i`, the cotan mean-curvature
  normal projected on the vertex normal (:func:`ddgkit.mean_curvature`);
* principal curvatures :math:`\\kappa_{1,2} = H \\pm \\sqrt{H^2 - K}`
  (:func:`ddgkit.principal_curvatures`).

Spot's coordinates have no physical unit, so the colour bars are in
``1/len`` and ``1/len^2`` (len = one model unit). Discrete curvature is
heavy-tailed (the horn tips reach :math:`|K| \\approx 2000` while the body
is near 1), so the limits are the 85th percentile of :math:`|\\cdot|`,
symmetric about zero; larger values are clipped to the end colours. On the
torus (:math:`R = 1`, :math:`r = 0.4`) the exact values are known:
:math:`\\kappa_1 = 1/r = 2.5`, and :math:`K` runs from :math:`-1/(r(R - r))
= -4.17` on the inner equator to :math:`1/(r(R + r)) = 1.79` on the outer one.

Run: ``python examples/plot_surfaces_curvature_maps.py --out gallery-output``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import ddgkit as ddg

SPOT_VIEWS = [(-30.0, 15.0), (150.0, 15.0)]  # from spot's own front: face three-quarter, back
TORUS_VIEWS = [(20.0, 55.0)]


def curvature_fields(V: np.ndarray, F: np.ndarray) -> dict[str, np.ndarray]:
    """The four pointwise curvatures, keyed by panel title."""
    pc = ddg.principal_curvatures(V, F)
    return {
        "Gaussian curvature K": ddg.gaussian_curvature(V, F),
        "mean curvature H": ddg.mean_curvature(V, F),
        "max principal curvature k1": pc.k1,
        "min principal curvature k2": pc.k2,
    }


UNITS = {
    "Gaussian curvature K": "K (1/len^2)",
    "mean curvature H": "H (1/len)",
    "max principal curvature k1": "k1 (1/len)",
    "min principal curvature k2": "k2 (1/len)",
}


def curvature_panels(V: np.ndarray, F: np.ndarray, views, *, percentile: float | None,
                     width: int, height: int) -> np.ndarray:
    """A 2 x 2 grid of curvature maps, each with its own symmetric limits and colour bar."""
    tiles = []
    for name, values in curvature_fields(V, F).items():
        if percentile is None:
            h = float(np.abs(values).max())
        else:
            h = float(np.percentile(np.abs(values), percentile))
        tiles.append(ddg.render_fields(
            V, F, {name: values}, views=views, width=width, height=height,
            limits=(-h, h), diverging=True, labels={name: UNITS[name]}, columns=1,
        ))
    return np.vstack([np.hstack(tiles[:2]), np.hstack(tiles[2:])])


def main(out: str | Path = "gallery-output") -> list[Path]:
    """Write the figures into ``out`` and return their paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    V, F = ddg.load_spot()
    spot = curvature_panels(V, F, SPOT_VIEWS, percentile=85.0, width=620, height=380)
    T, G = ddg.torus(1.0, 0.4, 96, 48)
    torus = curvature_panels(T, G, TORUS_VIEWS, percentile=None, width=420, height=330)
    return [
        ddg.save_png(out / "surfaces_curvature_spot.png", spot),
        ddg.save_png(out / "surfaces_curvature_torus.png", torus),
    ]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])  # "" under sphinx-gallery
    parser.add_argument("--out", default="gallery-output", help="output folder")
    for p in main(parser.parse_args().out):
        print(p)
