"""ddgkit against its peer libraries, side by side in one run (issue 7).

Run (from the repository root)::

    pip install -e ".[bench]"
    python benchmarks/run.py [--sizes 100k,500k,2m] [--repeats 5] [--quick]
                             [--ops cotan,mass_voronoi] [--out benchmarks/results]

Writes ``<out>/benchmarks.md`` (one table: operation, mesh, faces, ddgkit's
median, every peer's median, ratio ddgkit / fastest peer, target, pass/fail;
then the growth exponents, import and first-call times, and everything
skipped) and ``<out>/benchmarks.json`` (every raw timing, spread, memory and
the machine).

How it measures
---------------
* Meshes: the shared real meshes and 1-to-4 midpoint subdivisions of them
  (``benchmarks/_meshes.py``); a size such as ``500k`` picks the closest of
  bunny/nefertiti/ogre at 0, 1 or 2 subdivisions; a path (``scan.ply``,
  ``scan.off@1``) takes any mesh file ``ddgkit.read_mesh`` reads.
* Peers: each called its fastest documented way, the call stated in the report's
  "Calls" section (``CALLS``); where no peer has an operator, what a user of the
  peer builds with SciPy (d0 / d1 / the stars from libigl's edge maps).
* Each (operation, library) pair gets a *setup* (not timed: builds inputs such
  as a precomputed solver for per-query timings) and a zero-argument callable.
  The first call is timed on its own (``first``: JIT compilation, numba cache
  loading, lazy imports, cold caches), then ``--repeats`` warm calls give the
  median and the spread (IQR, min, max). A pair whose first call is slow gets
  fewer repeats so the run stays inside ``--budget`` seconds per pair (at
  least ``--min-repeats``); a fast pair gets more, as many as fill
  ``--min-time`` seconds (default 1 s, at most ``--max-repeats``, 100), so a
  median of a call of tens of milliseconds rests on tens of samples, not five
  (benchmarks/README.md: what that does and does not settle).
* Memory, two figures per pair (documented choice): ``rss_peak_mb`` = the
  process's peak resident set during one extra warm call minus its resident
  set just before (Linux: the high-water mark is reset by writing ``5`` to
  ``/proc/self/clear_refs``; ``malloc_trim(0)`` first hands freed heap pages
  back to the OS, so memory the allocator kept from earlier calls is counted
  again when reused), which sees C++ allocations in the peers; and
  ``py_peak_mb`` = tracemalloc's peak during one extra call, which sees NumPy
  and Python allocations only (so it is 0 for work done inside C++). The
  tracemalloc call is made only for pairs faster than 5 s. The memory calls
  are not timed: the heap trim makes the next call fault its pages in
  afresh, which cost ddgkit's OBJ reader (large NumPy temporaries) 0.83 s
  instead of 0.45 s at 500k faces when the timed repeats were also the RSS
  calls (until 2026-12-13 evening), and is not what a warm call pays.
  The first call (``first``) is still made after a trim.
* Import times are measured in fresh subprocesses (median of 3); the
  first-call cost of ddgkit's numba fast marching is measured in a subprocess
  with an empty numba cache (true compile) and with the warm cache.
* Targets (issue 7), for meshes of at least 100k faces: ratio <= 0.5 for
  matrix assembly (cotan, mass, angle defect, DEC) and the heat-method
  precompute, ratio <= 1.0 for everything else. Reference rows (exact
  geodesics) have no target. A ddgkit or peer function that does not exist
  (yet) is skipped and listed, so the runner works while the library grows.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import gc
import importlib
import importlib.metadata as md
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
import traceback
import tracemalloc
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import scipy
import scipy.sparse as sp

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _meshes  # noqa: E402

warnings.filterwarnings("ignore")


class Skip(Exception):
    """The function (or library) is not available; the reason goes in the table."""


# --------------------------------------------------------------------------- helpers


def lib(name: str) -> Any:
    """Import a peer lazily, or Skip."""
    try:
        return importlib.import_module(name)
    except Exception as exc:  # ImportError, or a broken binary
        raise Skip(f"{name} does not import ({type(exc).__name__})") from None


def ddg_fn(name: str, *modules: str) -> Any:
    """``ddgkit.<name>``, else the first submodule holding it, else Skip."""
    ddg = lib("ddgkit")
    if hasattr(ddg, name):
        return getattr(ddg, name)
    for mod in modules:
        try:
            m = importlib.import_module(f"ddgkit.{mod}")
        except Exception:
            continue
        if hasattr(m, name):
            return getattr(m, name)
    raise Skip(f"ddgkit.{name} does not exist")


def peer_fn(module: str, name: str) -> Any:
    m = lib(module)
    if not hasattr(m, name):
        raise Skip(f"{module}.{name} does not exist")
    return getattr(m, name)


def _component_labels(F: np.ndarray, n: int) -> np.ndarray:
    """The connected component of every vertex (scipy's labels over the edge graph)."""
    from scipy.sparse.csgraph import connected_components

    G = sp.coo_array((np.ones(3 * F.shape[0]), (F.ravel(), np.roll(F, -1, axis=1).ravel())),
                     shape=(n, n)).tocsr()
    return connected_components(G, directed=False)[1]


def _source_vertex(F: np.ndarray, n: int) -> int:
    """Source of the distance queries: the middle-numbered vertex of the largest component.

    ogre has 44 connected components; on its subdivisions vertex ``n // 2`` lies in one
    of 1,538 vertices, which would make every distance query trivially cheap.
    """
    lab = _component_labels(F, n)
    big = np.flatnonzero(lab == np.bincount(lab).argmax())
    return int(big[big.size // 2])


def _write_strips(path: Path, V: np.ndarray, F: np.ndarray) -> None:
    """A binary PLY whose faces are triangle strips (``element tristrips``, -1 restarts).

    No peer writes strips, so the suite makes them: greedy strips that walk from a
    triangle across the edge ``(s[-2], s[-1])`` to its unvisited neighbour, which keeps
    every triangle's orientation on a consistently oriented mesh (checked by the caller
    against the faces read back). Python loop over the faces: seconds at 2M faces, once
    per mesh, untimed.
    """
    n, m = V.shape[0], F.shape[0]
    a = F.ravel()
    b = np.roll(F, -1, axis=1).ravel()  # directed edge a -> b of face i // 3
    key = a * np.int64(n) + b
    order = np.argsort(key)
    skey = key[order]
    rev = b * np.int64(n) + a
    pos = np.minimum(np.searchsorted(skey, rev), skey.size - 1)
    nb = np.where(skey[pos] == rev, order[pos] // 3, -1)  # face across each directed edge
    nb_l, F_l = nb.tolist(), F.tolist()
    seen = bytearray(m)
    strips: list[int] = []
    for f0 in range(m):
        if seen[f0]:
            continue
        seen[f0] = 1
        s = list(F_l[f0])
        f = f0
        while True:
            p, q = s[-2], s[-1]
            tri = F_l[f]
            k = next((k for k in range(3) if {tri[k], tri[(k + 1) % 3]} == {p, q}), None)
            g = nb_l[3 * f + k]
            if g < 0 or seen[g]:
                break
            r = [v for v in F_l[g] if v != p and v != q]
            if len(r) != 1:
                break
            seen[g] = 1
            s.append(r[0])
            f = g
        strips.extend(s)
        strips.append(-1)
    idx = np.array(strips[:-1], dtype="<i4")
    head = (f"ply\nformat binary_little_endian 1.0\ncomment triangle strips, benchmarks/run.py\n"
            f"element vertex {n}\nproperty double x\nproperty double y\nproperty double z\n"
            f"element tristrips 1\nproperty list int int vertex_indices\nend_header\n")
    with open(path, "wb") as fh:
        fh.write(head.encode("ascii"))
        fh.write(np.ascontiguousarray(V, dtype="<f8").tobytes())
        fh.write(np.array([idx.size], dtype="<i4").tobytes())
        fh.write(idx.tobytes())


def _write_ddgkit(p: Path, V: np.ndarray, F: np.ndarray) -> None:
    lib("ddgkit").write_mesh(p, V, F)  # binary PLY and STL, ASCII OBJ and OFF (its defaults)


def _write_igl(p: Path, V: np.ndarray, F: np.ndarray) -> None:
    igl = lib("igl")
    binary = p.suffix in (".ply", ".stl")
    igl.write_triangle_mesh(str(p), V, F,
                            igl.FileEncoding.Binary if binary else igl.FileEncoding.Ascii)


def _write_trimesh(p: Path, V: np.ndarray, F: np.ndarray) -> None:
    tm = lib("trimesh")
    tm.Trimesh(vertices=V, faces=F, process=False).export(str(p))  # binary PLY: float32/int32


#: who writes the files the reader rows read (``Ctx.file``)
WRITERS: dict[str, Callable[[Path, np.ndarray, np.ndarray], None]] = {
    "ddgkit": _write_ddgkit, "igl": _write_igl, "trimesh": _write_trimesh,
    "strips": _write_strips,
}


class Ctx:
    """One mesh and lazily built inputs shared by the setups."""

    def __init__(self, name: str, V: np.ndarray, F: np.ndarray, tmp: Path):
        self.name = name
        self.V = V
        self.F = F
        self.n = V.shape[0]
        self.m = F.shape[0]
        self.tmp = tmp
        self._cache: dict[str, Any] = {}
        self.source = _source_vertex(F, self.n)
        diag = float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))
        # a smoothing step that visibly smooths: dt ~ (1e-3 * bbox diagonal)^2 * 100
        self.dt = 1e-4 * diag**2

    def cached(self, key: str, build: Callable[[], Any]) -> Any:
        if key not in self._cache:
            self._cache[key] = build()
        return self._cache[key]

    def file(self, ext: str, writer: str = "ddgkit") -> Path:
        """The mesh written as ``ext`` by ``writer`` (see ``WRITERS``), once per mesh."""

        def build() -> Path:
            stem = "".join(ch if ch.isalnum() else "_" for ch in self.name)
            p = self.tmp / f"{stem}-{writer}.{ext}"
            WRITERS[writer](p, self.V, self.F)
            return p

        return self.cached(f"file.{writer}.{ext}", build)

    def manifold(self) -> tuple[np.ndarray, np.ndarray, int]:
        """``V, F, source`` with non-manifold vertices split (``igl.split_nonmanifold``).

        potpourri3d's fast marching raises "handling of nonmanifold mesh not yet
        implemented" on a mesh with a vertex whose faces form two fans (ogre has three,
        41706, 46750, 46754, and keeps them through subdivision); each fan gets a vertex
        of its own, so both libraries march on the same manifold mesh. A manifold mesh
        (nefertiti) is returned unchanged.
        """

        def build() -> tuple[np.ndarray, np.ndarray, int]:
            igl = lib("igl")
            if np.asarray(igl.is_vertex_manifold(self.F)).all():
                return self.V, self.F, self.source
            SV, SF, _ = igl.split_nonmanifold(self.V, self.F)
            SV = np.ascontiguousarray(SV, dtype=np.float64)
            SF = np.ascontiguousarray(SF, dtype=np.int64)
            return SV, SF, _source_vertex(SF, SV.shape[0])

        return self.cached("manifold", build)

    def igl_LM(self) -> tuple[Any, Any]:
        igl = lib("igl")
        return self.cached(
            "igl.LM",
            lambda: (igl.cotmatrix(self.V, self.F),
                     igl.massmatrix(self.V, self.F, igl.MASSMATRIX_TYPE_VORONOI)),
        )


@dataclass
class Impl:
    library: str  # column of the table: ddgkit, igl, potpourri3d, gpytoolbox, trimesh, other
    label: str  # shown in the cell when a library has several variants
    setup: Callable[[Ctx], Callable[[], Any]]
    reference_only: bool = False  # shown, but not a candidate for "fastest peer"
    max_faces: int | None = None  # skip this implementation on larger meshes (say why in note)


@dataclass
class Op:
    key: str
    label: str
    kind: str  # "assembly" (target 0.5), "op" (target 1.0), "self_2x" (2.0 against another
    # ddgkit route, shown as "other"), "plus50" (1.5), "half" (0.5, issue 28's exact
    # geodesics), "reference" (none)
    impls: list[Impl]
    max_faces: int | None = None  # skip larger meshes (slow ops; --heavy-max-faces)
    heavy: bool = False
    note: str = ""

    @property
    def target(self) -> float | None:
        return {"assembly": 0.5, "op": 1.0, "self_2x": 2.0, "plus50": 1.5,
                "half": 0.5}.get(self.kind)


OPS: list[Op] = []


def op(key: str, label: str, kind: str = "op", *, heavy: bool = False,
       max_faces: int | None = None, note: str = "") -> Op:
    o = Op(key, label, kind, [], max_faces=max_faces, heavy=heavy, note=note)
    OPS.append(o)
    return o


def impl(o: Op, library: str, label: str | None = None, reference_only: bool = False,
         max_faces: int | None = None):
    def deco(setup: Callable[[Ctx], Callable[[], Any]]):
        o.impls.append(Impl(library, label or library, setup, reference_only, max_faces))
        return setup

    return deco


class _Crashed(RuntimeError):
    """A peer's call killed the worker process it ran in."""


def _serve(conn: Any, module: str, name: str, args: tuple[Any, ...]) -> None:
    """The worker of :func:`in_worker`: ``module.name(*args)`` once per request."""
    fn = getattr(importlib.import_module(module), name)
    while conn.recv_bytes():
        try:
            fn(*args)
            conn.send_bytes(b"ok")
        except Exception as exc:  # reported to the parent, which raises it
            conn.send_bytes(f"{type(exc).__name__}: {exc}"[:300].encode())


def in_worker(module: str, name: str, *args: Any) -> Callable[[], Any]:
    """``module.name(*args)`` called in a worker process, so that a crash costs one row only.

    For a peer whose native code has killed the benchmark process: libigl's
    ``principal_curvature`` on ogre@2 (a general-protection fault in the run of
    2026-12-25 04:53, and a segmentation fault in a worker forked from the benchmark
    process, while the same call in a fresh interpreter runs), and robust_laplacian's
    ``point_cloud_laplacian`` at 2M points, whose memory made the kernel kill the
    benchmark process (a worker the OOM killer picks costs its row). The worker is a fresh
    interpreter (``spawn``), started once with the arguments; each call sends one byte
    down a pipe and waits for the reply, so the timing adds a pipe round trip (tens of
    microseconds) to calls of seconds. A crash raises ``_Crashed`` naming the signal;
    the row then shows the error and the run goes on. The memory columns of such a
    pair are not measured (the work is in the worker).
    """
    import multiprocessing as mp
    import signal

    ctx = mp.get_context("spawn")
    here, there = ctx.Pipe()
    proc = ctx.Process(target=_serve, args=(there, module, name, args), daemon=True)
    proc.start()
    there.close()  # the worker's end stays open in the worker only: a crash reads as EOF
    what = f"{module}.{name}"

    def call() -> None:
        try:
            here.send_bytes(b"1")
            reply = here.recv_bytes()
        except (EOFError, OSError):
            proc.join(5)
            code = proc.exitcode
            sig = signal.Signals(-code).name if code is not None and code < 0 else code
            raise _Crashed(f"{what} killed its worker process ({sig})") from None
        if reply != b"ok":
            raise RuntimeError(reply.decode())

    def close() -> None:
        if proc.is_alive():
            here.send_bytes(b"")  # an empty message ends _serve()
            proc.join(5)

    call.in_worker = True  # type: ignore[attr-defined]
    call.close = close  # type: ignore[attr-defined]
    return call


def trimesh_of(c: Ctx) -> Any:
    tm = lib("trimesh")
    return lambda: tm.Trimesh(vertices=c.V, faces=c.F, process=False, validate=False)


# --------------------------------------------------------------------------- operations
# Every setup returns the callable that is timed. Inputs are the validated
# float64/int64 C-contiguous arrays, so nobody pays for a conversion the
# others skip.

# -- cotan Laplacian ------------------------------------------------------------------------------
o = op("cotan", "cotan Laplacian", "assembly")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("cotan_laplacian")
    return lambda: f(c.V, c.F)


@impl(o, "igl")
def _(c):
    f = peer_fn("igl", "cotmatrix")
    return lambda: f(c.V, c.F)


@impl(o, "potpourri3d")
def _(c):
    f = peer_fn("potpourri3d", "cotan_laplacian")
    return lambda: f(c.V, c.F)


@impl(o, "gpytoolbox")
def _(c):
    f = peer_fn("gpytoolbox", "cotangent_laplacian")
    return lambda: f(c.V, c.F)


# -- robust (intrinsic Delaunay) Laplacian --------------------------------------------------------
o = op("robust_laplacian", "intrinsic Delaunay Laplacian (robust)", "op",
       note="robust_laplacian also mollifies and returns the mass matrix; "
            "igl.intrinsic_delaunay_cotmatrix runs only up to 150k faces: on the subdivided "
            "meshes (ogre@1, 496k faces) it raised std::bad_alloc in a standalone test and "
            "killed the benchmark process in the suite (it does not terminate on the "
            "co-circular quads that midpoint subdivision creates)")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("intrinsic_delaunay_laplacian", "operators")
    return lambda: f(c.V, c.F)


@impl(o, "other", "robust_laplacian")
def _(c):
    f = peer_fn("robust_laplacian", "mesh_laplacian")
    return lambda: f(c.V, c.F)


@impl(o, "igl", "igl.intrinsic_delaunay_cotmatrix", max_faces=150_000)
def _(c):
    f = peer_fn("igl", "intrinsic_delaunay_cotmatrix")
    return lambda: f(c.V, c.F)


# -- point-cloud Laplacian (issue 27, P2) ---------------------------------------------------------
o = op("pointcloud_laplacian", "point-cloud Laplacian and mass (tufted local Delaunay)", "op",
       note="on points sampled on the mesh's surface (area-weighted, seed 0), not on its "
            "vertices: 100,000 per 100k faces of the row's mesh (100k, 500k, 2M points); 30 "
            "neighbours and mollify factor 1e-5 for both")


def _size_steps(c: Ctx) -> int:
    """The row's size in steps of 100k faces (1, 5, 20): the point and quad counts follow it."""
    return max(1, round(c.m / 100_000))


def _surface_points(c: Ctx) -> np.ndarray:
    """100,000 points per 100k faces, sampled on the surface (area-weighted, seed 0)."""
    n = 100_000 * _size_steps(c)

    def build() -> np.ndarray:
        rng = np.random.default_rng(0)
        T = c.V[c.F]
        a = 0.5 * np.linalg.norm(np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]), axis=1)
        f = rng.choice(len(c.F), size=n, p=a / a.sum())
        r1, r2 = rng.random(n), rng.random(n)
        s = np.sqrt(r1)
        w = np.c_[1 - s, s * (1 - r2), s * r2]
        P = np.einsum("ni,nij->nj", w, T[f])
        return np.ascontiguousarray(P)

    return c.cached(f"points{n}", build)


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("point_cloud_laplacian", "pointcloud")
    P = _surface_points(c)
    return lambda: f(P, n_neighbors=30, mollify_factor=1e-5)


@impl(o, "other", "robust_laplacian")
def _(c):
    # in a worker: at 2M points robust_laplacian's peak memory (6.3 GB RSS at 500k points,
    # against ddgkit's 0.95 GB) passed the machine's 24 GiB and the kernel killed the whole
    # benchmark process (run of 2026-12-25 12:28); in a worker only the row is lost
    peer_fn("robust_laplacian", "point_cloud_laplacian")  # Skip if not installed
    return in_worker("robust_laplacian", "point_cloud_laplacian", _surface_points(c), 1e-5, 30)


o = op("pointcloud_heat_precompute", "point-cloud heat method: precompute", "op",
       note="the same sampled points; defaults of both")


@impl(o, "ddgkit")
def _(c):
    S = ddg_fn("PointCloudHeatSolver", "geodesics")
    P = _surface_points(c)
    return lambda: S(P)


@impl(o, "potpourri3d")
def _(c):
    S = peer_fn("potpourri3d", "PointCloudHeatSolver")
    P = _surface_points(c)
    return lambda: S(P)


o = op("pointcloud_heat_query", "point-cloud heat method: one distance query", "op",
       note="the same sampled points; source point 0; after one warm-up query (potpourri3d "
            "factorises at its first)")


@impl(o, "ddgkit")
def _(c):
    s = ddg_fn("PointCloudHeatSolver", "geodesics")(_surface_points(c))
    s.distance([0])  # warm-up, untimed (as the peer's, which factorises at its first query)
    return lambda: s.distance([0])


@impl(o, "potpourri3d")
def _(c):
    s = peer_fn("potpourri3d", "PointCloudHeatSolver")(_surface_points(c))
    s.compute_distance(0)  # its first query builds and factorises the operators: untimed
    return lambda: s.compute_distance(0)


# -- point-cloud vector heat (issue 27, P3) ----------------------------------------------
o = op("pointcloud_vheat_transport", "point-cloud vector heat: construct + one transport query",
       "op",
       note="the same sampled points; both solvers constructed (defaults) and queried "
            "from point 0 with its frame's first basis vector (both build the frames, the "
            "connection Laplacian and its factorisation at the first vector query)")


@impl(o, "ddgkit")
def _(c):
    S = ddg_fn("PointCloudHeatSolver", "geodesics")
    P = _surface_points(c)
    return lambda: S(P).transport(0, 1.0 + 0j)


@impl(o, "potpourri3d")
def _(c):
    S = peer_fn("potpourri3d", "PointCloudHeatSolver")
    P = _surface_points(c)
    return lambda: S(P).transport_tangent_vector(0, [1.0, 0.0])


o = op("pointcloud_vheat_query", "point-cloud vector heat: one transport query (solver prebuilt)",
       "op",
       note="the same sampled points; after one warm-up query (the first builds the "
            "frames and factorises)")


@impl(o, "ddgkit")
def _(c):
    s = ddg_fn("PointCloudHeatSolver", "geodesics")(_surface_points(c))
    s.transport(0, 1.0 + 0j)
    return lambda: s.transport(0, 1.0 + 0j)


@impl(o, "potpourri3d")
def _(c):
    s = peer_fn("potpourri3d", "PointCloudHeatSolver")(_surface_points(c))
    s.transport_tangent_vector(0, [1.0, 0.0])
    return lambda: s.transport_tangent_vector(0, [1.0, 0.0])


o = op("pointcloud_vheat_logmap", "point-cloud vector heat: construct + one log map", "op",
       note="the same sampled points; source point 0; ddgkit's affine log map "
            "(length included) against pp3d's compute_log_map (radial field, heat-method "
            "length); both constructed (defaults) and queried")


@impl(o, "ddgkit")
def _(c):
    S = ddg_fn("PointCloudHeatSolver", "geodesics")
    P = _surface_points(c)
    return lambda: S(P).log_map(0)


@impl(o, "potpourri3d")
def _(c):
    S = peer_fn("potpourri3d", "PointCloudHeatSolver")
    P = _surface_points(c)
    return lambda: S(P).compute_log_map(0)


o = op("pointcloud_vheat_logmap_query", "point-cloud vector heat: one log map (solver prebuilt)",
       "op",
       note="the same sampled points; source point 0; after one warm-up log map")


@impl(o, "ddgkit")
def _(c):
    s = ddg_fn("PointCloudHeatSolver", "geodesics")(_surface_points(c))
    s.log_map(0)
    return lambda: s.log_map(0)


@impl(o, "potpourri3d")
def _(c):
    s = peer_fn("potpourri3d", "PointCloudHeatSolver")(_surface_points(c))
    s.compute_log_map(0)
    return lambda: s.compute_log_map(0)


# -- polygon-mesh heat method (issue 27, P5) ------------------------------------------------------
o = op("polygon_heat", "polygon-mesh heat method: construct + one distance query", "op",
       note="on a quad sphere, not on the row's mesh: ddgkit.quad_sphere(1.0, k) (the split "
            "cube projected to the sphere, 6 k^2 quads) with k = 129, 288, 577 for the 100k, "
            "500k and 2M rows (99,846, 497,664 and 1,997,574 quads); source vertex 0; defaults "
            "of both (Bunge et al. 2020 polygon Laplacian in both)")


def _quad_sphere(c: Ctx) -> Any:
    k = round(129 * math.sqrt(_size_steps(c)))
    return c.cached(f"quad_sphere{k}", lambda: ddg_fn("quad_sphere", "shapes")(1.0, k))


@impl(o, "ddgkit")
def _(c):
    S = ddg_fn("PolygonHeatSolver", "geodesics")
    P = _quad_sphere(c)
    return lambda: S(P).distance([0])


@impl(o, "potpourri3d")
def _(c):
    S = peer_fn("potpourri3d", "PolygonMeshHeatSolver")
    P = _quad_sphere(c)
    V, Q = np.array(P.V), np.array(P.indices).reshape(-1, 4)
    src = np.array([0])
    return lambda: S(V, Q).compute_distance(src)


# -- mass matrices --------------------------------------------------------------------------------
o = op("mass_voronoi", "mass matrix (mixed Voronoi)", "assembly")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("mass_matrix")
    return lambda: f(c.V, c.F, kind="voronoi")


@impl(o, "igl")
def _(c):
    igl = lib("igl")
    return lambda: igl.massmatrix(c.V, c.F, igl.MASSMATRIX_TYPE_VORONOI)


@impl(o, "gpytoolbox")
def _(c):
    f = peer_fn("gpytoolbox", "massmatrix")
    return lambda: f(c.V, c.F, type="voronoi")


o = op("mass_barycentric", "mass matrix (barycentric)", "assembly",
       note="potpourri3d.vertex_areas returns a vector, not a matrix")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("mass_matrix")
    return lambda: f(c.V, c.F, kind="barycentric")


@impl(o, "igl")
def _(c):
    igl = lib("igl")
    return lambda: igl.massmatrix(c.V, c.F, igl.MASSMATRIX_TYPE_BARYCENTRIC)


@impl(o, "gpytoolbox")
def _(c):
    f = peer_fn("gpytoolbox", "massmatrix")
    return lambda: f(c.V, c.F, type="barycentric")


@impl(o, "potpourri3d", "pp3d.vertex_areas")
def _(c):
    f = peer_fn("potpourri3d", "vertex_areas")
    return lambda: f(c.V, c.F)


# -- angle defect ---------------------------------------------------------------------------------
o = op("angle_defect", "angle defect (integrated Gaussian curvature)", "assembly",
       note="trimesh time includes building a Trimesh(process=False), since the property is cached")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("angle_defect")
    return lambda: f(c.V, c.F)


@impl(o, "igl")
def _(c):
    f = peer_fn("igl", "gaussian_curvature")
    return lambda: f(c.V, c.F)


@impl(o, "trimesh")
def _(c):
    make = trimesh_of(c)
    return lambda: make().vertex_defects


# -- mean curvature -------------------------------------------------------------------------------
o = op("mean_curvature", "mean curvature (cotan, pointwise, signed)", "op",
       note="igl route: cotmatrix + voronoi massmatrix + per_vertex_normals for the sign")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("mean_curvature")
    return lambda: f(c.V, c.F)


@impl(o, "igl", "igl (L, M, N)")
def _(c):
    igl = lib("igl")

    def run():
        L = igl.cotmatrix(c.V, c.F)
        M = igl.massmatrix(c.V, c.F, igl.MASSMATRIX_TYPE_VORONOI)
        HN = -(L @ c.V) / M.diagonal()[:, None]
        N = igl.per_vertex_normals(c.V, c.F)
        return 0.5 * np.einsum("ij,ij->i", HN, N)

    return run


# -- principal curvatures -------------------------------------------------------------------------
o = op("principal", "principal curvatures + directions", "op", heavy=True,
       note="ddgkit default method (mean_gaussian: from H and K) vs igl quadric fitting; "
            "different estimators, compared as what each library offers")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("principal_curvatures")
    return lambda: f(c.V, c.F)


@impl(o, "ddgkit", "ddgkit shape_operator", reference_only=True)
def _(c):
    f = ddg_fn("principal_curvatures")
    return lambda: f(c.V, c.F, method="shape_operator")


@impl(o, "igl")
def _(c):
    peer_fn("igl", "principal_curvature")  # Skip here when absent
    return in_worker("igl", "principal_curvature", c.V, c.F)


# -- convergent principal curvatures (issue 29) ---------------------------------------------------
o = op("principal_jet", "principal curvatures, osculating jets (K1)", "op", heavy=True,
       note="ddgkit osculating jets (degree 3 over 2-rings, batched least squares) vs igl's "
            "quadric fitting (its default 5-ring); both converge on irregular meshes")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("principal_curvatures")
    return lambda: f(c.V, c.F, method="jet")


@impl(o, "ddgkit", "ddgkit jet degree 4", reference_only=True)
def _(c):
    f = ddg_fn("jet_curvatures")
    return lambda: f(c.V, c.F, degree=4)


@impl(o, "igl")
def _(c):
    peer_fn("igl", "principal_curvature")  # Skip here when absent
    return in_worker("igl", "principal_curvature", c.V, c.F)


o = op("principal_normal_cycle", "principal curvatures, normal cycle (K2)", "self_2x",
       heavy=True,
       note="target (issue 29): at most 2x ddgkit's own cotan principal curvatures "
            "(principal_curvatures default, shown under other); no peer has this estimator")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("principal_curvatures")
    return lambda: f(c.V, c.F, method="normal_cycle")


@impl(o, "other", "ddgkit principal_curvatures (cotan)")
def _(c):
    f = ddg_fn("principal_curvatures")
    return lambda: f(c.V, c.F)


# -- vertex normals -------------------------------------------------------------------------------
o = op("vertex_normals", "vertex normals (area-weighted)", "op",
       note="trimesh time includes building a Trimesh(process=False)")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("vertex_normals")
    return lambda: f(c.V, c.F, weighting="area")


@impl(o, "igl")
def _(c):
    igl = lib("igl")
    return lambda: igl.per_vertex_normals(c.V, c.F, igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA)


@impl(o, "gpytoolbox")
def _(c):
    f = peer_fn("gpytoolbox", "per_vertex_normals")
    return lambda: f(c.V, c.F)


@impl(o, "trimesh")
def _(c):
    make = trimesh_of(c)
    return lambda: make().vertex_normals


# -- DEC ------------------------------------------------------------------------------------------
o = op("dec_d0", "DEC d0 (vertex -> edge)", "assembly")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("d0", "operators")
    return lambda: f(c.F, n_vertices=c.n)


@impl(o, "gpytoolbox")
def _(c):
    f = peer_fn("gpytoolbox", "dec_d0")
    return lambda: f(c.F, n=c.n)


@impl(o, "other", "igl.edges + scipy CSR")
def _(c):
    D, E = _igl_d0(c.F, c.n)
    j, sgn = _edge_map(c, E)
    P = sp.csr_array((sgn, (j, np.arange(j.size))), shape=(j.size, j.size))  # peer -> ddgkit
    _check_same(P @ D, ddg_fn("d0", "operators")(c.F, n_vertices=c.n))
    return lambda: _igl_d0(c.F, c.n)[0]


o = op("dec_d1", "DEC d1 (edge -> face)", "assembly")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("d1", "operators")
    return lambda: f(c.F, n_vertices=c.n)


@impl(o, "gpytoolbox")
def _(c):
    f = peer_fn("gpytoolbox", "dec_d1")
    return lambda: f(c.F)


# d0 and d1 as a user of libigl builds them: the edge list from igl.edges /
# igl.unique_edge_map, the signed incidence as a CSR matrix straight from its three
# arrays. Each peer numbers and orients the edges its own way (igl.edges: column-major
# order of the upper triangle; unique_edge_map: first occurrence, either direction), which
# is a valid d0 / d1 of the same complex; setup asserts that the matrix equals ddgkit's up
# to that: a permutation of the edges and a sign per edge (ddgkit: sorted pairs, low -> high).


def _edge_map(c: Ctx, E: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For peer edges ``E`` (e, 2): ddgkit's index of each, and +1/-1 (same / opposite way)."""
    D = lib("ddgkit").edges(c.F, n_vertices=c.n)
    lo, hi = np.minimum(E[:, 0], E[:, 1]), np.maximum(E[:, 0], E[:, 1])
    j = np.searchsorted(D[:, 0] * np.int64(c.n) + D[:, 1], lo * np.int64(c.n) + hi)
    if E.shape[0] != D.shape[0] or not np.array_equal(D[j], np.stack([lo, hi], axis=1)):
        raise RuntimeError("the peer's edges are not ddgkit's edges")
    return j, np.where(E[:, 0] < E[:, 1], 1.0, -1.0)


def _check_same(A: Any, B: Any) -> None:
    diff = sp.csr_array(A) - sp.csr_array(B)
    if diff.shape != B.shape or np.abs(diff.data).max(initial=0.0) != 0.0:
        raise RuntimeError("the peer's matrix differs from ddgkit's beyond edge order and sign")


def _igl_d0(F: np.ndarray, n: int) -> tuple[Any, np.ndarray]:
    igl = lib("igl")
    E = igl.edges(F)
    e = E.shape[0]
    D = sp.csr_array((np.tile([-1.0, 1.0], e), E.ravel(), np.arange(0, 2 * e + 1, 2)),
                     shape=(e, n))
    return D, E


def _igl_d1(F: np.ndarray) -> tuple[Any, np.ndarray]:
    igl = lib("igl")
    E, uE, EMAP = igl.unique_edge_map(F)[:3]  # E[f + m c] is the edge opposite corner c
    m = F.shape[0]
    sign = np.where(E[:, 0] == uE[EMAP, 0], 1.0, -1.0)
    D = sp.csr_array((sign.reshape(3, m).T.ravel(), EMAP.reshape(3, m).T.ravel(),
                      np.arange(0, 3 * m + 1, 3)), shape=(m, uE.shape[0]))
    return D, uE


@impl(o, "other", "igl.unique_edge_map + scipy CSR")
def _(c):
    D, uE = _igl_d1(c.F)
    j, sgn = _edge_map(c, uE)
    P = sp.csr_array((sgn, (np.arange(j.size), j)), shape=(j.size, j.size))  # peer -> ddgkit
    _check_same(D @ P, ddg_fn("d1", "operators")(c.F, n_vertices=c.n))
    return lambda: _igl_d1(c.F)[0]


for _key, _ddg, _gpy, _label in [("dec_hodge0", "hodge0", "dec_h0", "DEC star0 (dual areas)"),
                                 ("dec_hodge1", "hodge1", "dec_h1", "DEC star1 (cotan weights)"),
                                 ("dec_hodge2", "hodge2", "dec_h2", "DEC star2 (1/area)")]:
    o = op(_key, _label, "assembly",
           note=("star0: ddgkit voronoi vs gpytoolbox barycentric dual"
                 if _key == "dec_hodge0" else ""))

    def _mk_d(name):
        def setup(c):
            f = ddg_fn(name, "operators")
            return lambda: f(c.V, c.F)

        return setup

    def _mk_g(name):
        def setup(c):
            f = peer_fn("gpytoolbox", name)
            return lambda: f(c.V, c.F)

        return setup

    o.impls.append(Impl("ddgkit", "ddgkit", _mk_d(_ddg)))
    o.impls.append(Impl("gpytoolbox", "gpytoolbox", _mk_g(_gpy)))


# The stars from libigl as its users build them (issue 30: the strongest peer, not only
# gpytoolbox's dec_h*): star0 is libigl's mixed-Voronoi mass matrix, star1 the per-corner
# cotangents of igl.cotmatrix_entries summed onto the edges of igl.unique_edge_map,
# star2 the inverse of igl.doublearea / 2; each a diagonal CSR matrix as ddgkit returns.
# setup checks the diagonal against ddgkit's (in ddgkit's edge order for star1): equal to
# 1e-4 relative (or 1e-4 of the median entry: cotan weights near 0) but at 0.1% of the
# entries at most. ddgkit mollifies a mesh with needle triangles
# (degenerate="mollify", its default: every edge length grows by the same tiny epsilon),
# which moves ogre's dual areas by about 3e-6 relative and its needles' 1 / area by up to
# 0.4%; libigl's 1 / area is inf at ogre's four zero-area faces.


def _check_diag(peer: np.ndarray, ours: np.ndarray, what: str) -> None:
    ok = np.isfinite(peer) & np.isfinite(ours)
    close = ok & np.isclose(peer, ours, rtol=1e-4, atol=1e-4 * np.median(np.abs(ours[ok])))
    bad = int((~close).sum())
    if bad > max(10, 1e-3 * ours.size):
        raise RuntimeError(f"{what}: {bad} of {ours.size} diagonal entries differ from ddgkit's")


def _igl_star1(V: np.ndarray, F: np.ndarray) -> tuple[Any, np.ndarray]:
    igl = lib("igl")
    _, uE, EMAP = igl.unique_edge_map(F)[:3]
    C = igl.cotmatrix_entries(V, F)  # column c: the half cotangent opposite corner c
    w = np.bincount(EMAP, weights=C.T.ravel(), minlength=uE.shape[0])
    return sp.diags_array(w, format="csr"), uE


def _igl_star_setup(which: str):
    def setup(c):
        igl = lib("igl")
        ours = ddg_fn(f"hodge{which}", "operators")(c.V, c.F).diagonal()
        if which == "0":
            def run():
                return igl.massmatrix(c.V, c.F, igl.MASSMATRIX_TYPE_VORONOI)

            _check_diag(run().diagonal(), ours, "star0")
        elif which == "1":
            def run():
                return _igl_star1(c.V, c.F)[0]

            D, uE = _igl_star1(c.V, c.F)
            j, _ = _edge_map(c, uE)
            w = np.empty_like(ours)
            w[j] = D.diagonal()
            _check_diag(w, ours, "star1")
        else:
            def run():
                return sp.diags_array(2.0 / igl.doublearea(c.V, c.F), format="csr")

            _check_diag(run().diagonal(), ours, "star2")
        return run

    return setup


OPS[-3].impls.append(Impl("igl", "igl.massmatrix(V, F, VORONOI)", _igl_star_setup("0")))
OPS[-2].impls.append(Impl("other", "igl.cotmatrix_entries + unique_edge_map + bincount",
                          _igl_star_setup("1")))
OPS[-1].impls.append(Impl("other", "sp.diags_array(2 / igl.doublearea(V, F))",
                          _igl_star_setup("2")))


# -- mesh file loading ----------------------------------------------------------------------------
# One row per (format, writer): the files ddgkit writes and files a peer writes (libigl's
# write_triangle_mesh, trimesh's export), since a reader can be fast on its own writer's
# layout only. Each peer is called its fastest documented way: trimesh.load(path,
# process=False) returns the file's one Trimesh directly, where force="mesh" (the suite's
# call until issue 30) or load_mesh goes through a Scene and Scene.to_mesh, 6-10x slower
# on a binary PLY; libigl's read_triangle_mesh and its format's own reader (readOBJ,
# readOFF, readSTL) are both timed, since neither is consistently faster.
#: key, label, extension, writer
READ_ROWS = [
    ("read_obj", "read mesh file (OBJ, written by ddgkit)", "obj", "ddgkit"),
    ("read_obj_igl", "read mesh file (OBJ, written by libigl)", "obj", "igl"),
    ("read_ply", "read mesh file (PLY, binary, written by ddgkit)", "ply", "ddgkit"),
    ("read_ply_trimesh", "read mesh file (PLY, binary float32 / int32, written by trimesh)",
     "ply", "trimesh"),
    ("read_ply_strips", "read mesh file (PLY, binary, triangle strips)", "ply", "strips"),
    ("read_off", "read mesh file (OFF, written by ddgkit)", "off", "ddgkit"),
    ("read_off_igl", "read mesh file (OFF, written by libigl)", "off", "igl"),
    ("read_stl", "read mesh file (STL, binary, written by ddgkit; 3 vertices per facet)", "stl",
     "ddgkit"),
    ("read_stl_igl", "read mesh file (STL, binary, written by libigl; 3 vertices per facet)",
     "stl", "igl"),
    ("read_stl_merge", "read mesh file (STL, binary, coincident vertices merged)", "stl",
     "ddgkit"),
]
_IGL_OWN = {"obj": "readOBJ", "off": "readOFF", "stl": "readSTL"}  # PLY: no readPLY binding


def _faces_match(F: np.ndarray, G: np.ndarray) -> bool:
    """Same oriented triangles, up to the order of the faces and a rotation of each."""

    def canon(T: np.ndarray) -> np.ndarray:
        T = np.asarray(T, dtype=np.int64)
        r = np.argmin(T, axis=1)
        T = np.take_along_axis(T, (r[:, None] + np.arange(3)) % 3, axis=1)
        return T[np.lexsort(T.T[::-1])]

    return F.shape == G.shape and np.array_equal(canon(F), canon(G))


def _read_file(c: Ctx, ext: str, writer: str) -> Path:
    p = c.file(ext, writer)
    if writer == "strips":  # check the strips once against libigl's reading of them
        key = f"strips.checked.{p}"
        if key not in c._cache:
            igl = lib("igl")
            if not _faces_match(c.F, igl.read_triangle_mesh(str(p))[1]):
                raise RuntimeError("the strip file does not hold the mesh's triangles")
            c._cache[key] = True
    return p


def _mk_read(ext: str, writer: str, which: str, merge: bool = False):
    def setup(c):
        p = _read_file(c, ext, writer)
        if which == "ddgkit":
            f = ddg_fn("read_mesh")
            if merge:
                return lambda: f(p, merge_vertices=True)
            return lambda: f(p)
        if which == "igl":
            f = peer_fn("igl", "read_triangle_mesh")
            if merge:
                g = peer_fn("igl", "remove_duplicate_vertices")

                def run():
                    V, F = f(str(p))
                    return g(V, F, 0.0)

                return run
            return lambda: f(str(p))
        if which == "igl-own":
            f = peer_fn("igl", _IGL_OWN[ext])
            return lambda: f(str(p))
        if which == "trimesh":
            tm = lib("trimesh")
            if merge:  # process=True (the default) merges vertices (rounded to 1e-8)
                return lambda: tm.load(str(p))
            return lambda: tm.load(str(p), process=False)
        if which == "trimesh-force":
            tm = lib("trimesh")
            return lambda: tm.load(str(p), process=False, force="mesh")
        if which == "potpourri3d":
            if writer == "strips":
                raise Skip("potpourri3d's PLY reader needs a face element (it raises "
                           "'could not find face vertex indices' on strips)")
            f = peer_fn("potpourri3d", "read_mesh")
            return lambda: f(str(p))
        if which == "gpytoolbox":
            f = peer_fn("gpytoolbox", "read_mesh")
            try:  # its C++ OBJ reader needs a locale this machine may lack
                f(str(Path(lib("ddgkit").spot_path())))
            except RuntimeError as exc:
                raise Skip(f"gpytoolbox C++ reader fails here: {exc}") from None
            return lambda: f(str(p))
        if which == "gpytoolbox-py":
            f = peer_fn("gpytoolbox", "read_mesh")
            return lambda: f(str(p), reader="Python")
        raise Skip(which)

    return setup


_READ_NOTES = {
    "read_stl_merge": "ddgkit.read_mesh(p, merge_vertices=True) (exact coordinates) vs "
                      "igl.read_triangle_mesh + igl.remove_duplicate_vertices(V, F, 0.0) and "
                      "trimesh.load(p) (process=True merges vertices rounded to 1e-8)",
    "read_ply_strips": "triangle strips written by the suite (_write_strips: greedy strips "
                       "with -1 restarts; no peer writes strips); libigl is the one peer that "
                       "reads them",
}

for _key, _label, _ext, _writer in READ_ROWS:
    _merge = _key.endswith("_merge")
    o = op(_key, _label, "op", note=_READ_NOTES.get(_key, ""))
    _impls = [("ddgkit", "ddgkit", "ddgkit")]
    if _merge:
        _impls += [("igl", "igl.read_triangle_mesh + remove_duplicate_vertices(V, F, 0)", "igl"),
                   ("trimesh", "trimesh.load(p)", "trimesh")]
    else:
        _impls.append(("igl", "igl.read_triangle_mesh(p)", "igl"))
        if _ext in _IGL_OWN:
            _impls.append(("igl", f"igl.{_IGL_OWN[_ext]}(p)", "igl-own"))
        if _writer != "strips":
            _impls.append(("trimesh", "trimesh.load(p, process=False)", "trimesh"))
            _impls.append(("potpourri3d", "pp3d.read_mesh(p)", "potpourri3d"))
        if _writer == "ddgkit" and _ext in ("obj", "ply"):
            _impls.append(("gpytoolbox", "gpytoolbox.read_mesh(p)", "gpytoolbox"))
        if _ext == "obj":
            _impls.append(("gpytoolbox", "gpytoolbox.read_mesh(p, reader='Python')",
                           "gpytoolbox-py"))
    for _lib, _lab, _which in _impls:
        o.impls.append(Impl(_lib, _lab, _mk_read(_ext, _writer, _which, _merge)))
    if _key in ("read_obj", "read_ply"):  # the call of the suite until issue 30, for reference
        o.impls.append(Impl("trimesh", "trimesh.load(p, process=False, force='mesh')",
                            _mk_read(_ext, _writer, "trimesh-force"), reference_only=True))


# -- half-edge construction -----------------------------------------------------------------------
o = op("halfedges", "half-edge / adjacency construction", "op",
       note="ddgkit.halfedges: twin, next, vertex, edge, face; gpytoolbox: halfedges + "
            "halfedge_edge_map (edges and twins); igl: triangle_triangle_adjacency (TT, TTi)")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("halfedges", "mesh")
    return lambda: f(c.F, n_vertices=c.n)


@impl(o, "gpytoolbox")
def _(c):
    he_fn = peer_fn("gpytoolbox", "halfedges")
    map_fn = peer_fn("gpytoolbox", "halfedge_edge_map")

    def run():
        he = he_fn(c.F)
        return he, map_fn(c.F)

    return run


@impl(o, "igl")
def _(c):
    f = peer_fn("igl", "triangle_triangle_adjacency")
    return lambda: f(c.F)


# -- implicit smoothing: factor and solve ---------------------------------------------------------
o = op("smooth_factor", "implicit smoothing: assemble + factor (A + dt W)", "op", heavy=True,
       note="peers: igl cotmatrix + voronoi massmatrix, then scipy splu (SuperLU, MMD_AT_PLUS_A) "
            "or cholespy (CHOLMOD). On ogre libigl's cotmatrix has 36 non-finite entries "
            "(needle triangles; ddgkit mollifies them), so SuperLU stops with 'exactly "
            "singular' there. ddgkit's solver object factorises with the CHOLMOD cholespy "
            "bundles, called directly (nested dissection, leaves of 2,000 vertices below "
            "100k unknowns; see benchmarks/README.md); backend='cvxopt' for reference")


@impl(o, "ddgkit")
def _(c):
    S = ddg_fn("ImplicitSmoothingSolver", "smoothing")
    return lambda: S(c.V, c.F, dt=c.dt)


@impl(o, "ddgkit", "ddgkit backend='cvxopt'", reference_only=True)
def _(c):
    S = ddg_fn("ImplicitSmoothingSolver", "smoothing")
    return lambda: S(c.V, c.F, dt=c.dt, backend="cvxopt")


def _igl_system(c):
    igl = lib("igl")
    L = igl.cotmatrix(c.V, c.F)
    M = igl.massmatrix(c.V, c.F, igl.MASSMATRIX_TYPE_VORONOI)
    return (M - c.dt * L).tocsc()


def _splu(K):
    import scipy.sparse.linalg as sla

    return sla.splu(K, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                    options={"SymmetricMode": True})


def _cholespy(K):
    ch = lib("cholespy")
    K = sp.csr_matrix(K)
    K.sort_indices()
    n = K.shape[0]
    return ch.CholeskySolverD(n, K.indptr.astype(np.int32), K.indices.astype(np.int32),
                              K.data, ch.MatrixType.CSR)


@impl(o, "igl", "igl+splu")
def _(c):
    lib("igl")
    return lambda: _splu(_igl_system(c))


@impl(o, "igl", "igl+cholespy")
def _(c):
    lib("cholespy")
    return lambda: _cholespy(_igl_system(c))


o = op("smooth_solve", "implicit smoothing: one step solve (3 columns)", "op", heavy=True,
       note="ddgkit's solver object takes the CHOLMOD cholespy bundles (the fastest solves; "
            "A u formed while copied into CHOLMOD's layout; see the factor row); "
            "backend='cvxopt' (a 2-3x faster factorisation, ddgkit's own solves) shown for "
            "reference, the choice of the one-off implicit_smoothing up to 100 steps")


@impl(o, "ddgkit")
def _(c):
    S = ddg_fn("ImplicitSmoothingSolver", "smoothing")
    s = S(c.V, c.F, dt=c.dt)
    return lambda: s.step(c.V)


@impl(o, "ddgkit", "ddgkit backend='cvxopt'", reference_only=True)
def _(c):
    S = ddg_fn("ImplicitSmoothingSolver", "smoothing")
    s = S(c.V, c.F, dt=c.dt, backend="cvxopt")
    return lambda: s.step(c.V)


@impl(o, "igl", "igl+splu")
def _(c):
    igl = lib("igl")
    lu = _splu(_igl_system(c))
    M = igl.massmatrix(c.V, c.F, igl.MASSMATRIX_TYPE_VORONOI)
    return lambda: lu.solve(M @ c.V)


@impl(o, "igl", "igl+cholespy")
def _(c):
    igl = lib("igl")
    solver = _cholespy(_igl_system(c))
    M = igl.massmatrix(c.V, c.F, igl.MASSMATRIX_TYPE_VORONOI)

    def run():
        b = np.ascontiguousarray(M @ c.V)
        x = np.zeros_like(b)
        solver.solve(b, x)
        return x

    return run


# -- 50 eigenpairs --------------------------------------------------------------------------------
K_EIG = 50
o = op("eigen50", f"{K_EIG} Laplacian eigenpairs (smallest)", "op", heavy=True,
       note="peers: scipy eigsh shift-invert (sigma=-1e-8) on igl's -L and voronoi M, with "
            "SuperLU (scipy default) or a cholespy OPinv; robust_laplacian matrices + eigsh. "
            "On ogre libigl's cotmatrix has non-finite entries (see the smoothing rows): "
            "SuperLU stops 'exactly singular' and ARPACK, fed NaNs by the cholespy route, "
            "cannot build its factorisation")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("laplacian_eigenpairs", "spectral")
    return lambda: f(c.V, c.F, K_EIG)


def _eigsh(W, M, opinv=None):
    from scipy.sparse.linalg import eigsh

    return eigsh(W, k=K_EIG, M=M, sigma=-1e-8, which="LM", OPinv=opinv)


@impl(o, "igl", "igl+eigsh(splu)")
def _(c):
    igl = lib("igl")

    def run():
        L = igl.cotmatrix(c.V, c.F)
        M = igl.massmatrix(c.V, c.F, igl.MASSMATRIX_TYPE_VORONOI)
        return _eigsh(-L, M)

    return run


@impl(o, "igl", "igl+eigsh(cholespy)")
def _(c):
    igl = lib("igl")
    lib("cholespy")
    from scipy.sparse.linalg import LinearOperator

    def run():
        L = igl.cotmatrix(c.V, c.F)
        M = igl.massmatrix(c.V, c.F, igl.MASSMATRIX_TYPE_VORONOI)
        W = -L
        solver = _cholespy(W + 1e-8 * M)

        def mv(b):
            b = np.ascontiguousarray(b, dtype=np.float64).reshape(-1)
            x = np.zeros_like(b)
            solver.solve(b, x)
            return x

        op_ = LinearOperator(W.shape, matvec=mv, dtype=np.float64)
        return _eigsh(W, M, op_)

    return run


@impl(o, "other", "robust_laplacian+eigsh(splu)")
def _(c):
    f = peer_fn("robust_laplacian", "mesh_laplacian")

    def run():
        L, M = f(c.V, c.F)
        return _eigsh(L, M)

    return run


# -- heat method ----------------------------------------------------------------------------------
o = op("heat_precompute", "heat-method geodesics: precompute", "assembly", heavy=True,
       note="defaults: ddgkit robust=True and pp3d use_robust=True (intrinsic Delaunay); "
            "igl is not robust; 'ddgkit robust=False' shown for reference. ddgkit's 'auto' "
            "backend is cvxopt (fast factorisation); backend='cholmod' (cholespy, 4x slower "
            "to factorise, 1.5x faster to solve) shown for reference")


@impl(o, "ddgkit")
def _(c):
    S = ddg_fn("HeatMethodDistanceSolver", "geodesics")
    return lambda: S(c.V, c.F)


@impl(o, "ddgkit", "ddgkit robust=False", reference_only=True)
def _(c):
    S = ddg_fn("HeatMethodDistanceSolver", "geodesics")
    return lambda: S(c.V, c.F, robust=False)


@impl(o, "ddgkit", "ddgkit backend='cholmod'", reference_only=True)
def _(c):
    S = ddg_fn("HeatMethodDistanceSolver", "geodesics")
    return lambda: S(c.V, c.F, backend="cholmod")


@impl(o, "potpourri3d")
def _(c):
    S = peer_fn("potpourri3d", "MeshHeatMethodDistanceSolver")
    return lambda: S(c.V, c.F)


@impl(o, "igl")
def _(c):
    igl = lib("igl")

    def run():
        data = igl.HeatGeodesicsData()
        igl.heat_geodesics_precompute(c.V, c.F, data)
        return data

    return run


o = op("heat_refined_precompute", "heat-method geodesics: precompute on the intrinsic "
       "Delaunay refinement", "plus50", heavy=True,
       note="target (issue 28, G3): ddgkit refine=True at most potpourri3d's robust precompute "
            "+ 50 %; refine=True is 0.61-0.81x potpourri3d's mean relative error "
            "(benchmarks/geodesic_accuracy.py --refined)")


@impl(o, "ddgkit")
def _(c):
    S = ddg_fn("HeatMethodDistanceSolver", "geodesics")
    return lambda: S(c.V, c.F, refine=True)


@impl(o, "ddgkit", "ddgkit refine=False", reference_only=True)
def _(c):
    S = ddg_fn("HeatMethodDistanceSolver", "geodesics")
    return lambda: S(c.V, c.F)


@impl(o, "potpourri3d")
def _(c):
    S = peer_fn("potpourri3d", "MeshHeatMethodDistanceSolver")
    return lambda: S(c.V, c.F, use_robust=True)


o = op("heat_query", "heat-method geodesics: one query", "op", heavy=True)


@impl(o, "ddgkit")
def _(c):
    S = ddg_fn("HeatMethodDistanceSolver", "geodesics")
    s = S(c.V, c.F)
    return lambda: s.distance([c.source])


@impl(o, "ddgkit", "ddgkit backend='cholmod'", reference_only=True)
def _(c):
    S = ddg_fn("HeatMethodDistanceSolver", "geodesics")
    s = S(c.V, c.F, backend="cholmod")
    return lambda: s.distance([c.source])


@impl(o, "potpourri3d")
def _(c):
    S = peer_fn("potpourri3d", "MeshHeatMethodDistanceSolver")
    s = S(c.V, c.F)
    return lambda: s.compute_distance(c.source)


@impl(o, "igl")
def _(c):
    igl = lib("igl")
    data = igl.HeatGeodesicsData()
    igl.heat_geodesics_precompute(c.V, c.F, data)
    g = np.array([c.source], dtype=np.int64)
    return lambda: igl.heat_geodesics_solve(data, g)


# -- fast marching --------------------------------------------------------------------------------
o = op("heat_oneoff", "heat-method geodesics: one-off (precompute + one query)", "op",
       heavy=True,
       note="ddgkit.heat_method_distance (its 'auto' backend is cvxopt here: two "
            "factorisations serve one solve each), potpourri3d.compute_distance, "
            "igl heat_geodesics_precompute + heat_geodesics_solve")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("heat_method_distance", "geodesics")
    return lambda: f(c.V, c.F, [c.source])


@impl(o, "potpourri3d")
def _(c):
    f = peer_fn("potpourri3d", "compute_distance")
    return lambda: f(c.V, c.F, c.source)


@impl(o, "igl")
def _(c):
    igl = lib("igl")
    g = np.array([c.source], dtype=np.int64)

    def run():
        data = igl.HeatGeodesicsData()
        igl.heat_geodesics_precompute(c.V, c.F, data)
        return igl.heat_geodesics_solve(data, g)

    return run


o = op("mcf", "mean-curvature flow: 3 steps, operators rebuilt every step", "op", heavy=True,
       note="dt = 1e-6 diag^2 (1/100 of the smoothing rows: a flow of 3 steps must not "
            "collapse the mesh); ddgkit.mean_curvature_flow (cotan; its 'auto' backend is "
            "cvxopt with the first step's ordering reused); peers: igl cotmatrix + voronoi "
            "massmatrix rebuilt, then splu or cholespy factor + solve, every step")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("mean_curvature_flow", "smoothing")
    return lambda: f(c.V, c.F, dt=1e-2 * c.dt, steps=3)


def _igl_flow(c, factor, solve):
    igl = lib("igl")

    def run():
        U = c.V
        for _ in range(3):
            L = igl.cotmatrix(U, c.F)
            M = igl.massmatrix(U, c.F, igl.MASSMATRIX_TYPE_VORONOI)
            U = solve(factor((M - 1e-2 * c.dt * L).tocsc()), np.ascontiguousarray(M @ U))
        return U

    return run


def _cholespy_solve(solver, b):
    x = np.zeros_like(b)
    solver.solve(b, x)
    return x


@impl(o, "igl", "igl+splu")
def _(c):
    return _igl_flow(c, _splu, lambda lu, b: lu.solve(b))


@impl(o, "igl", "igl+cholespy")
def _(c):
    lib("cholespy")
    return _igl_flow(c, _cholespy, _cholespy_solve)


o = op("fmm_query", "fast marching: one query (prebuilt solver)", "op",
       note="both libraries get the mesh with its non-manifold vertices split "
            "(igl.split_nonmanifold, untimed; ogre has three, where two fans of faces meet, "
            "and potpourri3d's fast marching raises 'handling of nonmanifold mesh not yet "
            "implemented' on them: the 'no peer' rows at 500k / 2M before issue 30), and the "
            "source is the middle vertex of its largest connected component (ogre has 44)")


@impl(o, "ddgkit")
def _(c):
    S = ddg_fn("FastMarchingDistanceSolver", "geodesics")
    V, F, src = c.manifold()
    s = S(V, F)
    return lambda: s.distance([src])


@impl(o, "potpourri3d")
def _(c):
    S = peer_fn("potpourri3d", "MeshFastMarchingDistanceSolver")
    V, F, src = c.manifold()
    s = S(V, F)
    return lambda: s.compute_distance([[(src, [])]])


o = op("fmm_oneshot", "fast marching: build solver + one query", "op",
       note="the mesh of the one-query row (non-manifold vertices split)")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("fast_marching_distance", "geodesics")
    V, F, src = c.manifold()
    return lambda: f(V, F, [src])


@impl(o, "potpourri3d")
def _(c):
    S = peer_fn("potpourri3d", "MeshFastMarchingDistanceSolver")
    V, F, src = c.manifold()
    return lambda: S(V, F).compute_distance([[(src, [])]])


# -- Dijkstra -------------------------------------------------------------------------------------
o = op("dijkstra", "Dijkstra (edge graph, one source)", "op",
       note="peer: igl.edges + edge lengths + scipy.sparse.csgraph.dijkstra (graph build included)")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("dijkstra_distance", "geodesics")
    return lambda: f(c.V, c.F, [c.source])


@impl(o, "other", "igl.edges+scipy.csgraph")
def _(c):
    igl = lib("igl")
    from scipy.sparse.csgraph import dijkstra

    def run():
        E = igl.edges(c.F)
        w = np.linalg.norm(c.V[E[:, 0]] - c.V[E[:, 1]], axis=1)
        G = sp.csr_array((w, (E[:, 0], E[:, 1])), shape=(c.n, c.n))
        return dijkstra(G, directed=False, indices=c.source)

    return run


# -- exact geodesics (reference only) -------------------------------------------------------------
o = op("exact", "exact polyhedral geodesics (window propagation), one source", "half",
       max_faces=600_000,
       note="target (issue 28, G1): at most 0.5x pygeodesic from 100k faces; one source, one "
            "call: both libraries' preprocessing (pygeodesic's mesh build, ddgkit's solver) "
            "inside the timing; igl.exact_geodesic for reference up to 150k faces")


@impl(o, "other", "pygeodesic")
def _(c):
    geo = lib("pygeodesic.geodesic")
    src = np.array([c.source], dtype=np.int32)
    # the targets are the vertices of the source's component: pygeodesic reports a garbage
    # best source for an unreachable vertex (ogre has 44 components), which overflows its
    # int32 array ("Python integer 4208639328 out of bounds for int32"); with every
    # reachable vertex as a target its propagation covers the component, as ddgkit's does
    lab = _component_labels(c.F, c.n)
    tgt = np.flatnonzero(lab == lab[c.source]).astype(np.int32)
    # one source, one call: the mesh structure is built inside the timing, as ddgkit's
    # exact_geodesic_distance builds its solver
    return lambda: geo.PyGeodesicAlgorithmExact(c.V, c.F).geodesicDistances(src, tgt)


@impl(o, "igl", "igl.exact_geodesic", reference_only=True, max_faces=150_000)
def _(c):
    igl = lib("igl")
    VS = np.array([c.source], dtype=np.int64)
    VT = np.arange(c.n, dtype=np.int64)
    return lambda: igl.exact_geodesic(c.V, c.F, VS=VS, VT=VT)


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("exact_geodesic_distance", "geodesics")
    return lambda: f(c.V, c.F, [c.source])


# -- vector heat method (issue 26, V2) ------------------------------------------------------------
#: the tangent-vector rows run on the mesh with its non-manifold vertices split, as the
#: fast-marching rows: both libraries refuse tangent spaces at ogre's three such vertices
_SPLIT_NOTE = ("; on the mesh with its non-manifold vertices split (igl.split_nonmanifold, "
               "untimed, as in the fast-marching rows)")

o = op("vheat_transport", "vector heat: precompute + one transport query", "op", heavy=True,
       note="ddgkit.vector_heat_transport (robust=False, 'auto' backend cvxopt: the complex "
            "A + tL factorised once) against pp3d.MeshVectorHeatSolver(V, F) "
            "constructed and queried (its precompute is lazy: the query builds and factorises). "
            "Both of pp3d's calls count and the ratio is against the faster (its default "
            "use_intrinsic_delaunay=True was the faster on every mesh measured, and it runs on "
            "ogre, where its plain cotan weights give NaN); ddgkit robust=True shown for "
            "reference" + _SPLIT_NOTE)


@impl(o, "ddgkit")
def _(c):
    V, F, src = c.manifold()
    f = ddg_fn("vector_heat_transport", "geodesics")
    return lambda: f(V, F, src, 1.0 + 0j)


@impl(o, "ddgkit", "ddgkit robust=True", reference_only=True)
def _(c):
    V, F, src = c.manifold()
    f = ddg_fn("vector_heat_transport", "geodesics")
    return lambda: f(V, F, src, 1.0 + 0j, robust=True)


@impl(o, "potpourri3d")
def _(c):
    V, F, src = c.manifold()
    S = peer_fn("potpourri3d", "MeshVectorHeatSolver")
    return lambda: S(V, F, use_intrinsic_delaunay=False).transport_tangent_vector(
        src, [1.0, 0.0])


@impl(o, "potpourri3d", "pp3d use_intrinsic_delaunay=True")
def _(c):
    V, F, src = c.manifold()
    S = peer_fn("potpourri3d", "MeshVectorHeatSolver")
    return lambda: S(V, F).transport_tangent_vector(src, [1.0, 0.0])


# -- signed heat method (issue 28, G2) -------------------------------------------------------------
def _edge_path(c: Ctx) -> list[int]:
    """An open vertex chain along edges: the shortest edge path from the source to the
    vertex farthest from it in x (the same chain for every library)."""

    def build() -> list[int]:
        import scipy.sparse as sps
        from scipy.sparse.csgraph import dijkstra

        E = np.concatenate([c.F[:, [0, 1]], c.F[:, [1, 2]], c.F[:, [2, 0]]])
        w = np.linalg.norm(c.V[E[:, 0]] - c.V[E[:, 1]], axis=1)
        G = sps.coo_array((w, (E[:, 0], E[:, 1])), shape=(c.n, c.n)).tocsr()
        dist, pred = dijkstra(G, directed=False, indices=c.source, return_predecessors=True)
        reach = np.isfinite(dist)
        far = int(np.flatnonzero(reach)[np.argmax(np.abs(c.V[reach, 0] - c.V[c.source, 0]))])
        path = [far]
        while path[-1] != c.source:
            path.append(int(pred[path[-1]]))
        return path[::-1]

    return c.cached("edge_path", build)


o = op("signed_heat", "signed heat: precompute + one signed distance to a curve", "op",
       heavy=True,
       note="ddgkit.signed_heat_distance(V, F, [chain]) against "
            "pp3d.MeshSignedHeatSolver(V, F).compute_distance([chain]) (defaults: "
            "level_set_constraint 'ZeroSet', no preserve_source_normals), both constructed "
            "and queried; the chain is the shortest edge path from the source vertex to the "
            "vertex farthest from it in x")


@impl(o, "ddgkit")
def _(c):
    f = ddg_fn("signed_heat_distance", "geodesics")
    chain = _edge_path(c)
    return lambda: f(c.V, c.F, [chain])


@impl(o, "potpourri3d")
def _(c):
    S = peer_fn("potpourri3d", "MeshSignedHeatSolver")
    chain = [[(int(v), []) for v in _edge_path(c)]]
    return lambda: S(c.V, c.F).compute_distance(chain)


o = op("vheat_logmap", "vector heat: precompute + one log map", "op", heavy=True,
       note="ddgkit.log_map (affine heat method, robust=False) against "
            "pp3d.MeshVectorHeatSolver(V, F).compute_log_map (strategy 'AffineLocal', its "
            "default), both without intrinsic Delaunay" + _SPLIT_NOTE)


@impl(o, "ddgkit")
def _(c):
    V, F, src = c.manifold()
    f = ddg_fn("log_map", "geodesics")
    return lambda: f(V, F, src)


@impl(o, "potpourri3d")
def _(c):
    V, F, src = c.manifold()
    S = peer_fn("potpourri3d", "MeshVectorHeatSolver")
    return lambda: S(V, F, use_intrinsic_delaunay=False).compute_log_map(src)


o = op("vheat_query", "vector heat: one transport query (solver prebuilt)", "op", heavy=True,
       note="after one warm-up query (pp3d factorises at its first query); both of pp3d's "
            "calls count (the ratio is against the faster)" + _SPLIT_NOTE)


@impl(o, "ddgkit")
def _(c):
    V, F, src = c.manifold()
    S = ddg_fn("VectorHeatSolver", "geodesics")
    s = S(V, F)
    s.transport(src, 1.0 + 0j)
    return lambda: s.transport(src, 1.0 + 0j)


@impl(o, "potpourri3d")
def _(c):
    V, F, src = c.manifold()
    S = peer_fn("potpourri3d", "MeshVectorHeatSolver")
    s = S(V, F, use_intrinsic_delaunay=False)
    s.transport_tangent_vector(src, [1.0, 0.0])
    return lambda: s.transport_tangent_vector(src, [1.0, 0.0])


@impl(o, "potpourri3d", "pp3d use_intrinsic_delaunay=True")
def _(c):
    V, F, src = c.manifold()
    S = peer_fn("potpourri3d", "MeshVectorHeatSolver")
    s = S(V, F)
    s.transport_tangent_vector(src, [1.0, 0.0])
    return lambda: s.transport_tangent_vector(src, [1.0, 0.0])


# -- geodesic tracing (issue 26, V3) ---------------------------------------------------------------
def _trace_start(c: Ctx) -> tuple[int, np.ndarray, np.ndarray]:
    """A face of the source vertex, its centroid and an in-plane direction of a third of the
    bounding-box diagonal (a path across a few hundred faces), on ``c.manifold()``."""
    V, F, src = c.manifold()
    f = int(np.flatnonzero((F == src).any(axis=1))[0])
    P = V[F[f]]
    e = P[1] - P[0]
    diag = float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))
    return f, np.full(3, 1.0 / 3.0), e / np.linalg.norm(e) * diag / 3.0


o = op("trace", "geodesic tracing: construct + one trace", "op",
       note="ddgkit.trace_geodesic(V, F, f, d, barycentric=b) against "
            "pp3d.GeodesicTracer(V, F).trace_geodesic_from_face(f, b, d); the path crosses "
            "a few hundred faces, so the construction dominates" + _SPLIT_NOTE)


@impl(o, "ddgkit")
def _(c):
    V, F, _ = c.manifold()
    f_, b, d = _trace_start(c)
    fn = ddg_fn("trace_geodesic", "geodesics")
    return lambda: fn(V, F, f_, d, barycentric=b)


@impl(o, "potpourri3d")
def _(c):
    V, F, _ = c.manifold()
    f_, b, d = _trace_start(c)
    S = peer_fn("potpourri3d", "GeodesicTracer")
    return lambda: S(V, F).trace_geodesic_from_face(f_, b, d)


# -- shortest paths by edge flips (issue 26, V4) ------------------------------------------------
def _flip_target(c: Ctx) -> int:
    """The vertex of ``c.manifold()`` farthest along edges from the source (a path across
    the whole mesh)."""
    def build() -> int:
        V, F, src = c.manifold()
        d = ddg_fn("dijkstra_distance", "geodesics")(V, F, src)
        return int(np.argmax(np.where(np.isfinite(d), d, -1.0)))
    return c.cached("flip_target", build)


o = op("flipout", "FlipOut shortest path: construct + one path", "op",
       note="ddgkit.EdgeFlipGeodesicSolver(V, F).path(src, far) against "
            "pp3d.EdgeFlipGeodesicSolver(V, F).find_geodesic_path(src, far); far is the "
            "vertex farthest from src along edges" + _SPLIT_NOTE)


@impl(o, "ddgkit")
def _(c):
    V, F, src = c.manifold()
    t = _flip_target(c)
    S = ddg_fn("EdgeFlipGeodesicSolver", "geodesics")
    return lambda: S(V, F).path(src, t)


@impl(o, "potpourri3d")
def _(c):
    V, F, src = c.manifold()
    t = _flip_target(c)
    S = peer_fn("potpourri3d", "EdgeFlipGeodesicSolver")
    return lambda: S(V, F).find_geodesic_path(src, t)


#: the timed call of every (op, implementation) whose label does not already say it, for the
#: "Calls" section of the report (V, F the mesh; p a file; src the source vertex)
CALLS: dict[tuple[str, str], str] = {
    ("cotan", "igl"): "igl.cotmatrix(V, F)",
    ("cotan", "potpourri3d"): "pp3d.cotan_laplacian(V, F)",
    ("cotan", "gpytoolbox"): "gpytoolbox.cotangent_laplacian(V, F)",
    ("robust_laplacian", "robust_laplacian"): "robust_laplacian.mesh_laplacian(V, F)",
    ("pointcloud_laplacian", "robust_laplacian"):
        "robust_laplacian.point_cloud_laplacian(P, mollify_factor=1e-5, n_neighbors=30)",
    ("pointcloud_heat_precompute", "potpourri3d"): "pp3d.PointCloudHeatSolver(P)",
    ("pointcloud_heat_query", "potpourri3d"): "s.compute_distance(0)",
    ("pointcloud_vheat_transport", "ddgkit"):
        "ddgkit.PointCloudHeatSolver(P).transport(0, 1 + 0j)",
    ("pointcloud_vheat_transport", "potpourri3d"):
        "pp3d.PointCloudHeatSolver(P).transport_tangent_vector(0, [1, 0])",
    ("pointcloud_vheat_query", "ddgkit"): "s.transport(0, 1 + 0j)",
    ("pointcloud_vheat_query", "potpourri3d"): "s.transport_tangent_vector(0, [1, 0])",
    ("pointcloud_vheat_logmap", "ddgkit"): "ddgkit.PointCloudHeatSolver(P).log_map(0)",
    ("pointcloud_vheat_logmap", "potpourri3d"): "pp3d.PointCloudHeatSolver(P).compute_log_map(0)",
    ("pointcloud_vheat_logmap_query", "ddgkit"): "s.log_map(0)",
    ("pointcloud_vheat_logmap_query", "potpourri3d"): "s.compute_log_map(0)",
    ("polygon_heat", "ddgkit"): "ddgkit.PolygonHeatSolver(P).distance([0])",
    ("polygon_heat", "potpourri3d"):
        "pp3d.PolygonMeshHeatSolver(V, quads).compute_distance(np.array([0]))",
    ("robust_laplacian", "igl.intrinsic_delaunay_cotmatrix"):
        "igl.intrinsic_delaunay_cotmatrix(V, F)",
    ("mass_voronoi", "igl"): "igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI)",
    ("mass_voronoi", "gpytoolbox"): "gpytoolbox.massmatrix(V, F, type='voronoi')",
    ("mass_barycentric", "igl"): "igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_BARYCENTRIC)",
    ("mass_barycentric", "gpytoolbox"): "gpytoolbox.massmatrix(V, F, type='barycentric')",
    ("mass_barycentric", "pp3d.vertex_areas"): "pp3d.vertex_areas(V, F)",
    ("angle_defect", "igl"): "igl.gaussian_curvature(V, F)",
    ("angle_defect", "trimesh"): "trimesh.Trimesh(V, F, process=False, validate=False)"
                                 ".vertex_defects",
    ("mean_curvature", "igl (L, M, N)"): "igl.cotmatrix, igl.massmatrix(VORONOI), "
                                         "igl.per_vertex_normals; H = (N . -L V / M) / 2",
    ("principal", "igl"): "igl.principal_curvature(V, F)",
    ("principal_jet", "igl"): "igl.principal_curvature(V, F)",
    ("principal_normal_cycle", "ddgkit principal_curvatures (cotan)"):
        "ddgkit.principal_curvatures(V, F) (method mean_gaussian, the default)",
    ("vertex_normals", "igl"): "igl.per_vertex_normals(V, F, "
                               "igl.PER_VERTEX_NORMALS_WEIGHTING_TYPE_AREA)",
    ("vertex_normals", "gpytoolbox"): "gpytoolbox.per_vertex_normals(V, F)",
    ("vertex_normals", "trimesh"): "trimesh.Trimesh(V, F, process=False, validate=False)"
                                   ".vertex_normals",
    ("dec_d0", "gpytoolbox"): "gpytoolbox.dec_d0(F, n=n)",
    ("dec_d0", "igl.edges + scipy CSR"): "E = igl.edges(F); sp.csr_array((tile([-1, 1], e), "
                                         "E.ravel(), arange(0, 2e + 1, 2)), shape=(e, n))",
    ("dec_d1", "gpytoolbox"): "gpytoolbox.dec_d1(F)",
    ("dec_d1", "igl.unique_edge_map + scipy CSR"):
        "E, uE, EMAP = igl.unique_edge_map(F)[:3]; sign = where(E[:, 0] == uE[EMAP, 0], 1, -1); "
        "sp.csr_array((sign, EMAP) by face, indptr arange(0, 3m + 1, 3))",
    ("dec_hodge0", "gpytoolbox"): "gpytoolbox.dec_h0(V, F) (barycentric dual)",
    ("dec_hodge1", "gpytoolbox"): "gpytoolbox.dec_h1(V, F)",
    ("dec_hodge2", "gpytoolbox"): "gpytoolbox.dec_h2(V, F)",
    ("dec_hodge1", "igl.cotmatrix_entries + unique_edge_map + bincount"):
        "sp.diags_array(bincount(EMAP, igl.cotmatrix_entries(V, F).T.ravel()), format='csr')",
    ("halfedges", "gpytoolbox"): "gpytoolbox.halfedges(F), gpytoolbox.halfedge_edge_map(F)",
    ("halfedges", "igl"): "igl.triangle_triangle_adjacency(F)",
    ("smooth_factor", "igl+splu"): "splu((M - dt L).tocsc(), permc_spec='MMD_AT_PLUS_A', "
                                   "diag_pivot_thresh=0, SymmetricMode) on igl's L, M",
    ("smooth_factor", "igl+cholespy"): "cholespy.CholeskySolverD(n, CSR of M - dt L) on "
                                       "igl's L, M",
    ("smooth_solve", "igl+splu"): "lu.solve(M @ V)",
    ("smooth_solve", "igl+cholespy"): "solver.solve(M @ V, x)",
    ("eigen50", "igl+eigsh(splu)"): "eigsh(-L, k=50, M=M, sigma=-1e-8) on igl's L, M",
    ("eigen50", "igl+eigsh(cholespy)"): "eigsh(-L, k=50, M=M, sigma=-1e-8, OPinv=cholespy "
                                        "factor of -L + 1e-8 M)",
    ("eigen50", "robust_laplacian+eigsh(splu)"): "eigsh(L, k=50, M=M, sigma=-1e-8) on "
                                                 "robust_laplacian.mesh_laplacian(V, F)",
    ("heat_precompute", "potpourri3d"): "pp3d.MeshHeatMethodDistanceSolver(V, F)",
    ("heat_refined_precompute", "potpourri3d"):
        "pp3d.MeshHeatMethodDistanceSolver(V, F, use_robust=True)",
    ("heat_precompute", "igl"): "igl.heat_geodesics_precompute(V, F, igl.HeatGeodesicsData())",
    ("heat_query", "potpourri3d"): "solver.compute_distance(src)",
    ("heat_query", "igl"): "igl.heat_geodesics_solve(data, [src])",
    ("heat_oneoff", "potpourri3d"): "pp3d.compute_distance(V, F, src)",
    ("heat_oneoff", "igl"): "igl.heat_geodesics_precompute + heat_geodesics_solve",
    ("vheat_transport", "potpourri3d"): "pp3d.MeshVectorHeatSolver(V, F, "
                                        "use_intrinsic_delaunay=False)"
                                        ".transport_tangent_vector(src, [1, 0])",
    ("vheat_transport", "pp3d use_intrinsic_delaunay=True"):
        "pp3d.MeshVectorHeatSolver(V, F).transport_tangent_vector(src, [1, 0])",
    ("signed_heat", "potpourri3d"): "pp3d.MeshSignedHeatSolver(V, F)"
                                    ".compute_distance([[(v, []) for v in chain]])",
    ("vheat_logmap", "potpourri3d"): "pp3d.MeshVectorHeatSolver(V, F, "
                                     "use_intrinsic_delaunay=False).compute_log_map(src)",
    ("vheat_query", "potpourri3d"): "solver.transport_tangent_vector(src, [1, 0]) (solver = "
        "pp3d.MeshVectorHeatSolver(V, F, use_intrinsic_delaunay=False))",
    ("vheat_query", "pp3d use_intrinsic_delaunay=True"):
        "solver.transport_tangent_vector(src, [1, 0]) (solver = pp3d.MeshVectorHeatSolver(V, F))",
    ("trace", "potpourri3d"): "pp3d.GeodesicTracer(V, F).trace_geodesic_from_face(f, b, d)",
    ("flipout", "potpourri3d"): "pp3d.EdgeFlipGeodesicSolver(V, F).find_geodesic_path(src, far)",
    ("mcf", "igl+splu"): "3 x (igl.cotmatrix, igl.massmatrix, splu, solve)",
    ("mcf", "igl+cholespy"): "3 x (igl.cotmatrix, igl.massmatrix, cholespy factor, solve)",
    ("fmm_query", "potpourri3d"): "pp3d.MeshFastMarchingDistanceSolver(V, F)"
                                  ".compute_distance([[(src, [])]]) (solver prebuilt)",
    ("fmm_oneshot", "potpourri3d"): "pp3d.MeshFastMarchingDistanceSolver(V, F)"
                                    ".compute_distance([[(src, [])]])",
    ("dijkstra", "igl.edges+scipy.csgraph"): "E = igl.edges(F); csgraph.dijkstra(csr of edge "
                                             "lengths, directed=False, indices=src)",
    ("exact", "pygeodesic"): "PyGeodesicAlgorithmExact(V, F).geodesicDistances([src], T) "
                             "(T = every vertex of the source's component; construction "
                             "included, as ddgkit's)",
    ("exact", "igl.exact_geodesic"): "igl.exact_geodesic(V, F, VS=[src], VT=all)",
    ("exact", "ddgkit"): "ddgkit.exact_geodesic_distance(V, F, [src]) (preprocessing included)",
}


# --------------------------------------------------------------------------- measurement


def _status() -> dict[str, int]:
    out = {}
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(("VmRSS:", "VmHWM:")):
                    k, v = line.split(":")
                    out[k] = int(v.split()[0]) * 1024
    except OSError:
        pass
    return out


def _reset_hwm() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


try:
    import ctypes

    _LIBC = ctypes.CDLL("libc.so.6")
    _LIBC.malloc_trim.argtypes = [ctypes.c_size_t]
except (OSError, AttributeError):  # not glibc
    _LIBC = None


def _trim() -> None:
    """Give freed heap pages back to the OS, so the next call's peak shows in RSS."""
    if _LIBC is not None:
        _LIBC.malloc_trim(0)


def _timed_call(fn: Callable[[], Any]) -> tuple[float, int | None]:
    """One call: wall time and peak-RSS increase (None where /proc is unavailable)."""
    gc.collect()
    _trim()
    ok = _reset_hwm()
    before = _status().get("VmRSS", 0)
    t0 = time.perf_counter()
    out = fn()
    dt = time.perf_counter() - t0
    after = _status()
    del out
    rss = max(0, after["VmHWM"] - before) if ok and "VmHWM" in after else None
    return dt, rss


def measure_all(fns: dict[str, Callable[[], Any]], repeats: int, min_repeats: int,
                budget: float, trace: bool, min_time: float = 0.0,
                max_repeats: int = 100) -> dict[str, dict[str, Any]]:
    """Time every implementation of one operation, interleaved.

    First calls are made one after the other; the warm repeats then go round
    robin (A, B, C, A, B, C, ...), so a change in the machine's load during
    the op hits every library alike and the ratios stay fair on a shared
    machine; a library with fewer repeats than another has them spread evenly
    over the rounds. A library whose first call is slow gets fewer repeats (the warm
    repeats stay inside ``budget`` seconds, at least ``min_repeats``); one
    whose first call alone exceeds ``budget`` keeps that call as its only
    sample (``single_call``). A fast one gets more: as many as its first call
    says fill ``min_time`` seconds, at most ``max_repeats`` (see the module
    notes).
    """
    state: dict[str, dict[str, Any]] = {}
    for k, fn in fns.items():
        try:
            first, rss = _timed_call(fn)
        except Exception as exc:  # a broken call must not stop the run
            state[k] = {"error": f"{type(exc).__name__}: {str(exc)[:200]}",
                        "traceback": traceback.format_exc(limit=4)}
            continue
        n_rep = repeats
        if first * repeats > budget:
            n_rep = max(min_repeats, int(budget / max(first, 1e-9)))
        elif first * repeats < min_time:  # the first call is the slowest: an underestimate
            n_rep = max(repeats, min(max_repeats, int(min_time / max(first, 1e-9))))
        single = first > budget
        state[k] = {"first": first, "n_rep": 0 if single else n_rep, "single": single,
                    "times": [first] if single else [],
                    "rss": [rss] if single and rss and not getattr(fn, "in_worker", False) else []}
    rounds = max([v.get("n_rep", 0) for v in state.values()] + [0])
    for r in range(rounds):
        for k, fn in fns.items():
            st = state[k]
            # a pair with fewer repeats than ``rounds`` spreads them evenly over the
            # rounds (interleaved with the others all along, not only at the start)
            k_ = st.get("n_rep", 0)
            if "error" in st or (r + 1) * k_ // rounds == r * k_ // rounds:
                continue
            try:
                gc.collect()
                t0 = time.perf_counter()
                res = fn()
                dt = time.perf_counter() - t0
                del res
            except Exception as exc:
                st["error"] = f"{type(exc).__name__}: {str(exc)[:200]}"
                continue
            st["times"].append(dt)
    out: dict[str, dict[str, Any]] = {}
    for k, fn in fns.items():
        st = state[k]
        if "error" in st or not st["times"]:
            out[k] = {"error": st.get("error", "no timing"), "traceback": st.get("traceback")}
            continue
        worker = getattr(fn, "in_worker", False)  # its memory is another process's
        if not st["single"] and not worker:  # the resident-set peak, in a call of its own
            try:
                _, rss = _timed_call(fn)
            except Exception:  # it worked n_rep times; a memory figure is not worth a failure
                rss = None
            if rss is not None:
                st["rss"].append(rss)
        py_peak = None
        if trace and st["first"] < 5.0 and not worker:
            gc.collect()
            tracemalloc.start()
            res = fn()
            py_peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
            del res
        t = np.array(st["times"])
        out[k] = {
            "first": st["first"],
            "times": st["times"],
            "median": float(np.median(t)),
            "q1": float(np.percentile(t, 25)),
            "q3": float(np.percentile(t, 75)),
            "min": float(t.min()),
            "max": float(t.max()),
            "repeats": len(st["times"]),
            "single_call": st["single"],
            "rss_peak_mb": (max(st["rss"]) / 2**20) if st["rss"] else None,
            "py_peak_mb": (py_peak / 2**20) if py_peak is not None else None,
        }
    return out


# --------------------------------------------------------------------------- machine / imports


def _version(dist: str) -> str | None:
    try:
        return md.version(dist)
    except md.PackageNotFoundError:
        return None


PEER_DISTS = {
    "igl": "libigl", "potpourri3d": "potpourri3d", "robust_laplacian": "robust-laplacian",
    "gpytoolbox": "gpytoolbox", "trimesh": "trimesh", "pygeodesic.geodesic": "pygeodesic",
    "cholespy": "cholespy", "cvxopt": "cvxopt", "numba": "numba",
}


def machine_info() -> dict[str, Any]:
    cpu = platform.processor()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "cpu": cpu,
        "cores": os.cpu_count(),
        "affinity": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "loadavg_at_start": load,
        "platform": platform.platform(),
        "python": sys.version.split()[0],
        "executable": sys.executable,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "ddgkit": _version("ddgkit"),
        "peers": {d: _version(d) for d in PEER_DISTS.values()},
        "env_threads": {k: os.environ.get(k) for k in
                        ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")},
        "nice": os.nice(0),
    }


def import_times(n: int = 3) -> dict[str, Any]:
    code = ("import time, sys; t = time.perf_counter(); import {m}; "
            "print(time.perf_counter() - t)")
    out = {}
    for m in ["ddgkit", "igl", "potpourri3d", "robust_laplacian", "gpytoolbox", "trimesh",
              "pygeodesic.geodesic"]:
        ts = []
        for _ in range(n):
            r = subprocess.run([sys.executable, "-W", "ignore", "-c", code.format(m=m)],
                               capture_output=True, text=True)
            if r.returncode != 0:
                ts = None
                break
            ts.append(float(r.stdout.strip().splitlines()[-1]))
        out[m] = {"median": float(np.median(ts)), "times": ts} if ts else {"error": "import failed"}
    return out


def jit_first_call() -> dict[str, Any]:
    """ddgkit fast marching first call: empty numba cache (compile) and warm cache."""
    code = (
        "import time, numpy as np, ddgkit as ddg\n"
        "from ddgkit.geodesics import fast_marching_distance as f\n"
        "V, F = ddg.icosphere(1.0, 3)\n"
        "t = time.perf_counter(); f(V, F, [0]); a = time.perf_counter() - t\n"
        "t = time.perf_counter(); f(V, F, [0]); b = time.perf_counter() - t\n"
        "print(a, b)\n"
    )
    out: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ, NUMBA_CACHE_DIR=d)
        for label in ("compile (empty numba cache)", "cache load (warm numba cache)"):
            r = subprocess.run([sys.executable, "-W", "ignore", "-c", code], env=env,
                               capture_output=True, text=True)
            if r.returncode != 0:
                out[label] = {"error": r.stderr.strip().splitlines()[-1:]}
                continue
            a, b = map(float, r.stdout.split()[-2:])
            out[label] = {"first_call": a, "second_call": b}
    try:
        import numba  # noqa: F401

        out["numba"] = _version("numba")
    except ImportError:
        out["numba"] = None
    return out


# --------------------------------------------------------------------------- report


COLUMNS = ["ddgkit", "igl", "potpourri3d", "gpytoolbox", "trimesh", "other"]


def fmt_t(t: float | None) -> str:
    if t is None:
        return "—"
    if t >= 10:
        return f"{t:.1f} s"
    if t >= 1:
        return f"{t:.2f} s"
    if t >= 0.01:
        return f"{t * 1e3:.0f} ms"
    return f"{t * 1e3:.1f} ms"


def growth(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Fit log t = a + p log m per (op, impl) over the meshes measured (>= 2)."""
    by: dict[tuple[str, str], list[tuple[int, float]]] = {}
    for r in rows:
        for label, res in r["results"].items():
            if "median" in res:
                by.setdefault((r["op"], label), []).append((r["faces"], res["median"]))
    out = []
    for (opk, label), pts in by.items():
        pts = sorted(pts)
        if len(pts) < 2 or pts[-1][0] < 1.5 * pts[0][0]:
            continue
        x = np.log([p[0] for p in pts])
        y = np.log([max(p[1], 1e-6) for p in pts])
        p = float(np.polyfit(x, y, 1)[0])
        out.append({"op": opk, "impl": label, "exponent": p, "points": pts})
    return out


def write_report(outdir: Path, data: dict[str, Any]) -> None:
    outdir.mkdir(parents=True, exist_ok=True)
    rank = {o_.key: i for i, o_ in enumerate(OPS)}  # by size, then op (merged rows in place)
    data = {**data, "rows": sorted(data["rows"], key=lambda r: (r["faces"], rank.get(r["op"], 99)))}
    (outdir / "benchmarks.json").write_text(json.dumps(data, indent=1, default=str))
    mi = data["machine"]
    L = []
    L.append("# ddgkit benchmarks against peer libraries\n")
    L.append(f"Generated by `benchmarks/run.py` on {mi['date']}; raw timings, spread and memory "
             "in `benchmarks.json`.\n")
    peers = ", ".join(f"{k} {v}" for k, v in mi["peers"].items() if v)
    L.append(f"Machine: {mi['cpu']}, {mi['cores']} cores ({mi['affinity']} usable), "
             f"load average at start {mi['loadavg_at_start']}, Python {mi['python']}, "
             f"numpy {mi['numpy']}, scipy {mi['scipy']}, ddgkit {mi['ddgkit']}; {peers}.\n")
    L.append(f"Settings: {data['settings']}\n")
    def pairs(st: dict[str, Any]) -> set[tuple[str, str]]:
        ops = st["ops"].split(",") if st.get("ops") else [o_.key for o_ in OPS]
        return {(m, k) for m in st["meshes"] for k in ops}

    runs = [(mg["machine"]["date"], pairs(mg["settings"])) for mg in data.get("merged", [])]
    runs.append((data["machine"]["date"], pairs(data["settings"])))
    for mg in data.get("merged", []):
        st = mg["settings"]
        date = mg["machine"]["date"]
        later = set().union(*[p for d, p in runs if d > date])
        if pairs(st) <= later:  # every row of that run was measured again since
            continue
        if date < data["machine"]["date"]:  # rows kept from an older run
            L.append(f"Kept from the run of {mg['machine']['date']}: meshes {st['meshes']}, ops "
                     f"{st.get('ops') or 'all'}; the run above did not measure those rows "
                     "again.\n")
            continue
        alone = (" (`--one-at-a-time`: each library set up, timed and dropped in turn, not "
                 "interleaved, as their solvers do not fit in memory together)"
                 if st.get("one_at_a_time") else "")
        L.append(f"Re-run and merged (`--merge`) on {mg['machine']['date']}: meshes "
                 f"{st['meshes']}, ops {st.get('ops') or 'all'}{alone}; those rows replace or "
                 "add to the first run's.\n")
    L.append("Cells: warm median over the repeats (first call excluded; repeats interleaved "
             "across libraries). Ratio = ddgkit median / fastest peer's median (the pass/fail "
             "figure); ratio of minima = the same with each side's fastest repeat, a check on "
             "load noise; target (issue 7, meshes >= 100k faces) 0.5 for matrix assembly and the "
             "heat-method precompute, 1.0 otherwise. `pass`/`FAIL` only where a target applies "
             "and a peer was measured; reference variants (in *italics*) are not candidates for "
             "the fastest peer.\n")
    L.append("| operation | mesh | faces | ddgkit | igl | potpourri3d | gpytoolbox | trimesh | "
             "other | ratio | ratio of minima | target | result |")
    L.append("|---|---|---:|---:|---|---|---|---|---|---:|---:|---:|---|")
    for r in data["rows"]:
        cells = {c: [] for c in COLUMNS}
        for label, res in r["results"].items():
            col = res["library"]
            many = len([1 for x in r["results"].values() if x["library"] == col]) > 1
            if "median" in res:
                txt = fmt_t(res["median"])
            elif "skip" in res:
                txt = "skip"
            else:
                txt = "error"
            if many or label != col:
                txt = f"{label}: {txt}"
            if res.get("reference_only"):
                txt = f"*{txt}*"
            cells[col].append(txt)
        ratio = r.get("ratio")
        tgt = r.get("target")
        res_s = r.get("result", "")
        L.append(
            f"| {r['label']} | {r['mesh']} | {r['faces']:,} | "
            + " | ".join("<br>".join(cells[c]) if cells[c] else "" for c in COLUMNS)
            + f" | {'' if ratio is None else f'{ratio:.2f}'} | "
            f"{'' if r.get('ratio_min') is None else format(r['ratio_min'], '.2f')} | "
            f"{'' if tgt is None else tgt} "
            f"| {res_s} |"
        )
    L.append("")
    # summary
    applicable = [r for r in data["rows"] if r.get("result") in ("pass", "FAIL")]
    n_pass = sum(r["result"] == "pass" for r in applicable)
    L.append(f"**Targets: {n_pass} of {len(applicable)} applicable rows pass.**\n")
    fails = [r for r in applicable if r["result"] == "FAIL"]
    if fails:
        L.append("Misses (ratio against the target):\n")
        for r in fails:
            L.append(f"- {r['label']} on {r['mesh']} ({r['faces']:,} faces): ratio "
                     f"{r['ratio']:.2f} vs target {r['target']} (fastest peer: {r['fastest']})")
        L.append("")
    # growth
    L.append("## Time growth with mesh size\n")
    L.append("Exponent p of a least-squares fit `time ~ faces^p` over the meshes measured "
             "(1 = linear; n log n over this range fits as about 1.05-1.1).\n")
    L.append("| operation | implementation | p | time at smallest / largest mesh |")
    L.append("|---|---|---:|---|")
    for g in data["growth"]:
        a, b = g["points"][0], g["points"][-1]
        L.append(f"| {g['op']} | {g['impl']} | {g['exponent']:.2f} | {fmt_t(a[1])} at {a[0]:,} / "
                 f"{fmt_t(b[1])} at {b[0]:,} |")
    L.append("")
    # memory for ddgkit vs fastest
    L.append("## Memory (largest mesh each operation ran on)\n")
    L.append("`rss` = peak resident set during an extra (untimed) warm call minus the resident "
             "set before it "
             "(sees C++ allocations); `py` = tracemalloc peak (NumPy/Python allocations only; "
             "not measured for calls over 5 s). MB.\n")
    L.append("| operation | mesh | implementation | rss peak | py peak |")
    L.append("|---|---|---|---:|---:|")
    largest: dict[str, dict[str, Any]] = {}
    for r in data["rows"]:
        if r["op"] not in largest or r["faces"] > largest[r["op"]]["faces"]:
            largest[r["op"]] = r
    for r in largest.values():
        for label, res in r["results"].items():
            if "median" in res:
                rs = "—" if res["rss_peak_mb"] is None else f"{res['rss_peak_mb']:.0f}"
                pyp = "—" if res["py_peak_mb"] is None else f"{res['py_peak_mb']:.0f}"
                L.append(f"| {r['label']} | {r['mesh']} | {label} | {rs} | {pyp} |")
    L.append("")
    # import and first call
    L.append("## Import time and first calls\n")
    L.append("Import (fresh interpreter, median of 3):\n")
    L.append("| module | import time |")
    L.append("|---|---:|")
    for m, v in data.get("imports", {}).items():
        L.append(f"| {m} | {fmt_t(v.get('median')) if 'median' in v else v.get('error')} |")
    L.append("")
    jit = data.get("jit", {})
    if jit:
        L.append(f"ddgkit fast marching on a 1,280-face icosphere in a fresh process "
                 f"(numba {jit.get('numba')}):\n")
        for k, v in jit.items():
            if isinstance(v, dict) and "first_call" in v:
                L.append(f"- {k}: first call {fmt_t(v['first_call'])}, second call "
                         f"{fmt_t(v['second_call'])}")
            elif isinstance(v, dict):
                L.append(f"- {k}: error {v.get('error')}")
        L.append("")
    L.append("First call vs warm median, where the first call was more than 1.5x the median and "
             "50 ms slower (JIT compile, cache load, lazy imports, cold file cache):\n")
    L.append("| operation | mesh | implementation | first call | warm median |")
    L.append("|---|---|---|---:|---:|")
    for r in data["rows"]:
        for label, res in r["results"].items():
            if "median" in res and res["first"] > 1.5 * res["median"] and \
                    res["first"] - res["median"] > 0.05:
                L.append(f"| {r['label']} | {r['mesh']} | {label} | {fmt_t(res['first'])} | "
                         f"{fmt_t(res['median'])} |")
    L.append("")
    # skipped
    L.append("## Skipped and errors\n")
    seen = set()
    for r in data["rows"]:
        for label, res in r["results"].items():
            msg = res.get("skip") or res.get("error")
            if msg and (r["op"], label, msg) not in seen:
                seen.add((r["op"], label, msg))
                L.append(f"- {r['label']} / {label}: {'skipped' if 'skip' in res else 'error'}: "
                         f"{msg}")
    for s in dict.fromkeys(data.get("skipped_ops", [])):
        L.append(f"- {s}")
    L.append("")
    L.append("## Calls\n")
    L.append("The timed call of every peer (ddgkit: the function of the same name with its "
             "defaults unless the label says otherwise). Rows merged from an earlier run "
             "were measured with the calls of that run.\n")
    L.append("| operation | implementation | call |")
    L.append("|---|---|---|")
    for o_ in OPS:
        for im in o_.impls:
            if im.library == "ddgkit":
                continue
            call = CALLS.get((o_.key, im.label), im.label)
            L.append(f"| {o_.label} | {im.label} | `{call}` |")
    L.append("")
    L.append("## Notes per operation\n")
    for o_ in OPS:
        if o_.note:
            L.append(f"- {o_.label}: {o_.note}")
    L.append("")
    (outdir / "benchmarks.md").write_text("\n".join(L))


# --------------------------------------------------------------------------- main


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="100k,500k,2m",
                    help="comma-separated face counts (100k, 500k, 2m), mesh names "
                         "(ogre@1) or mesh files anywhere (path/to/x.ply, path/to/x.off@1 "
                         "subdivided once; any format ddgkit.read_mesh reads); default "
                         "%(default)s")
    ap.add_argument("--repeats", type=int, default=5, help="warm repeats (default %(default)s)")
    ap.add_argument("--min-repeats", type=int, default=3)
    ap.add_argument("--min-time", type=float, default=1.0,
                    help="seconds of warm repeats a fast pair gets at least (more repeats than "
                         "--repeats, up to --max-repeats); default %(default)s")
    ap.add_argument("--max-repeats", type=int, default=100)
    ap.add_argument("--budget", type=float, default=30.0,
                    help="seconds of warm repeats per (op, library, mesh) before cutting "
                         "the repeat count (default %(default)s)")
    ap.add_argument("--one-at-a-time", action="store_true",
                    help="set up, time and drop each library in turn instead of interleaving "
                         "their repeats: for rows where two libraries' solvers do not fit in "
                         "memory together (the 2M-point rows: potpourri3d's point-cloud heat "
                         "solver peaks at 19.9 GB, ddgkit's at 6.7 GB, on a 24 GiB machine)")
    ap.add_argument("--heavy-max-faces", type=float, default=2_100_000,
                    help="largest mesh for the slow solver ops (factorisations, eigenpairs, "
                         "heat method, igl principal curvature); default %(default)s, every "
                         "size of issue 7 (the 2M-face rows of these ops add about 25 minutes)")
    ap.add_argument("--max-call", type=float, default=60.0,
                    help="skip a library on a larger mesh when its time on a smaller one, "
                         "scaled linearly, predicts more than this many seconds per call "
                         "(default %(default)s)")
    ap.add_argument("--ops", default=None, help="comma-separated op keys (default: all): "
                    + ",".join(o.key for o in OPS))
    ap.add_argument("--quick", action="store_true",
                    help="smoke run: 100k faces only, 2 repeats, no exact geodesics, "
                         "no import/JIT subprocesses")
    ap.add_argument("--no-trace", action="store_true", help="skip the tracemalloc call")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results"))
    ap.add_argument("--report-only", action="store_true",
                    help="rewrite <out>/benchmarks.md from <out>/benchmarks.json, run nothing")
    ap.add_argument("--merge", action="store_true",
                    help="update <out>/benchmarks.json: rows of the (op, mesh) pairs run now "
                         "replace the old ones, the rest are kept (re-run a subset)")
    args = ap.parse_args(argv)

    if args.report_only:
        data = json.loads((Path(args.out) / "benchmarks.json").read_text())
        data["growth"] = growth(data["rows"])
        write_report(Path(args.out), data)
        print(f"rewrote {Path(args.out) / 'benchmarks.md'}")
        return 0
    if args.quick:
        args.sizes = "100k" if args.sizes == "100k,500k,2m" else args.sizes
        args.repeats = min(args.repeats, 2)
        args.min_repeats = 1
        args.budget = min(args.budget, 5.0)
        args.min_time = min(args.min_time, 0.2)
    want_ops = None if args.ops is None else set(args.ops.split(","))
    if want_ops:
        unknown = want_ops - {o.key for o in OPS}
        if unknown:
            ap.error(f"unknown ops {sorted(unknown)}")
    meshes = []
    for tok in args.sizes.split(","):
        try:
            name = _meshes.resolve(tok)
        except ValueError as exc:
            ap.error(str(exc))
        if name not in meshes:
            meshes.append(name)

    data: dict[str, Any] = {"machine": machine_info(), "settings": {
        "sizes": args.sizes, "meshes": meshes, "repeats": args.repeats,
        "min_repeats": args.min_repeats, "budget_s": args.budget,
        "min_time_s": args.min_time, "max_repeats": args.max_repeats,
        "heavy_max_faces": args.heavy_max_faces, "max_call_s": args.max_call,
        "quick": args.quick, "ops": args.ops, "one_at_a_time": args.one_at_a_time},
        "rows": [],
        "skipped_ops": []}
    print(f"machine: {data['machine']['cpu']}, {data['machine']['cores']} cores; "
          f"meshes {meshes}", flush=True)
    if not args.quick and not args.merge:
        print("import times ...", flush=True)
        data["imports"] = import_times()
        print("numba first call ...", flush=True)
        data["jit"] = jit_first_call()

    outdir = Path(args.out)
    old_rows: list[dict[str, Any]] = []
    if args.merge and (outdir / "benchmarks.json").exists():
        old = json.loads((outdir / "benchmarks.json").read_text())
        old_rows = old["rows"]
        data["skipped_ops"] = old.get("skipped_ops", [])  # pairs run now drop theirs below
        data["merged"] = old.get("merged", []) + [{"settings": data["settings"],
                                                   "machine": data["machine"]}]
        data["machine"] = old["machine"]
        data["settings"] = old["settings"]
        for k in ("imports", "jit"):
            if k in old and k not in data:
                data[k] = old[k]

    def merged_rows() -> list[dict[str, Any]]:
        if not old_rows:
            return data["rows"]
        new = {(r["op"], r["mesh"]): r for r in data["rows"]}
        out = [new.pop((r["op"], r["mesh"]), r) for r in old_rows]
        out += list(new.values())
        # an op skipped now (a merge with a lower --heavy-max-faces) or before but
        # measured in the table is not listed as skipped
        have = tuple(f"{r['label']} on {r['mesh']} (" for r in out)
        data["skipped_ops"] = [s for s in data["skipped_ops"] if not s.startswith(have)]
        return out

    last_seen: dict[tuple[str, str], tuple[int, float]] = {}
    with tempfile.TemporaryDirectory(prefix="ddgkit-bench-") as tmp:
        for mname in meshes:
            t0 = time.perf_counter()
            V, F = _meshes.load(mname)
            print(f"\n== {mname}: {V.shape[0]:,} vertices, {F.shape[0]:,} faces "
                  f"(loaded in {time.perf_counter() - t0:.1f} s)", flush=True)
            ctx = Ctx(mname, V, F, Path(tmp))
            for o_ in OPS:
                if want_ops and o_.key not in want_ops:
                    continue
                if args.quick and o_.kind == "reference":
                    continue
                limit = o_.max_faces
                if o_.heavy:
                    limit = min(limit or math.inf, args.heavy_max_faces)
                if limit is not None and ctx.m > limit:
                    data["skipped_ops"].append(f"{o_.label} on {mname} ({ctx.m:,} faces): over "
                                               f"the {int(limit):,}-face limit for this op")
                    continue
                row = {"op": o_.key, "label": o_.label, "mesh": mname, "faces": ctx.m,
                       "loadavg": os.getloadavg()[0],
                       "vertices": ctx.n, "kind": o_.kind, "target": None, "results": {}}
                fns: dict[str, Callable[[], Any]] = {}
                measured: dict[str, dict[str, Any]] = {}
                for im in o_.impls:
                    res: dict[str, Any] = {"library": im.library,
                                           "reference_only": im.reference_only}
                    row["results"][im.label] = res
                    if im.max_faces is not None and ctx.m > im.max_faces:
                        res["skip"] = f"not run above {im.max_faces:,} faces (see the op's note)"
                        continue
                    prev = last_seen.get((o_.key, im.label))
                    if prev is not None:
                        predicted = prev[1] * ctx.m / prev[0]  # linear extrapolation
                        if predicted > args.max_call:
                            res["skip"] = (f"predicted {fmt_t(predicted)} per call from "
                                           f"{fmt_t(prev[1])} at {prev[0]:,} faces "
                                           f"(over --max-call {args.max_call:g} s)")
                            continue
                    try:
                        fns[im.label] = im.setup(ctx)
                    except Skip as s_:
                        res["skip"] = str(s_)
                    except Exception as exc:  # a broken setup must not stop the run
                        res["error"] = f"{type(exc).__name__}: {str(exc)[:200]}"
                        res["traceback"] = traceback.format_exc(limit=4)
                    if args.one_at_a_time and im.label in fns:
                        # measured and dropped before the next library is set up
                        measured.update(measure_all(fns, args.repeats, args.min_repeats,
                                                    args.budget, not args.no_trace,
                                                    args.min_time, args.max_repeats))
                        getattr(fns[im.label], "close", lambda: None)()
                        fns.clear()
                        gc.collect()
                if not args.one_at_a_time:
                    measured = measure_all(fns, args.repeats, args.min_repeats, args.budget,
                                           not args.no_trace, args.min_time, args.max_repeats)
                for fn in fns.values():
                    getattr(fn, "close", lambda: None)()  # in_worker's process
                del fns
                gc.collect()
                for label, res in row["results"].items():
                    res.update(measured.get(label, {}))
                    if "median" in res:
                        last_seen[(o_.key, label)] = (ctx.m, res["median"])
                    if "median" in res:
                        msg = (f"{fmt_t(res['median'])} (min {fmt_t(res['min'])}, first "
                               f"{fmt_t(res['first'])}, n={res['repeats']})")
                    elif "skip" in res:
                        msg = f"skip: {res['skip']}"
                    else:
                        msg = f"error: {res.get('error')}"
                    print(f"  {o_.key:18s} {label:34s} {msg}", flush=True)
                finish_row(row, o_)
                data["rows"].append(row)
                if row.get("ratio") is not None:
                    print(f"  {'':18s} ratio {row['ratio']:.2f} target {row['target']} "
                          f"{row.get('result', '')}", flush=True)
                ctx._cache.pop("igl.LM", None)
            del ctx, V, F
            gc.collect()
            write_report(outdir, {**data, "rows": merged_rows(),
                                  "growth": growth(merged_rows())})  # after every mesh
    write_report(outdir, {**data, "rows": merged_rows(), "growth": growth(merged_rows())})
    print(f"\nwrote {outdir / 'benchmarks.md'} and {outdir / 'benchmarks.json'}")
    return 0


#: the targets apply "from 100k faces up"; nefertiti (99,938 faces) is the suite's 100k mesh
TARGET_MIN_FACES = 95_000


def finish_row(row: dict[str, Any], o_: Op) -> None:
    res = row["results"]
    d = res.get("ddgkit", {})
    peers = [(v["median"], k) for k, v in res.items()
             if v["library"] != "ddgkit" and not v["reference_only"] and "median" in v]
    if peers:
        best, who = min(peers)
        row["fastest"] = f"{who} {fmt_t(best)}"
        if "median" in d:
            row["ratio"] = d["median"] / best
            row["ratio_min"] = d["min"] / min(v["min"] for k, v in res.items()
                                              if v["library"] != "ddgkit"
                                              and not v["reference_only"] and "min" in v)
    if o_.target is not None and row["faces"] >= TARGET_MIN_FACES:
        row["target"] = o_.target
        if "ratio" in row:
            row["result"] = "pass" if row["ratio"] <= o_.target else "FAIL"
        elif "median" not in d:
            row["result"] = "ddgkit missing" if "skip" in d else "ddgkit error"
        else:
            row["result"] = "no peer"
    elif o_.target is not None:
        row["result"] = "(below 100k faces)"


if __name__ == "__main__":
    raise SystemExit(main())
