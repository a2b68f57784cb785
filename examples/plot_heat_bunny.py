"""Heat diffusion from one vertex of the Stanford bunny
====================================================

Thesis Sec. 4.2, Fig. 4.10: heat starts as a discrete Dirac delta
:math:`\\delta_x` at one vertex (:func:`ddgkit.delta_function`, unit total heat)
and spreads by the heat equation :math:`\\partial_t u = \\Delta u`. As in the
thesis, each picture is a *single* backward-Euler step of length :math:`t`,

.. math:: (A + t\\, W)\\, u_t = A\\, \\delta_x,

one sparse solve with the matrix factorised once per time
(:class:`ddgkit.HeatSolver`). The total heat :math:`\\mathbf 1^\\top A u_t`
stays 1 (:math:`W` has zero row sums); the radius it reaches grows like
:math:`\\sqrt{t}`, so the four times are a factor of 10 apart. Each panel has
its own colour scale, from 0 to the 99.9th percentile of :math:`u` (it falls
roughly like :math:`1/t`): only the spike at the source is clipped to yellow.

The bunny (35,947 vertices, with holes in its base) is read from
``../shared/meshes/stanford-bunny.obj`` beside the project when that file
exists (ddgkit does not ship it); otherwise the built-in spot is used. Pass
another mesh with ``--mesh``.

Run: ``python examples/plot_heat_bunny.py --out gallery-output``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import ddgkit as ddg

#: this folder (sphinx-gallery runs the script from it, without ``__file__``)
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
BUNNY = HERE.parents[1] / "shared" / "meshes" / "stanford-bunny.obj"


def load_mesh(path: str | Path | None = None) -> tuple[np.ndarray, np.ndarray, str]:
    """The bunny when it is there (or ``path``), else spot; with a name for the title."""
    candidate = Path(path) if path is not None else BUNNY
    if candidate.is_file():
        V, F = ddg.read_mesh(candidate)
        return V, F, candidate.stem
    V, F = ddg.load_spot()
    return V, F, "spot"


def source_vertex(V: np.ndarray) -> int:
    """The vertex nearest the camera of the front view (largest z): on the bunny, its flank."""
    return int(np.argmax(V[:, 2]))


def main(out: str | Path = "gallery-output", mesh: str | Path | None = None) -> list[Path]:
    """Write the figure into ``out`` and return its path."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    V, F, name = load_mesh(mesh)
    src = source_vertex(V)
    u0 = ddg.delta_function(V, F, src)
    size = float(np.ptp(V, axis=0).max())
    times = [(size * f) ** 2 for f in (0.02, 0.063, 0.2, 0.63)]  # sqrt(t) = 2% ... 63% of the size
    tiles = []
    for t in times:
        u = ddg.HeatSolver(V, F, dt=t).step(u0)
        title = f"t = {t:.2g} len^2 (t^0.5 = {np.sqrt(t) / size:.0%} of the size)"
        top = float(np.percentile(u, 99.9))  # clip only the spike at the source itself
        tiles.append(ddg.render_fields(
            V, F, {title: u}, views=["front"], width=560, height=460, limits=(0.0, top),
            diverging=False, isolines=7, labels={title: "u (1/len^2)"}, marks=[src],
            mark_label="heat source",
        ))
    image = np.vstack([np.hstack(tiles[:2]), np.hstack(tiles[2:])])
    path = out / f"heat_{name}.png"
    ddg.save_png(path, image)
    return [path]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])  # "" under sphinx-gallery
    parser.add_argument("--out", default="gallery-output", help="output folder")
    parser.add_argument("--mesh", default=None, help="mesh file (default: the bunny, else spot)")
    args = parser.parse_args()
    for p in main(args.out, args.mesh):
        print(p)
