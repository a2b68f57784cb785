"""Laplace-Beltrami eigenfunctions of spot and low-pass reconstruction
===================================================================

Thesis Sec. 4.1.2, Fig. 4.6, Eq. (4.5): the generalised eigenproblem
:math:`W \\phi_j = \\lambda_j A \\phi_j` (cotan stiffness :math:`W`, lumped
mass :math:`A`) gives the "manifold harmonics" of a surface, the discrete
counterpart of Fourier modes: :math:`\\phi_0` is constant
(:math:`\\lambda_0 = 0`), and each later mode oscillates faster, with more
nodal domains (the black isolines include the zero set).

Projecting the vertex positions onto the first :math:`k` modes,

.. math:: V_k = \\Phi_k \\Phi_k^{\\top} A V,

keeps only the coarse shape: a few modes give a blob, a few dozen the legs
and head, and the details (ears, horns) come last. This is the ideal
low-pass filter of :func:`ddgkit.spectral_reconstruction`, computed here
from one set of eigenpairs of a :class:`ddgkit.LaplacianEigensolver`.

Run: ``python examples/plot_spectral_eigenfunctions.py --out gallery-output``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ddgkit as ddg  # noqa: E402

VIEW = (-30.0, 15.0)  # spot's face, three-quarter (angles from its own front)
MODES = (6, 15, 40, 100)


def main(out: str | Path = "gallery-output") -> list[Path]:
    """Write the figures into ``out`` and return their paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    V, F = ddg.load_spot()
    solver = ddg.LaplacianEigensolver(V, F)
    pairs = solver.eigenpairs(max(MODES))

    # 1. the first eigenfunctions (phi_1 ... phi_8), with isolines
    eig = _eigen_panels(V, F, pairs)
    p1 = ddg.save_png(out / "spectral_eigenfunctions.png", eig)

    # 2. low-pass reconstruction of the geometry from k modes
    A = solver.A
    fig, axes = plt.subplots(1, len(MODES) + 1, figsize=(17, 4.6), constrained_layout=True)
    shapes = {"original (2930 vertices)": V}
    for k in MODES:
        Phi = pairs.vectors[:, :k]
        Vk = Phi @ (Phi.T @ (A @ V))
        err = np.linalg.norm(Vk - V, axis=1)
        shapes[f"k = {k} modes\nRMS error {np.sqrt(np.mean(err**2)):.3f} len"] = Vk
    for ax, (title, X) in zip(axes, shapes.items(), strict=True):
        ax.imshow(ddg.render_mesh(X, F, views=[VIEW], width=360, height=380))
        ax.set_title(title, fontsize=10)
        ax.set_axis_off()
    fig.suptitle("Low-pass reconstruction V_k = Phi_k Phi_k^T A V from the first k "
                 "Laplace-Beltrami eigenfunctions", fontsize=12)
    p2 = out / "spectral_reconstruction.png"
    fig.savefig(p2, dpi=90)
    plt.close(fig)
    return [p1, p2]


def _eigen_panels(V: np.ndarray, F: np.ndarray, pairs) -> np.ndarray:
    """One panel per eigenfunction, limits symmetric about zero, isolines through zero."""
    tiles = []
    for j in range(1, 9):
        phi = pairs.vectors[:, j]
        h = float(np.abs(phi).max())
        levels = np.linspace(-h, h, 11)[1:-1]  # nine levels, the middle one is the zero set
        title = f"phi_{j}   lambda_{j} = {pairs.values[j]:.3g} (1/len^2)"
        tiles.append(ddg.render_fields(
            V, F, {title: phi}, views=[VIEW], width=330, height=330, limits=(-h, h),
            diverging=True, isolines=levels, labels={title: "phi (1/len)"},
        ))
    return np.vstack([np.hstack(tiles[:4]), np.hstack(tiles[4:])])


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])  # "" under sphinx-gallery
    parser.add_argument("--out", default="gallery-output", help="output folder")
    for p in main(parser.parse_args().out):
        print(p)
