"""Accuracy (and speed) of ddgkit's geodesic distances (SCOPE A8).

Run:  python benchmarks/geodesic_accuracy.py [--quick] [--no-real] [--speed] [--survey]
      [--paired] [--refined] [--refined-only]

1. Unit icospheres of increasing subdivision against the great-circle
   distance ``arccos(x . x0)``: mean and max relative error
   ``|d - d*| / d*`` over all vertices but the source, for Dijkstra, fast
   marching and the heat method (and potpourri3d's heat method when it
   imports), with the observed order ``log2(e_k / e_{k+1})``.
2. spot (shipped) and the Stanford bunny (../shared/meshes) against the
   exact polyhedral distance of ddgkit's own ``ExactGeodesicSolver``
   (window propagation of Mitchell-Mount-Papadimitriou as in Surazhsky et
   al.; equal to pygeodesic's to 1e-13 relative, tests/test_exact_geodesic.py),
   for several sources: the same
   methods, potpourri3d's ``MeshHeatMethodDistanceSolver`` with its
   defaults (robust, ``t = h^2``) beside ddgkit's defaults.
3. ``--refined``: the heat method on the intrinsic Delaunay refinement
   (``refine=True``) against potpourri3d's robust solver on every shared
   mesh, paired over random sources, with precompute times.
4. ``--speed``: time per query of fast marching (first call, with numba
   compilation or cache load, apart from the steady state) and of the heat
   method, on an icosphere with 327,680 faces.

Errors on the real meshes: ``rel`` = mean over vertices of ``|d - d*| / d*``
(vertices with ``d* > 1 %`` of the largest distance, so the source's
neighbourhood does not dominate), ``L1`` = ``mean |d - d*| / mean d*`` and
``max`` = ``max |d - d*| / max d*``.
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np

import ddgkit as ddg
from ddgkit.geodesics import (
    FastMarchingDistanceSolver,
    HeatMethodDistanceSolver,
    dijkstra_distance,
)

try:
    import potpourri3d as pp3d
except ImportError:  # pragma: no cover
    pp3d = None

SHARED = Path(__file__).resolve().parents[2] / "shared" / "meshes"


def _read(path: Path):
    from ddgkit.io import read_mesh

    return read_mesh(path)


def methods(V, F):
    """name -> function(sources) returning distances."""
    out = {
        "dijkstra": lambda s: dijkstra_distance(V, F, s),
    }
    fmm = FastMarchingDistanceSolver(V, F)
    out["fmm"] = fmm.distance
    heat = HeatMethodDistanceSolver(V, F)
    out["heat"] = heat.distance
    heat_avg = HeatMethodDistanceSolver(V, F, boundary="average")
    out["heat(average bc)"] = heat_avg.distance
    heat_plain = HeatMethodDistanceSolver(V, F, robust=False)
    out["heat(plain)"] = heat_plain.distance
    if pp3d is not None:
        out["pp3d heat"] = _pp3d_heat(V, F)
    return out


def _pp3d_heat(V, F):
    """potpourri3d's heat method (defaults) as a function of one source vertex.

    geometry-central refuses vertices no face uses: it solves on the used ones,
    the others get +inf.
    """
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    new = np.cumsum(used) - 1
    ps = pp3d.MeshHeatMethodDistanceSolver(V[used], new[F])

    def distance(s):
        d = np.full(len(V), np.inf)
        d[used] = ps.compute_distance(int(new[int(np.atleast_1d(s)[0])]))
        return d

    return distance


def _errors(d, ex):
    """(rel, L1, max) of ``d`` against the exact ``ex`` (module docstring)."""
    ok = np.isfinite(ex) & np.isfinite(d)
    far = ex[ok].max()
    sel = ok & (ex > 0.01 * far)
    err = np.abs(d[ok] - ex[ok])
    return (np.mean(np.abs(d[sel] - ex[sel]) / ex[sel]), np.mean(err) / np.mean(ex[ok]),
            np.max(err) / far)


def sphere_table(levels):
    print("\n## unit icosphere, one source, against arccos(x . x0)")
    print("relative error |d - d*| / d* over all vertices but the source\n")
    rows = {}
    hs = []
    for k in levels:
        V, F = ddg.icosphere(radius=1.0, subdivisions=k)
        x0 = V[0] / np.linalg.norm(V[0])
        exact = np.arccos(np.clip(V @ x0 / np.linalg.norm(V, axis=1), -1, 1))
        mask = exact > 1e-12
        hs.append(float(np.mean(ddg.edge_lengths(V, F))))
        for name, fn in methods(V, F).items():
            d = fn(0)
            rel = np.abs(d - exact)[mask] / exact[mask]
            rows.setdefault(name, []).append((len(F), float(rel.mean()), float(rel.max())))
    cols = " | ".join(f"k={k} (m={r[0]})" for k, r in zip(levels, rows["fmm"], strict=True))
    header = "| method | " + cols + " | order (mean) |"
    print(header)
    print("|" + "---|" * (len(levels) + 2))
    for name, vals in rows.items():
        cells = [f"{mean:.2e} / {mx:.2e}" for _, mean, mx in vals]
        means = [v[1] for v in vals]
        orders = [math.log2(a / b) for a, b in zip(means[:-1], means[1:], strict=True)]
        order_txt = ", ".join(f"{o:.2f}" for o in orders)
        print(f"| {name} | " + " | ".join(cells) + " | " + order_txt + " |")
    print("\n(cells: mean / max relative error; mean edge length h = "
          + ", ".join(f"{h:.3g}" for h in hs) + ")")


def real_table(name, V, F, sources):
    print(f"\n## {name}: n={len(V)}, m={len(F)}, sources {sources}, against exact distance")
    t0 = time.perf_counter()
    exact = _exact_solver(V, F)
    exacts = [exact(s) for s in sources]
    print(f"(exact distances: {time.perf_counter() - t0:.1f} s)\n")
    print("| method | rel (mean over sources) | L1 | max | time/query s |")
    print("|---|---|---|---|---|")
    for mname, fn in methods(V, F).items():
        rel, l1, mx, tt = [], [], [], []
        for s, ex in zip(sources, exacts, strict=True):
            t = time.perf_counter()
            d = fn(s)
            tt.append(time.perf_counter() - t)
            e_rel, e_l1, e_max = _errors(d, ex)
            rel.append(e_rel)
            l1.append(e_l1)
            mx.append(e_max)
        print(f"| {mname} | {np.mean(rel):.3e} | {np.mean(l1):.3e} | {np.mean(mx):.3e} "
              f"| {np.median(tt):.3f} |")


def survey(n_sources=4, seed=1):
    """Heat method (ddgkit defaults) against potpourri3d's robust solver on every mesh."""
    print(f"\n## heat method vs potpourri3d on every shared mesh ({n_sources} random sources, "
          f"seed {seed}), against exact distance")
    if pp3d is None:
        print("potpourri3d not installed: skipped")
        return
    print("\n| mesh | faces | ddgkit rel / L1 / max | potpourri3d rel / L1 / max "
          "| ddgkit / pp3d (rel) |")
    print("|---|---:|---|---|---:|")
    names = ["spot"] + sorted(p.stem for p in SHARED.glob("*.obj") if p.stem != "spot")
    for name in names:
        if name == "spot":
            V, F = ddg.load_spot()
        else:
            V, F = _read(SHARED / f"{name}.obj")
        used = np.unique(F)
        rng = np.random.default_rng(seed)
        sources = rng.choice(used, n_sources, replace=False)
        exact = _exact_solver(V, F)
        ours = HeatMethodDistanceSolver(V, F)
        theirs = _pp3d_heat(V, F)
        got = {"ddgkit": [], "pp3d": []}
        for s in sources:
            ex = exact(s)
            got["ddgkit"].append(_errors(ours.distance(s), ex))
            got["pp3d"].append(_errors(theirs(s), ex))
        a, b = np.mean(got["ddgkit"], axis=0), np.mean(got["pp3d"], axis=0)
        print(f"| {name} | {len(F):,} | {a[0]:.4e} / {a[1]:.4e} / {a[2]:.4e} "
              f"| {b[0]:.4e} / {b[1]:.4e} / {b[2]:.4e} | {a[0] / b[0]:.4f} |", flush=True)


def paired(counts=(("spot", 100), ("stanford-bunny", 36)), seed=2026):
    """ddgkit's heat method against potpourri3d's, source by source (paired differences).

    For each mesh, ``n`` random source vertices; per source the three errors of
    both; reported: the mean of each, the mean relative difference
    ``(ddgkit - pp3d) / mean(pp3d)`` with its standard error, and for how many
    sources ddgkit is at least as accurate.
    """
    print(f"\n## heat method vs potpourri3d, paired over random sources (seed {seed})")
    if pp3d is None:
        print("potpourri3d not installed: skipped")
        return
    print("\n| mesh | sources | ddgkit rel / L1 / max | potpourri3d rel / L1 / max "
          "| (ddgkit - pp3d) / pp3d, +- 1 s.e. | ddgkit <= pp3d (sources) |")
    print("|---|---:|---|---|---|---|")
    for name, n_src in counts:
        if name == "spot":
            V, F = ddg.load_spot()
        else:
            path = SHARED / f"{name}.obj"
            if not path.exists():
                print(f"| {name} | {path} is missing | | | | |")
                continue
            V, F = _read(path)
        rng = np.random.default_rng(seed)
        sources = rng.choice(np.unique(F), n_src, replace=False)
        exact = _exact_solver(V, F)
        ours, theirs = HeatMethodDistanceSolver(V, F), _pp3d_heat(V, F)
        a, b = [], []
        for s in sources:
            ex = exact(s)
            a.append(_errors(ours.distance(s), ex))
            b.append(_errors(theirs(s), ex))
        a, b = np.array(a), np.array(b)
        diff = (a - b) / b.mean(axis=0)
        se = diff.std(axis=0, ddof=1) / np.sqrt(len(sources))
        fmt = " / ".join
        print(f"| {name} | {n_src} | {fmt(f'{x:.4e}' for x in a.mean(0))} "
              f"| {fmt(f'{x:.4e}' for x in b.mean(0))} "
              f"| {fmt(f'{m:+.2%} +- {e:.2%}' for m, e in zip(diff.mean(0), se, strict=True))} "
              f"| {fmt(str(int(k)) for k in (a <= b).sum(0))} |", flush=True)


def _exact_solver(V, F):
    """Exact polyhedral distance from one source: ddgkit's ``ExactGeodesicSolver``.

    (pygeodesic, the reference of earlier runs, overflows an int32 on the
    largest shared mesh, ogre; ddgkit's solver agrees with it to 1e-13 where
    both run and reads every mesh ddgkit reads.)
    """
    solver = ddg.ExactGeodesicSolver(V, F)
    return lambda s: solver.distance([s])


def _pp3d_robust(V, F):
    """potpourri3d's robust heat method (``use_robust=True``) on the used vertices."""
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    new = np.cumsum(used) - 1
    ps = pp3d.MeshHeatMethodDistanceSolver(V[used], new[F], use_robust=True)

    def distance(s):
        d = np.full(len(V), np.inf)
        d[used] = ps.compute_distance(int(new[int(np.atleast_1d(s)[0])]))
        return d

    return distance


def _build_time(make, repeat=3):
    """(median seconds, object) of ``repeat`` builds (the first one kept)."""
    ts, obj = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        o = make()
        ts.append(time.perf_counter() - t)
        obj = o if obj is None else obj
    return float(np.median(ts)), obj


def refined(n_sources=8, seed=2026, names=None):
    """Heat method on the intrinsic Delaunay refinement against potpourri3d's robust one.

    Every shared mesh; per mesh ``n_sources`` random source vertices, per
    source the errors of ddgkit ``refine=True``, ddgkit's default (robust,
    unrefined) and ``pp3d.MeshHeatMethodDistanceSolver(V, F, use_robust=True)``
    against the exact distance; reported: the means, the paired relative
    difference ``(refined - pp3d) / mean(pp3d)`` of the mean relative error
    with one standard error, the ratio of the means, and the precompute
    times (median of three builds; potpourri3d's on the used vertices).
    """
    print(f"\n## heat method with refine=True vs potpourri3d robust, paired over "
          f"{n_sources} random sources (seed {seed}), against the exact distance")
    if pp3d is None:
        print("potpourri3d not installed: skipped")
        return
    print("\n| mesh | faces | inserted | rel: refined / default / pp3d "
          "| refined / pp3d (rel) | (refined - pp3d) / pp3d, +- 1 s.e. "
          "| refined <= pp3d (sources) | precompute s: refined / default / pp3d "
          "| refined / pp3d (time) |")
    print("|---|---:|---:|---|---:|---|---:|---|---:|")
    if names is None:
        names = ["spot"] + sorted(p.stem for p in SHARED.glob("*.obj") if p.stem != "spot")
    for name in names:
        V, F = ddg.load_spot() if name == "spot" else _read(SHARED / f"{name}.obj")
        rng = np.random.default_rng(seed)
        sources = rng.choice(np.unique(F), n_sources, replace=False)
        HeatMethodDistanceSolver(V, F, refine=True)  # numba compile / cache load
        t_ref, ref = _build_time(lambda V=V, F=F: HeatMethodDistanceSolver(V, F, refine=True))
        t_def, dft = _build_time(lambda V=V, F=F: HeatMethodDistanceSolver(V, F))
        t_pp, pp = _build_time(lambda V=V, F=F: _pp3d_robust(V, F))
        exact = _exact_solver(V, F)
        a, d0, b = [], [], []
        for s in sources:
            ex = exact(s)
            a.append(_errors(ref.distance(s), ex)[0])
            d0.append(_errors(dft.distance(s), ex)[0])
            b.append(_errors(pp(s), ex)[0])
        a, d0, b = np.array(a), np.array(d0), np.array(b)
        diff = (a - b) / b.mean()
        se = diff.std(ddof=1) / np.sqrt(len(sources))
        print(f"| {name} | {len(F):,} | {ref.n_inserted:,} | {a.mean():.4e} / {d0.mean():.4e} "
              f"/ {b.mean():.4e} | {a.mean() / b.mean():.3f} | {diff.mean():+.1%} +- {se:.1%} "
              f"| {int((a <= b).sum())} / {len(sources)} | {t_ref:.3f} / {t_def:.3f} / "
              f"{t_pp:.3f} | {t_ref / t_pp:.2f} |", flush=True)


def speed(k=7):
    print(f"\n## speed: icosphere({k})")
    V, F = ddg.icosphere(radius=1.0, subdivisions=k)
    t = time.perf_counter()
    s = FastMarchingDistanceSolver(V, F)
    s.distance(0)
    first = time.perf_counter() - t
    print(f"fmm first solver+query (includes numba compile or cache load): {first:.3f} s")
    t = time.perf_counter()
    s = FastMarchingDistanceSolver(V, F)
    print(f"fmm preprocessing: {time.perf_counter() - t:.3f} s  (m={len(F)})")
    q, c = [], []
    for i in range(5):
        t, tc = time.perf_counter(), time.process_time()
        s.distance(i * 1000)
        q.append(time.perf_counter() - t)
        c.append(time.process_time() - tc)
    print(f"fmm steady-state query: median {np.median(q):.3f} s wall, {np.median(c):.3f} s CPU")
    t = time.perf_counter()
    ddg_fmm = ddg.geodesics.fast_marching_distance(V, F, 0)
    print(f"fast_marching_distance one-off: {time.perf_counter() - t:.3f} s")
    del ddg_fmm
    t = time.perf_counter()
    h = HeatMethodDistanceSolver(V, F)
    print(f"heat solver build: {time.perf_counter() - t:.3f} s")
    q, c = [], []
    for i in range(3):
        t, tc = time.perf_counter(), time.process_time()
        h.distance(i * 1000)
        q.append(time.perf_counter() - t)
        c.append(time.process_time() - tc)
    print(f"heat query: median {np.median(q):.3f} s wall, {np.median(c):.3f} s CPU")
    if pp3d is not None:
        t = time.perf_counter()
        p = pp3d.MeshHeatMethodDistanceSolver(V, F)
        print(f"pp3d heat build: {time.perf_counter() - t:.3f} s")
        q, c = [], []
        for i in range(3):
            t, tc = time.perf_counter(), time.process_time()
            p.compute_distance(i * 1000)
            q.append(time.perf_counter() - t)
            c.append(time.process_time() - tc)
        print(f"pp3d heat query: median {np.median(q):.3f} s wall, {np.median(c):.3f} s CPU")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="spheres up to 4 subdivisions, spot only")
    ap.add_argument("--no-real", action="store_true", help="skip spot and bunny")
    ap.add_argument("--speed", action="store_true", help="also time fmm and the heat method")
    ap.add_argument("--no-sphere", action="store_true", help="skip the icosphere table")
    ap.add_argument("--speed-only", action="store_true", help="only the timings")
    ap.add_argument("--survey", action="store_true",
                    help="also compare with potpourri3d on every shared mesh")
    ap.add_argument("--paired", action="store_true",
                    help="also compare with potpourri3d source by source (spot: 100 "
                         "sources, bunny: 36), with standard errors")
    ap.add_argument("--refined", action="store_true",
                    help="also compare refine=True with potpourri3d's robust solver on "
                         "every shared mesh, paired over 8 sources, with precompute times")
    ap.add_argument("--refined-only", action="store_true", help="only the --refined table")
    args = ap.parse_args(argv)
    print(f"# geodesic accuracy; python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"{platform.machine()}, ddgkit {ddg.__version__}")
    if args.speed_only:
        speed()
        return
    if args.refined_only:
        refined()
        return
    if not args.no_sphere:
        sphere_table((1, 2, 3, 4) if args.quick else (1, 2, 3, 4, 5, 6))
    if not args.no_real:
        V, F = ddg.load_spot() if hasattr(ddg, "load_spot") else _read(
            Path(ddg.__file__).parent / "datasets" / "spot.obj")
        real_table("spot", V, F, [0, 1000, 2000])
        bunny = SHARED / "stanford-bunny.obj"
        if not args.quick and bunny.exists():
            V, F = _read(bunny)
            real_table("stanford-bunny", V, F, [0, 12000, 24000])
    if args.survey:
        survey()
    if args.paired:
        paired()
    if args.refined:
        refined()
    if args.speed:
        speed()


if __name__ == "__main__":
    main()
