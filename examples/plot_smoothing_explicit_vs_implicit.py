"""Explicit vs implicit Laplacian smoothing of a noisy mesh
========================================================

Thesis Sec. 4.1.2, Figs. 4.4 and 4.5, Eq. (4.3): spot with noise added along
the vertex normals is smoothed by the heat flow of its own coordinates,
:math:`\\partial_t f = \\Delta f`, discretised with the cotan stiffness matrix
:math:`W` and the lumped mass matrix :math:`A`:

* **explicit** (forward Euler) :math:`f \\leftarrow f - \\delta t\\, A^{-1} W f`
  (:func:`ddgkit.explicit_smoothing`) is stable only for
  :math:`\\delta t \\le \\delta t_{\\max} = 2 / \\lambda_{\\max}(A^{-1} W)`
  (:func:`ddgkit.explicit_time_step_limit`), a limit that shrinks with the
  square of the edge length; beyond it the highest-frequency mode is
  amplified every step and the mesh explodes (ddgkit refuses such a step
  unless ``allow_unstable=True``, used here on purpose);
* **implicit** (backward Euler) :math:`(A + \\delta t\\, W) f' = A f`
  (:func:`ddgkit.implicit_smoothing`) is stable for every step size, so one
  sparse solve replaces hundreds of explicit steps.

The plot at the bottom right follows the root-mean-square distance to the
clean mesh against flow time for several step sizes (log scale): the stable
runs fall as the noise goes (and then rise slowly as the flow also shrinks
the shape), the unstable explicit run grows exponentially.

Run: ``python examples/plot_smoothing_explicit_vs_implicit.py --out gallery-output``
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


def noisy_spot(amplitude: float = 0.25, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clean spot, and spot with Gaussian noise along its normals (``amplitude`` x mean edge)."""
    V, F = ddg.load_spot()
    h = float(ddg.edge_lengths(V, F).mean())
    noise = amplitude * h * np.random.default_rng(seed).standard_normal(len(V))
    return V, V + noise[:, None] * ddg.vertex_normals(V, F), F


def rms(X: np.ndarray, V: np.ndarray) -> float:
    """Root-mean-square distance between corresponding vertices."""
    return float(np.sqrt(((X - V) ** 2).sum(axis=1).mean()))


def picture(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """A shaded grey render of one mesh."""
    return ddg.render_mesh(V, F, views=[VIEW], width=420, height=400)


def main(out: str | Path = "gallery-output") -> list[Path]:
    """Write the figure into ``out`` and return its path."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    V, Vn, F = noisy_spot()
    dt_max = ddg.explicit_time_step_limit(Vn, F)
    T = 1.5e-3  # flow time that removes the noise
    k_explicit = int(np.ceil(T / (0.9 * dt_max)))
    panels = {
        "noisy input\n(normal noise, 0.25 x mean edge length)": Vn,
        f"explicit: {k_explicit} steps of 0.9 dt_max\n(dt_max = {dt_max:.2g}, t = {T:.2g})":
            ddg.explicit_smoothing(Vn, F, dt=T / k_explicit, steps=k_explicit),
        f"implicit: 1 step of dt = {T:.2g}\n(= {T / dt_max:.0f} dt_max, one sparse solve)":
            ddg.implicit_smoothing(Vn, F, dt=T),
        "explicit: 10 steps of 1.5 dt_max\n(unstable: the noise is amplified, x2 per step)":
            ddg.explicit_smoothing(Vn, F, dt=1.5 * dt_max, steps=10, allow_unstable=True),
        f"implicit: 1 step of dt = {10 * T:.2g}\n(= {10 * T / dt_max:.0f} dt_max: stable, "
        "and slightly shrunk)": ddg.implicit_smoothing(Vn, F, dt=10 * T),
    }

    # error against flow time for several step sizes
    curves = {}
    for factor, steps in ((0.9, (1, 10, 30, 60, 120, 250, 500)),
                          (1.5, (1, 4, 8, 12, 16, 20, 24))):
        curves[f"explicit, dt = {factor} dt_max"] = [
            (s * factor * dt_max, rms(ddg.explicit_smoothing(
                Vn, F, dt=factor * dt_max, steps=s, allow_unstable=factor > 1), V))
            for s in steps]
    for factor, steps in ((20, (1, 2, 4, 8, 16, 32)), (200, (1, 2, 3, 4))):
        curves[f"implicit, dt = {factor} dt_max"] = [
            (s * factor * dt_max, rms(ddg.implicit_smoothing(
                Vn, F, dt=factor * dt_max, steps=s), V)) for s in steps]

    fig, axes = plt.subplots(2, 3, figsize=(14, 9.2), constrained_layout=True)
    for ax, (title, X) in zip(axes.flat, panels.items(), strict=False):
        ax.imshow(picture(X, F))
        ax.set_title(title, fontsize=10)
        ax.set_axis_off()
    ax = axes.flat[5]
    for (name, pts), style in zip(curves.items(), ("o-", "x-", "s-", "d-"), strict=True):
        t, e = np.array(pts).T
        ax.plot(t, e, style, ms=4, label=name)
    ax.axhline(rms(Vn, V), color="0.5", ls=":", label="noisy input")
    ax.set_yscale("log")
    ax.set_xscale("log")
    ax.set_ylim(3e-3, 1.0)
    ax.set_xlabel("flow time t (len^2)")
    ax.set_ylabel("RMS distance to the clean mesh (len)")
    ax.set_title("error vs time: explicit beyond dt_max blows up", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.suptitle("Laplacian smoothing of a noisy spot: explicit steps are limited by stability, "
                 "implicit steps are not", fontsize=12)
    path = out / "smoothing_explicit_vs_implicit.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return [path]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])  # "" under sphinx-gallery
    parser.add_argument("--out", default="gallery-output", help="output folder")
    for p in main(parser.parse_args().out):
        print(p)
