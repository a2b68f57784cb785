"""The ddgkit report: every computed quantity of one mesh, as pictures and tables.

:func:`make_report` is the main job of the command line (``ddgkit report``).
On a mesh (the built-in spot by default) it computes

* the topology summary and the Gauss-Bonnet check (:func:`ddgkit.mesh_summary`);
* Gaussian, mean and principal curvatures (pointwise), from the discrete
  operators and from osculating jets (:func:`ddgkit.jet_curvatures`), side by side;
* the first Laplace-Beltrami eigenfunctions;
* heat diffusion from one vertex at several times (backward Euler);
* geodesic distance from that vertex (exact, heat method, fast marching, Dijkstra),
  with ``+inf`` (drawn grey, "unreachable") on pieces the source cannot reach;
* implicit Laplacian smoothing (before / after);

and writes into one folder: a PNG per field (front, side and iso views of
the mesh's own front, colour bar with quantity, units, range and clipping,
the source vertex marked), ``viewer.html`` (the interactive WebGL page with
every field switchable, in the same colours: each field's
:class:`~ddgkit.render.ColorScale` is computed once and used for both) and
``report.html``, which puts a header (ddgkit version, date, input file,
counts, timings), a sentence per section on what is computed and with which
parameters, the tables and the captioned pictures together, each picture
linked to its field in the viewer. Progress goes to a callback (stderr in
the CLI).
"""

from __future__ import annotations

import datetime
import html
import importlib.metadata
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
from .render.colormaps import ColorScale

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


#: largest mesh whose report computes the exact distance (about 1 s at 100k faces, 2 s
#: at 500k on the benchmark machine; the window count grows faster than the faces)
EXACT_MAX_FACES = 300_000


def _errors_against_exact(exact: FloatArray | None, methods: dict[str, FloatArray],
                          used: np.ndarray, near: float) -> dict[str, float | None]:
    """Mean relative error of each distance against the exact one (vertices beyond ``near``)."""
    if exact is None:
        return {}
    keep = np.isfinite(exact) & used & (exact > near)
    out: dict[str, float | None] = {}
    for name, d in methods.items():
        k = keep & np.isfinite(d)
        out[f"{name} vs exact (mean rel. error)"] = (
            float(np.mean(np.abs(d[k] - exact[k]) / exact[k])) if k.any() else None)
    return out


def make_report(
    V: ArrayLike,
    F: ArrayLike,
    out_dir: str | Path,
    *,
    name: str = "mesh",
    source: int = 0,
    n_eigen: int = 6,
    width: int = 900,
    height: int = 420,
    progress: Callable[[str], None] | None = None,
    input_path: str | None = None,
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
    input_path : str, optional
        The file the mesh came from, for the header (default: ``name``).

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
    ['displacement.png', 'distance_dijkstra.png', 'distance_exact.png']
    >>> "displacement.png" in {p.name for p in r.files}
    True
    """
    from .geodesics import (
        HeatMethodDistanceSolver,
        dijkstra_distance,
        exact_geodesic_distance,
        fast_marching_distance,
    )
    from .geometry.areas import total_area
    from .heat import HeatSolver, delta_function
    from .render import (
        color_scale,
        front_view,
        noise_floor,
        render_mesh,
        render_mesh_png,
        save_png,
        tile_images,
        write_viewer,
    )
    from .smoothing.implicit import implicit_smoothing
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
    labels["gaussian_curvature"] = "Gaussian curvature K (1/length^2)"
    fields["mean_curvature"] = m.mean_curvature
    labels["mean_curvature"] = "mean curvature H (1/length)"
    pc = m.principal_curvatures
    fields["k1"], fields["k2"] = pc.k1, pc.k2
    labels["k1"] = "larger principal curvature k1 (1/length)"
    labels["k2"] = "smaller principal curvature k2 (1/length)"
    done()

    done = step("curvatures from osculating jets")
    from .curvature.jets import jet_curvatures

    jc = jet_curvatures(Vv, Ff)
    for key, vals, what in (("jet_gaussian_curvature", jc.gaussian,
                             "Gaussian curvature K, osculating jets (1/length^2)"),
                            ("jet_mean_curvature", jc.mean,
                             "mean curvature H, osculating jets (1/length)"),
                            ("jet_k1", jc.k1, "larger principal curvature k1, jets (1/length)"),
                            ("jet_k2", jc.k2, "smaller principal curvature k2, jets (1/length)")):
        fields[key], labels[key] = vals, what
    done()

    done = step(f"{k} Laplace-Beltrami eigenfunctions")
    kk = min(k + 1, int(used.sum()) - 1)
    eig = laplacian_eigenpairs(Vv, Ff, k=kk)
    for j in range(1, kk):
        fields[f"eigenfunction_{j}"] = np.asarray(eig.vectors[:, j])
        labels[f"eigenfunction_{j}"] = (f"eigenfunction phi_{j} (1/length), lambda_{j} = "
                                        f"{eig.values[j]:.4g} (1/length^2)")
    done()

    h = float(m.face_edge_lengths.mean())
    done = step("heat diffusion")
    dt = h * h
    heat = HeatSolver(m, dt=dt)  # on the view's cached cotan W and mass
    series = heat.run(delta_function(Vv, Ff, [src]), steps=100)
    for s_ in (1, 10, 100):
        fields[f"heat_t{s_}"] = series[s_]
        labels[f"heat_t{s_}"] = f"heat u after {s_} step{'s' if s_ > 1 else ''} (1/length^2)"
    notes["heat"] = (f"Heat diffusion: backward Euler (A + dt W) u' = A u with dt = h^2 = "
                     f"{dt:.3g} (h = {h:.3g}, the mean edge length), from unit heat at vertex "
                     f"{src} (u integrates to 1); shown after 1, 10 and 100 steps.")
    done()

    done = step("geodesic distance (exact, heat method, fast marching, Dijkstra)")
    d_heat = HeatMethodDistanceSolver(m).distance([src])
    d_fmm = fast_marching_distance(Vv, Ff, [src])
    d_dij = dijkstra_distance(Vv, Ff, [src])
    d_exact = (exact_geodesic_distance(Vv, Ff, [src]) if Ff.shape[0] <= EXACT_MAX_FACES
               else None)
    methods = [("distance_heat", d_heat, "heat method"),
               ("distance_fmm", d_fmm, "fast marching"),
               ("distance_dijkstra", d_dij, "Dijkstra on the edge graph")]
    if d_exact is not None:
        methods.insert(0, ("distance_exact", d_exact, "exact polyhedral"))
    for key, d, how in methods:
        # vertices of other pieces keep +inf: drawn grey and named "unreachable"
        fields[key] = np.where(np.isnan(d), np.inf, d)
        labels[key] = f"geodesic distance, {how} (length)"
    notes["distance"] = (f"Geodesic distance from vertex {src} (marked): the exact polyhedral "
                         "distance (window propagation, Mitchell-Mount-Papadimitriou; meshes "
                         f"up to {EXACT_MAX_FACES:,} faces) and three approximations: the "
                         "heat method (Crane et al., default t = h^2), fast marching and "
                         "Dijkstra on the edges (an upper bound). The table gives each "
                         "method's mean relative error against the exact distance. Vertices "
                         "the source cannot reach (other pieces of the mesh) are grey.")
    done()

    done = step("tangent vectors (vector heat method)")
    from .geodesics import VectorHeatSolver

    logz: np.ndarray | None = None
    tvec = np.zeros((n, 3))
    period = 1.0
    try:
        vh = VectorHeatSolver(m)
        logz = vh.log_map(src)
        tz = vh.transport(src, np.array([1.0 + 0j]))
    except DDGError as exc:  # tangent spaces need an oriented manifold (a Moebius band is not)
        notes["tangent"] = f"Tangent vectors: not computed for this mesh ({exc.message})."
    else:
        tvec = tz.real[:, None] * vh.bases.e1 + tz.imag[:, None] * vh.bases.e2
        reach = np.abs(logz)[used]
        log_r = float(reach.max()) if reach.size else 0.0
        period = log_r / 10.0 if log_r > 0 else 1.0
        notes["tangent"] = (
            f"Tangent vectors by the vector heat method (Sharp, Soliman and Crane 2019), "
            f"t = h^2 = {vh.t:.3g}, from vertex {src} (marked). First: the logarithmic map, "
            f"each vertex's geodesic polar coordinates in the source's tangent basis (radius = "
            f"geodesic distance, up to {log_r:.3g}; angle = the geodesic's initial direction; "
            f"affine strategy), drawn as a checkerboard of squares of side {period:.3g}; where "
            f"the squares break up, the geodesics from the source cross (the cut locus). "
            f"Second: the source's reference direction (unit, angle 0) parallel-transported to "
            f"every vertex along the shortest geodesics, drawn as arrows at about 150 evenly "
            f"spread vertices.")
    done()

    done = step("implicit smoothing")
    smooth_dt, smooth_steps = 1e-4 * float(np.sum(np.ptp(Vv[used], axis=0) ** 2)), 3
    Vs = implicit_smoothing(Vv, Ff, dt=smooth_dt, steps=smooth_steps)
    moved = np.linalg.norm(Vs - Vv, axis=1)
    notes["smoothing"] = (f"Implicit (backward Euler) cotan-Laplacian smoothing, "
                          f"(A + dt W) V' = A V, {smooth_steps} steps of dt = {smooth_dt:.3g} "
                          f"(1e-4 times the squared bounding-box diagonal), W and A of the "
                          f"input mesh factorised once. Right: the smoothed mesh coloured by "
                          f"how far each vertex moved.")
    done()

    done = step("pictures")
    files: list[Path] = []
    diag = float(np.linalg.norm(np.ptp(Vv[used], axis=0))) or 1.0
    powers = {"gaussian_curvature": -2, "mean_curvature": -1, "k1": -1, "k2": -1}
    powers |= {f"jet_{k}": p for k, p in powers.items()}
    signed = {"gaussian_curvature", "mean_curvature", "k1", "k2"}
    signed |= {f"jet_{k}" for k in signed}
    signed |= {f for f in fields if f.startswith("eigenfunction_")}
    scales: dict[str, ColorScale] = {}
    for key, u in fields.items():
        vals = np.where(used, u, 0.0)
        floor = noise_floor(diag, powers[key]) if key in powers else None
        lim: Any = "robust"
        if key.startswith(("distance", "heat")):  # from zero at the source up to the maximum
            fin = vals[np.isfinite(vals)]
            top = float(np.max(fin)) if fin.size else 1.0
            lim = (0.0, top if top > 0 else 1.0)
        scales[key] = color_scale(vals, lim, diverging=True if key in signed else False,
                                  zero_below=floor)
        opts: dict[str, Any] = dict(
            views=("front", "side", "iso"), width=width, height=height, label=labels[key],
            colorscale=scales[key],
        )
        if key.startswith(("distance", "eigenfunction")):
            opts["isolines"] = 12
        if key.startswith(("distance", "heat")):
            opts.update(marks=[src], mark_label=f"source vertex {src}")
        if key.startswith("heat"):
            top = scales[key].hi
            opts["isolines"] = [top * f for f in (0.01, 0.1, 0.5)]
        files.append(render_mesh_png(out / f"{key}.png", Vv, Ff, vals, **opts))
    from .render import tangent_arrows

    extra_fields: dict[str, FloatArray] = {}
    if logz is not None:
        files.append(render_mesh_png(out / "log_map.png", Vv, Ff,
                                     texture=np.where(used, logz, 0), texture_period=period,
                                     views=("front", "side", "iso"), width=width,
                                     height=height, marks=[src]))
        arrows = tangent_arrows(Vv, Ff, np.where(used[:, None], tvec, 0.0), count=150)
        files.append(render_mesh_png(out / "transport.png", Vv, Ff, lines=arrows,
                                     views=("front", "side", "iso"), width=width,
                                     height=height, marks=[src]))
        extra_fields["log_map_angle"] = np.where(used, np.angle(logz), 0.0)
        labels["log_map_angle"] = (f"log map angle from vertex {src} (radians, from the "
                                   "source's reference edge)")
        scales["log_map_angle"] = color_scale(extra_fields["log_map_angle"], (-np.pi, np.pi),
                                              diverging=False, cmap="viridis")
    front = front_view(Vv, Ff)  # the input's front for both, so that they line up
    before = render_mesh(Vv, Ff, views=("front", "iso"), width=width, height=height,
                         titles=True, front=front)
    after = render_mesh(Vs, Ff, moved, views=("front", "iso"), width=width, height=height,
                        limits=None, label="distance moved (length)", titles=True, front=front)
    files.append(save_png(out / "displacement.png", tile_images(
        [np.asarray(before), np.asarray(after)], columns=1,
        titles=["input mesh", f"after {smooth_steps} implicit smoothing steps"])))
    files.append(
        write_viewer(
            out / "viewer.html",
            Vv,
            Ff,
            {**{k_: np.where(used, v, 0.0) for k_, v in fields.items()},
             **extra_fields},
            title=f"ddgkit: {name}",
            default_field="mean_curvature",
            labels=labels,
            scales=scales,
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
        **_errors_against_exact(d_exact, {"heat": d_heat, "fmm": d_fmm, "dijkstra": d_dij},
                                used, 3 * h),
        "max distance (fmm)": float(np.max(d_fmm[np.isfinite(d_fmm)])),
        "unreachable vertices": int(np.count_nonzero(used & ~np.isfinite(d_fmm))),
    }
    smooth_stats = {
        "method": "implicit cotan Laplacian (backward Euler)",
        "dt": smooth_dt,
        "steps": smooth_steps,
        "mean vertex displacement": float(moved[used].mean()),
        "area before": float(summary["area"]),
        "area after": float(total_area(Vs, Ff)),
    }
    meta = {
        "ddgkit version": importlib.metadata.version("ddgkit"),
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "input file": input_path or name,
        "vertices": summary["n_vertices"],
        "faces": summary["n_faces"],
        "total time": f"{sum(timings.values()):.2f} s",
    }
    (out / "summary.json").write_text(
        json.dumps(
            {
                "name": name,
                "meta": meta,
                "summary": summary,
                "timings": timings,
                "distances": dist_stats,
                "smoothing": smooth_stats,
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
            meta,
            summary,
            timings,
            fields,
            labels,
            notes,
            dist_stats,
            smooth_stats,
            [float(x) for x in eig.values],
            scales,
            src,
            k,
        )
    )
    return ReportResult(
        out_dir=out, files=files, summary=summary, timings=timings, fields=list(fields)
    )


_SECTIONS = (
    ("Curvature", ("gaussian_curvature", "mean_curvature", "k1", "k2"),
     "Pointwise curvatures from the discrete operators: Gaussian curvature K as the angle "
     "defect over the mixed Voronoi area, mean curvature H from the cotan Laplacian "
     "(A^-1 W V = 2 H N, outward N, H = 1/r on a sphere) and the principal curvatures "
     "k1 >= k2 = H -+ sqrt(H^2 - K). Diverging colours centred on zero; values below "
     "1e-9 times the matching power of the bounding-box diagonal are rounding noise, drawn as "
     "zero."),
    ("Curvature from osculating jets", ("jet_",),
     "The same four curvatures from osculating jets (Cazals and Pouget): a degree-3 height "
     "function fitted by least squares over each vertex's 2-ring, in the frame of the "
     "area-weighted normal, and the Weingarten map of the fit. Unlike the estimators above "
     "they converge pointwise on irregular meshes (ddgkit verify, the *_jet rows); where the "
     "two pictures differ on a scan, trust these."),
    ("Laplace-Beltrami eigenfunctions", ("eigenfunction_",),
     "The first non-constant eigenfunctions of W phi = lambda A phi (cotan W, lumped mass A), "
     "normalised to phi^T A phi = 1, by shift-invert Lanczos."),
    ("Heat diffusion", ("heat_",), ""),
    ("Geodesic distance", ("distance_",), ""),
)


def _write_html(
    out: Path,
    name: str,
    meta: dict[str, Any],
    s: dict[str, Any],
    timings: dict[str, float],
    fields: dict[str, FloatArray],
    labels: dict[str, str],
    notes: dict[str, str],
    dist: dict[str, Any],
    smooth: dict[str, Any],
    eigenvalues: list[float],
    scales: dict[str, ColorScale],
    source: int,
    n_eigen: int,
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

    def caption(key: str) -> str:
        cs = scales[key]
        words = "; ".join(cs.notes())
        lim = (f"colour limits {cs.lo:.4g} to {cs.hi:.4g}"
               + (f" ({cs.rule})" if cs.rule != "min-max" else ""))
        return (f"<b>{e(labels[key])}</b>. Front, side and iso views; {e(lim)}; {e(words)}. "
                f'<a href="viewer.html#field={e(key)}">Open this field in the viewer</a>.')

    def figure(key: str) -> str:
        return (f'<figure id="{e(key)}"><a href="viewer.html#field={e(key)}">'
                f'<img src="{e(key)}.png" alt="{e(labels[key])}"></a>'
                f"<figcaption>{caption(key)}</figcaption></figure>")

    stats = []
    for key, u in fields.items():
        fin = u[np.isfinite(u)]
        if fin.size:
            stats.append((labels[key], float(np.min(fin)), float(np.percentile(fin, 50)),
                          float(np.max(fin))))
    stat_html = (
        "<table><tr><th>field</th><th>min</th><th>median</th><th>max</th></tr>"
        + "".join(
            f"<tr><td>{e(k)}</td><td>{a:.4g}</td><td>{b:.4g}</td><td>{c:.4g}</td></tr>"
            for k, a, b, c in stats
        )
        + "</table>"
    )
    sections = []
    for title, prefixes, text in _SECTIONS:
        keys = [k for k in fields if k.startswith(prefixes)]
        if title == "Laplace-Beltrami eigenfunctions":
            text += (f" Shown: {len(keys)} of the requested {n_eigen}; eigenvalues "
                     + ", ".join(f"{x:.5g}" for x in eigenvalues) + " (1/length^2).")
        elif title == "Heat diffusion":
            text = notes["heat"]
        elif title == "Geodesic distance":
            text = notes["distance"]
        extra = table(list(dist.items())) if title == "Geodesic distance" else ""
        sections.append(f"<h2>{e(title)}</h2><p>{e(text)}</p>{extra}"
                        + "".join(figure(k) for k in keys))
    pictures = (
        '<figure id="log_map"><img src="log_map.png" alt="log map as a checkerboard">'
        "<figcaption><b>Logarithmic map</b> (checkerboard in its coordinates), front, side "
        'and iso views. <a href="viewer.html#field=log_map_angle">Its angle in the viewer</a>.'
        '</figcaption></figure><figure id="transport"><img src="transport.png" '
        'alt="transported tangent vectors"><figcaption><b>Parallel transport</b> of the '
        "source's reference direction (arrows), front, side and iso views.</figcaption>"
        "</figure>") if "log_map_angle" in scales else ""
    sections.append(f"<h2>Tangent vectors</h2><p>{e(notes['tangent'])}</p>{pictures}")
    sections.append(
        f"<h2>Smoothing</h2><p>{e(notes['smoothing'])}</p>{table(list(smooth.items()))}"
        '<figure><img src="displacement.png" alt="mesh before and after smoothing">'
        "<figcaption><b>Before (top) and after (bottom) implicit smoothing</b>, front and iso "
        "views; the smoothed mesh is coloured by the distance each vertex moved."
        "</figcaption></figure>")
    time_rows = [(k, f"{v:.2f} s") for k, v in timings.items()]
    body = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>ddgkit report: {e(name)}</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1000px; color: #222; }}
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em; }}
th, td {{ border: 1px solid #ccc; padding: 3px 10px; text-align: left; }}
th {{ background: #f3f3f3; font-weight: 600; }}
figure {{ margin: 1em 0 2em; }} img {{ max-width: 100%; border: 1px solid #ddd; }}
figcaption {{ font-size: 0.9em; color: #444; }}
.grid {{ display: grid; grid-template-columns: 1fr 1fr; gap: 2em; }}
</style></head><body>
<h1>ddgkit report: {e(name)}</h1>
{table(list(meta.items()))}
<p><a href="viewer.html">Open the interactive viewer</a>: every field below in the same
colours, with orbit, zoom, isolines, colour limits and a value read-out on click; it works
offline. Each picture links to its field there. Heat and distances start at vertex
{source}, marked by a white disc.</p>
<div class="grid"><div><h2>Topology</h2>
<p>Counts, Euler characteristic chi = V - E + F, genus and the checks of
<code>ddgkit info</code>.</p>{table(topo)}</div>
<div><h2>Gauss-Bonnet</h2><p>The angle defects plus the boundary geodesic curvature sum to
2 pi chi exactly for any triangle mesh; the error shows the rounding.</p>{table(gb)}</div></div>
<h2>Field statistics</h2>{stat_html}
{"".join(sections)}
<h2>Timings</h2>{table(time_rows)}
<p>Conventions: W is positive semi-definite, L = A<sup>-1</sup> W,
A<sup>-1</sup> W V = 2 H N with outward N; curvatures are pointwise (mixed Voronoi areas).</p>
</body></html>
"""
    path = out / "report.html"
    path.write_text(body, encoding="utf-8")
    return path
