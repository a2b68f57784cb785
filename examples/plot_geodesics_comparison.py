"""Geodesic distance on spot: Dijkstra vs fast marching vs the heat method
=======================================================================

Thesis Sec. 4.3, Figs. 4.11 to 4.14 and Algorithm 7: three ways to compute
the distance from one vertex (spot's nose) over the surface.

* :func:`ddgkit.dijkstra_distance`: shortest paths along mesh *edges*; the
  zig-zag of edge paths always overestimates the distance, so the error
  grows with the distance and the isolines are polygonal;
* :func:`ddgkit.fast_marching_distance`: solves the eikonal equation
  :math:`|\\nabla d| = 1` by unfolding triangles, so fronts cut across faces;
  used here as the reference;
* :func:`ddgkit.heat_method_distance`: diffuses heat for a short time
  :math:`t = h^2`, normalises its gradient :math:`X = -\\nabla u / |\\nabla u|`
  and solves :math:`\\Delta \\phi = \\nabla \\cdot X`; two sparse solves,
  smooth isolines, a small smoothing bias near the source.

The second row shows each method's difference against fast marching
(diverging maps centred at zero, in model units *len*) and a geodesic path
(:func:`ddgkit.geodesics.paths.geodesic_path`) traced from a vertex on the
rump down the gradient of the distance back to the nose. The renderer
draws no polylines, so the path is projected with the view's rotation
(:func:`ddgkit.view_rotation`) and drawn with matplotlib; a depth image
rendered by :func:`ddgkit.render_mesh` (camera depth as a grey-scale field)
hides the parts behind the surface.

Run: ``python examples/plot_geodesics_comparison.py --out gallery-output``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.cm import ScalarMappable  # noqa: E402
from matplotlib.colors import ListedColormap, Normalize  # noqa: E402

import ddgkit as ddg  # noqa: E402

try:  # flat name once the package re-exports it
    geodesic_path = ddg.geodesic_path
except AttributeError:
    from ddgkit.geodesics.paths import geodesic_path

VIEW = (-60.0, 20.0)  # spot's right side, from slightly in front and above (from its front)
WIDTH, HEIGHT = 520, 460


def render(V, F, values, limits, cmap, isolines=None) -> np.ndarray:
    """RGBA picture of one field without colour bar (matplotlib adds one)."""
    return ddg.render_mesh(V, F, values, views=[VIEW], width=WIDTH, height=HEIGHT,
                           limits=limits, cmap=cmap, isolines=isolines, colorbar=False,
                           background="transparent")


def projector(V: np.ndarray, F: np.ndarray):
    """Map 3-D points to (column, row, visible) in the pictures of :func:`render`.

    Screen coordinates come from the view's rotation; the pixel scale and
    offset are read off the rendered silhouette (orthographic projection, so
    the map is affine). Visibility compares each point's camera depth with a
    depth image: the mesh rendered with its own depth as a grey-scale field.
    """
    R = ddg.view_rotation(VIEW) @ ddg.view_rotation(ddg.front_view(V, F))  # as the renderer
    C = V @ R.T
    lo, hi = C.min(axis=0), C.max(axis=0)
    depth = ddg.render_mesh(V, F, C[:, 2], views=[VIEW], width=WIDTH, height=HEIGHT,
                            limits=(lo[2], hi[2]), cmap="gray", shading=False,
                            colorbar=False, background="transparent", supersample=1)
    alpha = depth[..., 3] > 0
    rows, cols = np.nonzero(alpha)
    sx = (cols.max() + 1 - cols.min()) / (hi[0] - lo[0])
    sy = (rows.max() + 1 - rows.min()) / (hi[1] - lo[1])
    zbuf = lo[2] + depth[..., 0] / 255.0 * (hi[2] - lo[2])
    tol = 0.02 * float(hi[2] - lo[2])

    def project(P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        Q = P @ R.T
        x = cols.min() + (Q[:, 0] - lo[0]) * sx
        y = rows.min() + (hi[1] - Q[:, 1]) * sy
        r = np.clip(y.astype(int), 0, HEIGHT - 1)
        c = np.clip(x.astype(int), 0, WIDTH - 1)
        visible = ~alpha[r, c] | (Q[:, 2] >= zbuf[r, c] - tol)
        return x, y, visible

    return project


def _mpl_cmap(name: str) -> ListedColormap:
    return ListedColormap(ddg.colormap_table(name, 256), name=f"ddgkit-{name}")


def _panel(fig, ax, image, limits, cmap, title, label) -> None:
    ax.imshow(image)
    ax.set_title(title, fontsize=10)
    ax.set_axis_off()
    bar = ScalarMappable(norm=Normalize(*limits), cmap=_mpl_cmap(cmap))
    fig.colorbar(bar, ax=ax, shrink=0.8, label=label)


def _draw_path(ax, project, P: np.ndarray, color: str, label: str) -> None:
    x, y, vis = project(P)
    hidden = np.where(vis, np.nan, y)
    shown = np.where(vis, y, np.nan)
    ax.plot(x, shown, color=color, lw=2.5, label=label, solid_capstyle="round")
    ax.plot(x, hidden, color=color, lw=1.0, ls=":")


def main(out: str | Path = "gallery-output") -> list[Path]:
    """Write the figure into ``out`` and return its path."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    V, F = ddg.load_spot()
    head = np.flatnonzero(V[:, 1] > 0.3)
    source = int(head[np.argmin(V[head, 2])])  # the tip of the nose (spot looks along -z)
    target = int(np.argmax(V[:, 0] + V[:, 2]))  # right side of the rump

    d_fmm = ddg.fast_marching_distance(V, F, source)
    dists = {
        "Dijkstra (edge paths)": ddg.dijkstra_distance(V, F, source),
        "fast marching (reference)": d_fmm,
        "heat method (t = h^2)": ddg.heat_method_distance(V, F, source),
    }
    top = float(d_fmm.max())
    levels = np.arange(0.1, top, 0.1)
    project = projector(V, F)

    fig, axes = plt.subplots(2, 3, figsize=(16, 10), constrained_layout=True)
    for ax, (name, d) in zip(axes[0], dists.items(), strict=True):
        _panel(fig, ax, render(V, F, d, (0.0, top), "heat", levels), (0.0, top), "heat",
               f"{name}\nisolines every 0.1 len", "distance from the nose (len)")
        ax.plot(*project(V[[source]])[:2], "o", color="white", mec="black", ms=6)

    compared = ("Dijkstra (edge paths)", "heat method (t = h^2)")
    for ax, name in zip(axes[1, :2], compared, strict=True):
        diff = dists[name] - d_fmm
        h = float(np.abs(diff).max())
        rel = float(np.abs(diff).max() / top)
        _panel(fig, ax, render(V, F, diff, (-h, h), "coolwarm"), (-h, h), "coolwarm",
               f"{name} minus fast marching\nmax |difference| {h:.3f} len "
               f"({rel:.1%} of the largest distance)", "difference (len)")

    ax = axes[1, 2]
    _panel(fig, ax, render(V, F, d_fmm, (0.0, top), "heat", levels), (0.0, top), "heat",
           "geodesic paths from the rump to the nose\n(down the gradient of each distance)",
           "fast-marching distance (len)")
    for name, color in (("fast marching (reference)", "tab:blue"),
                        ("heat method (t = h^2)", "black"),
                        ("Dijkstra (edge paths)", "tab:cyan")):
        P = geodesic_path(V, F, dists[name], target)
        length = float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())
        _draw_path(ax, project, P, color, f"{name.split(' (')[0]}: length {length:.3f} len")
    ax.plot(*project(V[[source, target]])[:2], "o", color="black", ms=5)
    ax.legend(loc="upper left", fontsize=8, facecolor="0.9", title="dotted: behind the surface",
              title_fontsize=8)
    fig.suptitle(f"Geodesic distance on spot from vertex {source} (nose): d_FMM({target}) = "
                 f"{d_fmm[target]:.3f} len", fontsize=12)
    path = out / "geodesics_comparison.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return [path]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])  # "" under sphinx-gallery
    parser.add_argument("--out", default="gallery-output", help="output folder")
    for p in main(parser.parse_args().out):
        print(p)
