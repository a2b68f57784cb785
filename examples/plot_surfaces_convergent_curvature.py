"""Curvature that converges: cotan against osculating jets and the normal cycle
============================================================================

Issue 29 (SCOPE K1-K4): on an irregular mesh the pointwise cotan mean
curvature does not converge (Hildebrandt, Polthier and Wardetzky 2006): on a
unit sphere whose vertices are moved tangentially by up to 30 % of the edge
length, its error stays at 5 % of ``H = 1`` on average however fine the mesh,
and the largest error grows. Both rows of this figure show the same jittered
icosphere (subdivision 4) with one colour scale, ``H`` from 0.8 to 1.2:

* left, :func:`ddgkit.mean_curvature` (cotan, mixed Voronoi areas): speckled;
* middle, ``method="jet"`` (:func:`ddgkit.jet_curvatures`, a degree-3 height
  function over each vertex's 2-ring, Cazals and Pouget 2005): uniform, second
  order under refinement;
* right, ``method="normal_cycle"`` (:func:`ddgkit.normal_cycle_curvatures`,
  Cohen-Steiner and Morvan 2003, a smooth ball of three local edge lengths).

The second row is the error ``|H - 1|`` on a scale from 0 to 0.1. The
numbers under refinement are in ``ddgkit verify`` (rows ``H_cotan``,
``H_jet``, ``H_normal_cycle`` on the jittered sphere).

Run: ``python examples/plot_surfaces_convergent_curvature.py --out gallery-output``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import ddgkit as ddg

VIEWS = [(20.0, 25.0)]
METHODS = {"cotan": "cotan", "jet": "osculating jet", "normal_cycle": "normal cycle"}


def jittered_sphere(subdivisions: int = 4, amount: float = 0.3, seed: int = 4):
    """A unit icosphere with every vertex moved tangentially, then put back on the sphere."""
    V, F = ddg.icosphere(1.0, subdivisions)
    h = float(ddg.face_edge_lengths(V, F).mean())
    rng = np.random.default_rng(seed)
    d = rng.uniform(-1, 1, size=V.shape)
    d -= np.einsum("ij,ij->i", d, V)[:, None] * V
    V = V + amount * h * d
    return V / np.linalg.norm(V, axis=1, keepdims=True), F


def main(out: str | Path = "gallery-output") -> list[Path]:
    """Write the figure into ``out`` and return its path."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    V, F = jittered_sphere()
    rows = []
    for what, lim in (("H", (0.8, 1.2)), ("|H - 1|", (0.0, 0.1))):
        tiles = []
        for method, name in METHODS.items():
            H = ddg.mean_curvature(V, F, method=method)
            values = H if what == "H" else np.abs(H - 1.0)
            title = f"{what}, {name}"
            tiles.append(ddg.render_fields(
                V, F, {title: values}, views=VIEWS, width=360, height=330, limits=lim,
                diverging=False, labels={title: f"{what} (1/len)"}, columns=1,
            ))
        rows.append(np.hstack(tiles))
    return [ddg.save_png(out / "surfaces_convergent_curvature.png", np.vstack(rows))]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])  # "" under sphinx-gallery
    parser.add_argument("--out", default="gallery-output", help="output folder")
    for p in main(parser.parse_args().out):
        print(p)
