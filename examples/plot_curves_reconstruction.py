"""Rebuilding a curve from its curvature (the fundamental theorem)
===============================================================

Thesis Sec. 2.5, Theorems 2.5.1 and 2.5.2, Algorithms 1 and 2, Figs. 2.6 and
2.7: a discrete plane curve is determined, up to a rigid motion, by its edge
lengths :math:`\\ell_i` and signed turning angles :math:`\\alpha_i = (\\kappa\\,
ds)_i`; a space curve by its edge lengths, turning angles and torsion angles
:math:`\\varphi_i = (\\tau\\, ds)_i`.

Each example measures these quantities on a curve, forgets the points, and
integrates them back with :func:`ddgkit.reconstruct_plane_curve` or
:func:`ddgkit.reconstruct_space_curve` ("rotate the tangent by the
curvature, twist the normal by the torsion"). Starting the reconstruction at
the original's first point and frame, it lies on top of the original (the
titles give the largest point distance). The thesis's synthetic data
(:math:`\\kappa_i = i/n`, :math:`\\tau_i = (n - i)/n`) and a clothoid
(:math:`\\kappa(s) = s`) show curves that exist only through their
curvature.

Run: ``python examples/plot_curves_reconstruction.py --out gallery-output``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ddgkit as ddg  # noqa: E402


def flower(k: int = 200) -> np.ndarray:
    """Closed plane curve ``r = 1 + 0.35 cos 3t``, counter-clockwise."""
    t = 2 * np.pi * np.arange(k) / k
    r = 1.0 + 0.35 * np.cos(3 * t)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def plane_figure(path: Path) -> Path:
    """Plane curves: a closed flower and an open clothoid rebuilt from (l, alpha)."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 5), constrained_layout=True)

    # 1. a closed curve: measure, forget, rebuild from the same start point and direction
    P = flower()
    lengths = ddg.curve_edge_lengths(P, closed=True)
    alpha = ddg.turning_angles(P, closed=True)
    Q = ddg.reconstruct_plane_curve(lengths, alpha, closed=True, start=P[0],
                                    direction=P[1] - P[0])
    err = float(np.linalg.norm(Q - P, axis=1).max())
    ax = axes[0]
    Pc, Qc = np.vstack([P, P[:1]]), np.vstack([Q, Q[:1]])
    ax.plot(Pc[:, 0], Pc[:, 1], color="0.75", lw=6, label="original")
    ax.plot(Qc[:, 0], Qc[:, 1], color="C3", lw=1.5, ls="--", label="rebuilt from (l, alpha)")
    ax.set_aspect("equal")
    ax.set_title(f"closed curve, {len(P)} points: max distance {err:.1e}", fontsize=10)
    ax.legend(loc="lower left", fontsize=8)

    # 2. the same data from another start and direction: a rigid motion of the original
    Q2 = ddg.reconstruct_plane_curve(lengths, alpha, closed=True, start=(0.4, -0.3),
                                     direction=(0.3, 1.0))
    ddg.plot_curve(Q2, closed=True, ax=axes[1], diverging=True,
                   label="curvature kappa (1/length)", linewidth=2.5,
                   title="same (l, alpha), other start and direction:\na rotated copy, "
                   "coloured by curvature")
    axes[1].plot(Pc[:, 0], Pc[:, 1], color="0.7", lw=1, ls=":")
    axes[1].title.set_fontsize(10)

    # 3. a clothoid: curvature growing linearly with arc length, kappa(s) = s
    n, ds = 400, 0.02
    s = ds * np.arange(n + 1)
    kappa = s - s.mean()  # from -4 to 4: the curve spirals in at both ends
    C = ddg.reconstruct_plane_curve(np.full(n, ds), kappa, kind="turning_angle_dual")
    ddg.plot_curve(C, kappa, ax=axes[2], diverging=True, label="prescribed kappa (1/length)",
                   linewidth=2.5, title="synthetic: clothoid, kappa(s) = s - L/2\n"
                   "(Euler spiral, built from curvature alone)")
    axes[2].title.set_fontsize(10)
    fig.suptitle("Fundamental theorem of plane curves: edge lengths + signed turning angles "
                 "determine the curve up to rigid motion", fontsize=11)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _space_panel(ax, P: np.ndarray, closed: bool, name: str) -> None:
    lengths = ddg.curve_edge_lengths(P, closed=closed)
    alpha = ddg.turning_angles(P, closed=closed)
    phi = ddg.torsion_angles(P, closed=closed)
    T, N, B = ddg.frenet_frame(P, closed=closed)
    Q = ddg.reconstruct_space_curve(lengths, alpha, phi, closed=closed, start=P[0],
                                    frame=np.stack([T[0], N[0], B[0]]))
    err = float(np.linalg.norm(Q - P, axis=1).max())
    Pc = np.vstack([P, P[:1]]) if closed else P
    Qc = np.vstack([Q, Q[:1]]) if closed else Q
    ax.plot(*Pc.T, color="0.7", lw=6, label="original")
    ax.plot(*Qc.T, color="C3", lw=1.5, ls="--", label="rebuilt from (l, alpha, phi)")
    _cube(ax, P)
    ax.view_init(elev=35, azim=-55)
    ax.set_title(f"{name}: max distance {err:.1e}", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)


def _cube(ax, P: np.ndarray, floor: float = 0.0) -> None:
    """Equal scale on all three axes, box shaped like the data (sides at least ``floor`` x max)."""
    lo, hi = P.min(0), P.max(0)
    size = float((hi - lo).max())
    grow = np.maximum(floor * size - (hi - lo), 0.0) / 2 + 0.05 * size
    lo, hi = lo - grow, hi + grow
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(hi - lo))
    ax.locator_params(nbins=5)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


def space_figure(path: Path) -> Path:
    """Space curves: helix and trefoil rebuilt, and the thesis's synthetic data."""
    fig = plt.figure(figsize=(16, 5.6))
    fig.subplots_adjust(left=0.0, right=0.97, bottom=0.02, top=0.86, wspace=0.05)
    _space_panel(fig.add_subplot(1, 3, 1, projection="3d"),
                 ddg.helix(120, radius=1.0, pitch=0.3, turns=2.5), False, "helix")
    _space_panel(fig.add_subplot(1, 3, 2, projection="3d"), ddg.trefoil(240), True,
                 "trefoil knot")
    # thesis Algorithm 2 data: kappa_i = i/n (turning angles), tau_i = (n - i)/n
    n = 60
    alpha = np.arange(n + 1) / n
    phi = (n - np.arange(n)) / n
    S = ddg.reconstruct_space_curve(np.full(n, 0.3), alpha, phi)
    ax = fig.add_subplot(1, 3, 3, projection="3d")
    ddg.plot_curve(S, alpha, ax=ax, label="turning angle alpha_i (rad)", linewidth=2.5,
                   title="synthetic (thesis Alg. 2): alpha_i = i/n,\n"
                   "phi_i = (n - i)/n, l_i = 0.3, n = 60")
    _cube(ax, S, floor=0.4)
    ax.view_init(elev=25, azim=-70)
    ax.title.set_fontsize(10)
    fig.suptitle("Fundamental theorem of space curves: edge lengths + turning angles + "
                 "torsion angles determine the curve up to rigid motion", fontsize=11)
    fig.savefig(path, dpi=100, bbox_inches="tight", pad_inches=0.2)
    plt.close(fig)
    return path


def main(out: str | Path = "gallery-output") -> list[Path]:
    """Write the figures into ``out`` and return their paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return [
        plane_figure(out / "curves_reconstruction_plane.png"),
        space_figure(out / "curves_reconstruction_space.png"),
    ]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])  # "" under sphinx-gallery
    parser.add_argument("--out", default="gallery-output", help="output folder")
    for p in main(parser.parse_args().out):
        print(p)
