"""The ddgkit report: every computed quantity of one mesh, as pictures and tables.

:func:`make_report` is the main job of the command line (``ddgkit report``).
On a mesh (the built-in spot by default) it computes

* the topology summary and the Gauss-Bonnet check (:func:`ddgkit.mesh_summary`);
* Gaussian, mean and principal curvatures (pointwise);
* the first Laplace-Beltrami eigenfunctions;
* heat diffusion from one vertex at several times (backward Euler);
* geodesic distance from that vertex (heat method, fast marching, Dijkstra);

and writes into one folder: a PNG per field (several views, colour bar with
units), ``viewer.html`` (the interactive WebGL page with every field
switchable) and ``report.html``, which puts the tables and pictures together.
Progress goes to a callback (stderr in the CLI).
"""

from __future__ import annotations

import html
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ._mesh import Mesh
from ._typing import ArrayLike, FloatArray
from ._validate import as_count, as_indices
from .errors import DDGError

__all__ = ["make_report", "ReportResult"]


class ReportResult(dict):  # type: ignore[type-arg]
    """What :func:`make_report` wrote and measured (a dict with attribute access)."""

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def _fmt(x: Any) -> str:
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        return f"{x:.6g}"
    return str(x)


def make_report(
    V: ArrayLike,
    F: ArrayLike,
    out_dir: str | Path,
    *,
    name: str = "mesh",
    source: int = 0,
    n_eigen: int = 6,
    width: int = 900,
    height: int = 360,
    progress: Callable[[str], None] | None = None,
) -> ReportResult:
    """Compute everything ddgkit knows about a mesh and write the report folder.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    out_dir : str or path
        Folder to write (created if needed): ``report.html``, ``viewer.html``,
        ``*.png`` and ``summary.json``.
    name : str
        Mesh name shown in the titles.
    source : int
        Vertex from which heat diffuses and distances are measured.
    n_eigen : int
        Number of non-constant eigenfunctions to show.
    width, height : int
        Size of each PNG.
    progress : callable, optional
        Called with a line of text before each long step.

    Returns
    -------
    ReportResult
        ``out_dir``, ``files`` (written paths), ``summary`` (dict),
        ``timings`` (seconds per step) and ``fields`` (names shown).

    Raises
    ------
    MeshError
        If the mesh is malformed.
    ParameterError
        If ``source`` is not a vertex or ``n_eigen`` is too large.

    Examples
    --------
    >>> import tempfile
    >>> import ddgkit as ddg
    >>> r = make_report(*ddg.icosphere(subdivisions=2), tempfile.mkdtemp(),
    ...                 n_eigen=2, width=240, height=120)
    >>> sorted(p.name for p in r.files)[:3]
    ['distance_dijkstra.png', 'distance_fmm.png', 'distance_heat.png']
    """
    from .geodesics import HeatMethodDistanceSolver, dijkstra_distance, fast_marching_distance
    from .heat import HeatSolver, delta_function
    from .render import render_mesh_png, write_viewer
    from .spectral import laplacian_eigenpairs
    from .summary import mesh_summary

    # one validated view: every function below gets its arrays (validated in O(1))
    # or reads its cached quantities
    m = Mesh(V, F)
    Vv, Ff, n = m.V, m.F, m.n_vertices
    src = int(as_indices(source, n, name="source")[0])
    used = np.zeros(n, dtype=bool)
    used[Ff.ravel()] = True
    if not used[src]:
        raise DDGError(
            f"`source` vertex {src} is not used by any face", vertex=src, parameter="source"
        )
    k = as_count(n_eigen, "n_eigen", minimum=1)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda s: None)
    timings: dict[str, float] = {}
    fields: dict[str, FloatArray] = {}
    labels: dict[str, str] = {}
    notes: dict[str, str] = {}

    def step(label: str) -> Callable[[], None]:
        say(label)
        t0 = time.perf_counter()

        def done() -> None:
            timings[label] = time.perf_counter() - t0

        return done

    done = step("topology and Gauss-Bonnet")
    summary = mesh_summary(m)
    done()

    done = step("curvatures")
    fields["gaussian_curvature"] = m.gaussian_curvature
    labels["gaussian_curvature"] = "K (1/length^2)"
    fields["mean_curvature"] = m.mean_curvature
    labels["mean_curvature"] = "H (1/length)"
    pc = m.principal_curvatures
    fields["k1"], fields["k2"] = pc.k1, pc.k2
    labels["k1"], labels["k2"] = "k1 (1/length)", "k2 (1/length)"
    done()

    done = step(f"{k} Laplace-Beltrami eigenfunctions")
    kk = min(k + 1, int(used.sum()) - 1)
    eig = laplacian_eigenpairs(Vv, Ff, k=kk)
    for j in range(1, kk):
        fields[f"eigenfunction_{j}"] = np.asarray(eig.vectors[:, j])
        labels[f"eigenfunction_{j}"] = f"phi_{j} (lambda = {eig.values[j]:.4g})"
    done()

    h = float(m.face_edge_lengths.mean())
    done = step("heat diffusion")
    dt = h * h
    heat = HeatSolver(m, dt=dt)  # on the view's cached cotan W and mass
    series = heat.run(delta_function(Vv, Ff, [src]), steps=100)
    for s in (1, 10, 100):
        fields[f"heat_t{s}"] = series[s]
        labels[f"heat_t{s}"] = f"u at t = {s} h^2"
    notes["heat"] = f"backward Euler, dt = h^2 = {dt:.3g}, unit heat at vertex {src}"
    done()

    done = step("geodesic distance (heat method, fast marching, Dijkstra)")
    d_heat = HeatMethodDistanceSolver(m).distance([src])
    d_fmm = fast_marching_distance(Vv, Ff, [src])
    d_dij = dijkstra_distance(Vv, Ff, [src])
    for key, d in (
        ("distance_heat", d_heat),
        ("distance_fmm", d_fmm),
        ("distance_dijkstra", d_dij),
    ):
        fields[key] = np.where(np.isfinite(d), d, 0.0)
        labels[key] = "distance (length)"
    done()

    done = step("pictures")
    files: list[Path] = []
    signed = {"gaussian_curvature", "mean_curvature", "k1", "k2"}
    signed |= {f for f in fields if f.startswith("eigenfunction_")}
    for key, u in fields.items():
        vals = np.where(used, u, 0.0)
        opts: dict[str, Any] = dict(
            views=("front", "side", "iso"),
            width=width,
            height=height,
            label=labels[key],
            limits="robust",
        )
        if key in signed:
            opts.update(diverging=True, cmap="coolwarm")
        if key.startswith(("distance", "eigenfunction")):
            opts["isolines"] = 12
        if key.startswith(("distance", "heat")):  # from zero at the source up to the maximum
            top = float(np.max(vals))
            opts["limits"] = (0.0, top if top > 0 else 1.0)
        if key.startswith("heat"):
            opts["cmap"] = "magma"
            opts["isolines"] = [top * f for f in (0.01, 0.1, 0.5)] if top > 0 else None
        files.append(render_mesh_png(out / f"{key}.png", Vv, Ff, vals, **opts))
    files.append(
        write_viewer(
            out / "viewer.html",
            Vv,
            Ff,
            {k_: np.where(used, v, 0.0) for k_, v in fields.items()},
            title=f"ddgkit: {name}",
            default_field="mean_curvature",
            labels=labels,
        )
    )
    done()

    # accuracy of the distances against each other, for the table
    finite = np.isfinite(d_fmm) & np.isfinite(d_heat) & used & (d_fmm > 3 * h)
    dist_stats = {
        "heat vs fmm (mean rel. diff.)": float(
            np.mean(np.abs(d_heat[finite] - d_fmm[finite]) / d_fmm[finite])
        )
        if finite.any()
        else None,
        "dijkstra vs fmm (mean rel. diff.)": float(
            np.mean(np.abs(d_dij[finite] - d_fmm[finite]) / d_fmm[finite])
        )
        if finite.any()
        else None,
        "max distance (fmm)": float(np.max(d_fmm[np.isfinite(d_fmm)])),
    }
    (out / "summary.json").write_text(
        json.dumps(
            {
                "name": name,
                "summary": summary,
                "timings": timings,
                "distances": dist_stats,
                "eigenvalues": [float(x) for x in eig.values],
            },
            indent=2,
        )
    )
    files.append(out / "summary.json")
    files.append(
        _write_html(
            out,
            name,
            summary,
            timings,
            fields,
            labels,
            notes,
            dist_stats,
            [float(x) for x in eig.values],
        )
    )
    return ReportResult(
        out_dir=out, files=files, summary=summary, timings=timings, fields=list(fields)
    )


def _write_html(
    out: Path,
    name: str,
    s: dict[str, Any],
    timings: dict[str, float],
    fields: dict[str, FloatArray],
    labels: dict[str, str],
    notes: dict[str, str],
    dist: dict[str, Any],
    eigenvalues: list[float],
) -> Path:
    e = html.escape
    topo = [
        ("vertices", s["n_vertices"]),
        ("edges", s["n_edges"]),
        ("faces", s["n_faces"]),
        ("components", s["components"]),
        ("boundary loops", s["boundary_loops"]),
        ("Euler characteristic", s["euler_characteristic"]),
        ("genus", s["genus"]),
        ("manifold", s["manifold"]),
        ("orientable", s["orientable"]),
        ("consistently oriented", s["oriented"]),
        ("immersed", s["immersed"]),
        ("area", s["area"]),
    ]
    gb = [
        ("sum of angle defects", s["total_gaussian_curvature"]),
        ("sum of boundary geodesic curvature", s["total_geodesic_curvature"]),
        ("2 pi chi", 2 * np.pi * s["euler_characteristic"]),
        ("error", f"{s['gauss_bonnet_error']:.3e}"),
    ]

    def table(rows: list[tuple[str, Any]]) -> str:
        return (
            "<table>"
            + "".join(f"<tr><th>{e(str(a))}</th><td>{e(_fmt(b))}</td></tr>" for a, b in rows)
            + "</table>"
        )

    stats = []
    for key, u in fields.items():
        if key.startswith(("heat", "distance")) and key not in ("distance_heat",):
            continue
        stats.append((key, float(np.min(u)), float(np.percentile(u, 50)), float(np.max(u))))
    stat_html = (
        "<table><tr><th>field</th><th>min</th><th>median</th><th>max</th></tr>"
        + "".join(
            f"<tr><td>{e(k)}</td><td>{a:.4g}</td><td>{b:.4g}</td><td>{c:.4g}</td></tr>"
            for k, a, b, c in stats
        )
        + "</table>"
    )
    figs = "".join(
        f'<figure><img src="{e(k)}.png" alt="{e(k)}"><figcaption>{e(k)}: {e(labels[k])}'
        f"</figcaption></figure>"
        for k in fields
    )
    time_rows = [(k, f"{v:.2f} s") for k, v in timings.items()]
    body = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>ddgkit report: {e(name)}</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1000px; color: #222; }}
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em; }}
th, td {{ border: 1px solid #ccc; padding: 3px 10px; text-align: left; }}
th {{ background: #f3f3f3; font-weight: 600; }}
figure {{ margin: 1em 0; }} img {{ max-width: 100%; border: 1px solid #ddd; }}
figcaption {{ font-size: 0.9em; color: #555; }}
.grid {{ display: grid; grid-template-columns: 1fr 1fr; gap: 2em; }}
</style></head><body>
<h1>ddgkit report: {e(name)}</h1>
<p><a href="viewer.html">Open the interactive viewer</a> (every field below, switchable,
with orbit, zoom and isolines; works offline).</p>
<div class="grid"><div><h2>Topology</h2>{table(topo)}</div>
<div><h2>Gauss-Bonnet</h2>{table(gb)}
<h2>Geodesic distance</h2>{table(list(dist.items()))}
<p>{e(notes.get("heat", ""))}</p></div></div>
<h2>Field statistics</h2>{stat_html}
<h2>Laplace-Beltrami eigenvalues</h2><p>{e(", ".join(f"{x:.5g}" for x in eigenvalues))}</p>
<h2>Pictures</h2>{figs}
<h2>Timings</h2>{table(time_rows)}
<p>Conventions: W is positive semi-definite, L = A<sup>-1</sup> W,
A<sup>-1</sup> W V = 2 H N with outward N; curvatures are pointwise (mixed Voronoi areas).</p>
</body></html>
"""
    path = out / "report.html"
    path.write_text(body, encoding="utf-8")
    return path
