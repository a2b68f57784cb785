"""Smoothing a noisy curve by Laplacian flow
=========================================

Thesis Sec. 4.1.1, Figs. 4.2 and 4.3: a closed plane curve (a five-petal
flower with random noise added to every point) is smoothed by the flow
:math:`\\partial_t \\gamma = \\Delta \\gamma` in two ways:

* **explicit** (forward Euler) steps :math:`\\gamma \\leftarrow \\gamma - \\delta t\\,
  M^{-1} W \\gamma`, which are stable only for :math:`\\delta t \\le \\delta t_{\\max}
  = h^2 / 2`, so they need hundreds of small steps;
* **implicit** (backward Euler) steps :math:`(M + \\delta t\\, W)\\, \\gamma' = M \\gamma`,
  stable for any step, so a handful of large steps reach the same time.

A second picture colours the curves by their signed pointwise curvature
:math:`\\kappa_i = \\alpha_i / \\bar\\ell_i` (diverging map centred at zero): the
noise shows up as curvature spikes of both signs, which the flow removes
first. A third smooths a noisy open helix (Fig. 4.3) with its end points
held fixed.

Run: ``python examples/plot_curves_smoothing.py --out gallery-output``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ddgkit as ddg  # noqa: E402


def noisy_flower(k: int = 240, noise: float = 0.03, seed: int = 0) -> np.ndarray:
    """Closed plane curve ``r = 1 + 0.3 cos 5t`` with Gaussian noise on every point."""
    t = 2 * np.pi * np.arange(k) / k
    r = 1.0 + 0.3 * np.cos(5 * t)
    P = np.c_[r * np.cos(t), r * np.sin(t)]
    return P + noise * np.random.default_rng(seed).standard_normal(P.shape)


def flow_figure(P: np.ndarray, path: Path) -> Path:
    """Explicit vs implicit flow: the same times reached with very different steps."""
    explicit = ddg.CurveSmoother(P, closed=True, method="implicit", dt=1.0)  # dt_max only
    dt_max = explicit.dt_max
    dt_small = 0.5 * dt_max  # at dt_max itself the zigzag mode neither grows nor decays
    explicit = ddg.CurveSmoother(P, closed=True, method="explicit", dt=dt_small)
    dt_big = 20 * dt_max
    implicit = ddg.CurveSmoother(P, closed=True, method="implicit", dt=dt_big)

    times = [0.0, 40 * dt_max, 200 * dt_max, 800 * dt_max]
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, len(times)))
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.2), constrained_layout=True)
    for ax, smoother, dt, name in (
        (axes[0], explicit, dt_small, "explicit (forward Euler)"),
        (axes[1], implicit, dt_big, "implicit (backward Euler)"),
    ):
        X = P.copy()
        done = 0
        for time, c in zip(times, colours, strict=True):
            steps = int(round(time / dt)) - done
            if steps > 0:
                X = smoother.step(X, steps)
                done += steps
            Xc = np.vstack([X, X[:1]])
            ax.plot(Xc[:, 0], Xc[:, 1], color=c, lw=1.6 if done else 1.0,
                    label=f"t = {time:.2g}  ({done} steps)")
        ax.set_aspect("equal")
        ax.set_title(f"{name}, dt = {dt:.2g}")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.legend(loc="lower left", fontsize=8, framealpha=0.9)
    fig.suptitle(
        f"Laplacian flow of a noisy curve: explicit steps need dt <= dt_max = h^2/2 = {dt_max:.2g} "
        "(here dt_max/2);\nimplicit steps can be any size (here 20 dt_max, 40x fewer steps)",
        fontsize=10,
    )
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def curvature_figure(P: np.ndarray, path: Path) -> Path:
    """The noisy and smoothed curves coloured by signed curvature."""
    dt_max = ddg.CurveSmoother(P, closed=True, dt=1.0).dt_max
    curves = {
        "noisy input": P,
        "explicit: 160 steps of dt_max/2 (t = 80 dt_max)": ddg.smooth_curve(
            P, closed=True, method="explicit", dt=0.5 * dt_max, steps=160),
        "implicit: 4 steps of 20 dt_max (t = 80 dt_max)": ddg.smooth_curve(
            P, closed=True, method="implicit", dt=20 * dt_max, steps=4),
    }
    kappas = {name: ddg.curve_curvature(X, closed=True) for name, X in curves.items()}
    # one scale for both smoothed curves, so their colours compare directly
    smooth_max = max(float(np.abs(k).max()) for k in list(kappas.values())[1:])
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), constrained_layout=True)
    for i, (ax, (name, X)) in enumerate(zip(axes, curves.items(), strict=True)):
        limits = "robust" if i == 0 else (-smooth_max, smooth_max)
        ddg.plot_curve(X, kappas[name], closed=True, ax=ax, limits=limits, diverging=True,
                       label="curvature kappa (1/length)", title=name, linewidth=2.0)
        ax.title.set_fontsize(10)
    fig.suptitle("Signed pointwise curvature, diverging map centred at 0 (noisy input: robust "
                 "limits, spikes clipped; smoothed curves share one scale)", fontsize=10)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def helix_figure(path: Path, seed: int = 1) -> Path:
    """A noisy open helix smoothed with fixed ends (space curve)."""
    H = ddg.helix(160, radius=1.0, pitch=0.25, turns=3.0)
    noisy = H + 0.02 * np.random.default_rng(seed).standard_normal(H.shape)
    dt_max = ddg.CurveSmoother(noisy, dt=1.0).dt_max
    smooth = ddg.smooth_curve(noisy, method="implicit", dt=20 * dt_max, steps=3)
    fig = plt.figure(figsize=(11, 5), constrained_layout=True)
    panels = (("noisy helix", noisy), ("implicit, 3 steps of 20 dt_max", smooth))
    for i, (name, X) in enumerate(panels):
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        ddg.plot_curve(X, ax=ax, limits=(0.0, 2.0), label="curvature kappa (1/length)",
                       title=name, linewidth=2.0)
        ax.view_init(elev=18, azim=-60)
        ax.locator_params(nbins=5)
    fig.suptitle("Space curve, coloured by curvature magnitude (helix before noise: kappa = "
                 "r / (r^2 + c^2) = 0.94;\nthe flow also shrinks the radius, so the smoothed "
                 "helix bends a little more; the fixed ends straighten)", fontsize=10)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def main(out: str | Path = "gallery-output") -> list[Path]:
    """Write the figures into ``out`` and return their paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    P = noisy_flower()
    return [
        flow_figure(P, out / "curves_smoothing_flow.png"),
        curvature_figure(P, out / "curves_smoothing_curvature.png"),
        helix_figure(out / "curves_smoothing_helix.png"),
    ]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])  # "" under sphinx-gallery
    parser.add_argument("--out", default="gallery-output", help="output folder")
    for p in main(parser.parse_args().out):
        print(p)
