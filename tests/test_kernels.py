"""The compiled kernels (ddgkit._kernels) against their plain-NumPy oracles.

The library has one route per hot loop, the compiled kernel. The NumPy
formulation of each lives in ``tests/_numpy_routes.py``; ``_both`` runs a
public function once on those oracles and once as the library does, and the
two results are compared to 1e-13 of the largest value (a few ulps). Tests of
a kernel's own sub-routes (the power-of-two frame, the gather buffer) still
compare those bit for bit.
"""

from __future__ import annotations

import _numpy_routes
import numpy as np
import pytest
import scipy.sparse as sp

import ddgkit as ddg
from ddgkit.errors import DegenerateError
from ddgkit.geometry.metric import metric_unchecked

RTOL = 1e-13


def _both(monkeypatch, fn, *args, **kwargs):
    """``(oracle, library)``: ``fn`` on the NumPy formulations, then as the library runs it."""
    with pytest.MonkeyPatch.context() as mp:
        _numpy_routes.install(mp)
        ref = fn(*args, **kwargs)
    return ref, fn(*args, **kwargs)


def _routes(fn):
    """``fn()`` on the NumPy oracles and on the library (errors included)."""
    out = []
    for oracle in (True, False):
        with pytest.MonkeyPatch.context() as mp:
            if oracle:
                _numpy_routes.install(mp)
            out.append(fn())
    return out


def _floor(op, V, F):
    """Magnitude of the quantity where it is not ~0 (flat meshes have zero curvature)."""
    h = float(np.mean(ddg.edge_lengths(V, F)))
    return {
        "angle_defect": 2 * np.pi,
        "geodesic_curvature": 2 * np.pi,
        "gaussian_curvature": 2 * np.pi / h**2,
        "mean_curvature": 1.0 / h,
    }.get(op, 0.0)


def _close(ref, fast, rtol=RTOL, floor=0.0, same_index_dtype=True):
    if sp.issparse(ref):
        assert sp.issparse(fast) and fast.format == "csr" and ref.shape == fast.shape
        assert fast.has_canonical_format
        np.testing.assert_array_equal(ref.indptr, fast.indptr)  # same sparsity
        np.testing.assert_array_equal(ref.indices, fast.indices)
        assert fast.indices.dtype == ref.indices.dtype or not same_index_dtype
        ref, fast = ref.data, fast.data
    ref = np.asarray(ref, dtype=float)
    fast = np.asarray(fast, dtype=float)
    assert ref.shape == fast.shape
    scale = max(float(np.abs(ref).max(initial=0.0)), floor, 1e-300)
    np.testing.assert_allclose(fast, ref, rtol=0, atol=rtol * scale)


_OPS = {
    "cotan_laplacian": lambda V, F, **k: ddg.cotan_laplacian(V, F, **k),
    "mass_voronoi": lambda V, F, **k: ddg.mass_matrix(V, F, kind="voronoi", **k),
    "mass_barycentric": lambda V, F, **k: ddg.mass_matrix(V, F, kind="barycentric", **k),
    "hodge0": lambda V, F, **k: ddg.hodge0(V, F, **k),
    "hodge0_inverse": lambda V, F, **k: ddg.hodge0(V, F, inverse=True, **k),
    "hodge2": lambda V, F, **k: ddg.hodge2(V, F, **k),
    "angle_defect": lambda V, F, **k: ddg.angle_defect(V, F, **k),
    "gaussian_curvature": lambda V, F, **k: ddg.gaussian_curvature(V, F, **k),
    "geodesic_curvature": lambda V, F, **k: ddg.boundary_geodesic_curvature(V, F, **k),
    "vertex_normals": lambda V, F, **k: ddg.vertex_normals(V, F, weighting="area", **k),
    "mean_curvature": lambda V, F, **k: ddg.mean_curvature(V, F, **k),
    "face_areas": lambda V, F, **k: ddg.face_areas(V, F, **k),
    "corner_cotangents": lambda V, F, **k: ddg.corner_cotangents(V, F, **k),
    "hodge1": lambda V, F, **k: ddg.hodge1(V, F, **k),
}


@pytest.mark.parametrize("op", sorted(_OPS))
def test_kernels_match_numpy_on_fixtures(monkeypatch, mesh, op):
    V, F = mesh
    ref, fast = _both(monkeypatch, _OPS[op], V, F)
    _close(ref, fast, floor=_floor(op, V, F))


@pytest.mark.parametrize("op", sorted(_OPS))
def test_kernels_match_numpy_on_spot(monkeypatch, op):
    V, F = ddg.load_spot()
    ref, fast = _both(monkeypatch, _OPS[op], V, F)
    _close(ref, fast, floor=_floor(op, V, F))


def test_kernels_match_numpy_on_shared_mesh(monkeypatch, shared_meshes_dir):
    V, F = ddg.read_mesh(shared_meshes_dir / "rocker-arm.obj")
    for op in sorted(_OPS):
        ref, fast = _both(monkeypatch, _OPS[op], V, F)
        _close(ref, fast, floor=_floor(op, V, F))
    # Gauss-Bonnet's Euler characteristic is an exact count on both routes
    ref, fast = _both(monkeypatch, ddg.gauss_bonnet, V, F)
    assert ref.euler_characteristic == fast.euler_characteristic


@pytest.mark.parametrize("degenerate", ["mollify", "drop"])
def test_cotangents_and_dual_areas_match_the_oracle(monkeypatch, degenerate):
    """The compiled corner cotangents (zero on dropped faces) and dual-cell areas (of
    the pointwise curvatures and vertex_areas) against the NumPy formulation, on a mesh
    with a zero-area face (and obtuse faces, the Voronoi split's other branch)."""
    V, F = _with_degenerate_faces()
    V, F = np.asarray(V, dtype=float), np.asarray(F, dtype=np.int64)
    F = F[[i for i in range(len(F)) if len(set(F[i])) == 3]]  # drop the repeated-vertex face
    # and a collinear face whose rounded lengths leave Heron a spurious nonzero area:
    # "drop" drops it, so only the dropped-face test zeroes its cotangents
    from ddgkit.geometry.metric import _twice_area_unit

    p, d = np.array([0.9470809631292422, -0.7037352358069926, -1.2654214710460525]), np.array(
        [-0.6232744625373522, 0.04132600116724366, -2.325030774638834]
    )
    V = np.vstack([V, p, p + d, p + 0.08022701777491792 * d])
    F = np.vstack([F, [[len(V) - 3, len(V) - 2, len(V) - 1]]])
    met = metric_unchecked(V, F, "drop")
    assert not met.keep[-1] and _twice_area_unit(met.lengths[-1:])[0] > 0
    ref, fast = _both(monkeypatch, ddg.corner_cotangents, V, F, degenerate=degenerate)
    _close(ref, fast)
    assert (fast[-1] == 0.0).all() == (degenerate == "drop")
    for area in ("voronoi", "barycentric"):
        for op in ("mean_curvature", "gaussian_curvature"):
            fn = getattr(ddg, op)
            ref, fast = _both(monkeypatch, fn, V, F, area=area, degenerate=degenerate)
            _close(ref, fast, floor=_floor(op, V, F))
        ref, fast = _both(monkeypatch, ddg.vertex_areas, V, F, kind=area, degenerate=degenerate)
        _close(ref, fast)
    ref, fast = _both(monkeypatch, ddg.hodge1, V, F, degenerate=degenerate)
    _close(ref.toarray(), fast.toarray())
    # corner angles: also where sides tie (an unjittered grid's right isosceles faces,
    # equilateral ones), which the stable ranking must break as argsort does
    Vg, Fg = ddg.grid(6, 5)
    Ve = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]])
    for VV, FF in ((V, F), (Vg, Fg), (Ve, [[0, 1, 2]])):
        ref, fast = _both(monkeypatch, ddg.corner_angles, VV, FF, degenerate=degenerate)
        _close(ref, fast, rtol=4 * np.finfo(float).eps)


def test_metric_matches_the_oracle(mesh):
    V, F = ddg.grid(7, 5, jitter=0.2, seed=3)
    for V_, F_ in ((V, F), mesh):
        Vv = np.asarray(V_, dtype=float) * 2.0**-700  # scale far from 1: the 2^k frame matters
        Ff = np.asarray(F_, dtype=np.int64)
        ref = _numpy_routes.metric(Vv, Ff, "mollify")
        met = metric_unchecked(Vv, Ff, "mollify")
        assert met.scale == ref.scale
        _close(ref.lengths, met.lengths, rtol=4 * np.finfo(float).eps)
        assert met.keep.all()


def _with_degenerate_faces():
    """A grid with a collinear (zero-area) face glued on, and a repeated-vertex face."""
    V, F = ddg.grid(6, 6, jitter=0.1, seed=2)
    V = np.asarray(V, dtype=float)
    n = V.shape[0]
    # vertex n lies on the segment between vertices 0 and 1 -> face (0, 1, n) has no area
    V = np.vstack([V, 0.5 * (V[0] + V[1])])
    F = np.vstack([np.asarray(F), [[0, 1, n]]])
    return V, F


@pytest.mark.parametrize("degenerate", ["mollify", "drop"])
@pytest.mark.parametrize("op", sorted(_OPS))
def test_kernels_keep_the_degenerate_policy(monkeypatch, op, degenerate):
    V, F = _with_degenerate_faces()
    ref, fast = _both(monkeypatch, _OPS[op], V, F, degenerate=degenerate)
    _close(ref, fast, floor=_floor(op, V, F))


@pytest.mark.parametrize(
    "op", ["cotan_laplacian", "mass_voronoi", "angle_defect", "vertex_normals"]
)
def test_kernels_raise_naming_the_face(monkeypatch, op):
    V, F = _with_degenerate_faces()
    with pytest.raises(DegenerateError) as info:
        _OPS[op](V, F, degenerate="raise")
    assert info.value.face == F.shape[0] - 1


def test_repeated_vertex_face_falls_back(monkeypatch):
    V, F = ddg.grid(5, 5, jitter=0.1, seed=4)
    F = np.vstack([np.asarray(F), [[0, 0, 1]]])
    for op in ("angle_defect", "cotan_laplacian", "mass_voronoi"):
        ref, fast = _both(monkeypatch, _OPS[op], V, F)
        # the NumPy oracle adds a loop pair's weight w (huge: the face is a mollified
        # needle) to the diagonal and then subtracts it, leaving ~eps * w of rounding;
        # the kernel skips the pair, so the two agree only to that
        rtol = 1e-9 if op == "cotan_laplacian" else RTOL
        _close(ref, fast, rtol=rtol, floor=_floor(op, V, F))


def test_unreferenced_vertex_rows_are_empty(monkeypatch):
    V, F = ddg.icosphere(subdivisions=1)
    V = np.vstack([V, [[5.0, 5.0, 5.0]]])
    W = ddg.cotan_laplacian(V, F)
    A = ddg.mass_matrix(V, F)
    assert W.indptr[-1] == W.indptr[-2] and A.indptr[-1] == A.indptr[-2]
    assert np.all(ddg.vertex_normals(V, F)[-1] == 0)


def test_edge_graph_matches_edge_table(monkeypatch, mesh):
    from ddgkit.geodesics.dijkstra import _edge_graph

    V, F = mesh
    Vv = np.asarray(V, dtype=float)
    Ff = np.asarray(F, dtype=np.int64)
    ref, fast = _both(monkeypatch, _edge_graph, Vv, Ff)
    ref = sp.csr_array(ref)
    ref.sum_duplicates()
    _close(ref, fast, same_index_dtype=False)  # internal graph: int32 indices are fine
    ref_d, fast_d = _both(monkeypatch, ddg.dijkstra_distance, V, F, [0])
    _close(ref_d, fast_d)


def test_edge_topology_and_halfedges_identical(monkeypatch, mesh):
    V, F = mesh
    n = len(V)
    ref, fast = _both(monkeypatch, ddg.edge_topology, F, n_vertices=n)
    for a, b in zip(ref, fast, strict=True):
        assert a.dtype == b.dtype
        np.testing.assert_array_equal(a, b)
    ref, fast = _both(monkeypatch, ddg.halfedges, F, n_vertices=n)
    for name in ("twin", "next", "prev", "vertex", "edge", "face"):
        np.testing.assert_array_equal(getattr(ref, name), getattr(fast, name))
    assert ref.n_edges == fast.n_edges


def test_edge_table_ignores_a_huge_declared_vertex_count():
    """The compiled table buckets by max(F) + 1, not n_vertices (was a MemoryError)."""
    F = ddg.icosphere(1.0, 5)[1]
    t = ddg.edge_topology(F, n_vertices=4 * 10**9)
    ref = ddg.edge_topology(F, n_vertices=int(F.max()) + 1)
    for a, b in zip(t, ref, strict=True):
        np.testing.assert_array_equal(a, b)


def test_halfedge_errors_are_the_same(monkeypatch):
    from ddgkit.errors import NonManifoldError

    V, F = ddg.grid(4, 4)
    F = np.asarray(F)
    flipped = F.copy()
    flipped[0] = flipped[0, ::-1]  # one face against its neighbours
    for bad in (flipped, np.vstack([F, F[:1]])):  # mis-oriented; an edge in three faces

        def message(bad=bad):
            with pytest.raises(NonManifoldError) as info:
                ddg.halfedges(bad, n_vertices=len(V))
            return str(info.value)

        msgs = _routes(message)
        assert msgs[0] == msgs[1]


@pytest.mark.parametrize("robust", [True, False])
def test_heat_method_query_matches(monkeypatch, mesh, robust):
    V, F = mesh
    ref, fast = _both(
        monkeypatch, lambda: ddg.HeatMethodDistanceSolver(V, F, robust=robust).distance([0, 3])
    )
    _close(ref, fast, rtol=1e-11)  # one more solve of rounding between the two


def test_intrinsic_delaunay_matches(monkeypatch):
    V, F = ddg.load_spot()
    V = np.asarray(V) + 0.002 * np.sin(7 * np.asarray(V))  # some non-Delaunay edges
    ref, fast = _both(monkeypatch, ddg.intrinsic_delaunay, V, F)
    # the kernel flips one edge at a time (Lawson), the NumPy oracle in rounds: both end
    # Delaunay with the same W (tests/test_flip_kernel.py), not necessarily by the same
    # flips; the edges they keep have the same lengths
    assert ref.n_flips > 0 and fast.n_flips > 0
    np.testing.assert_allclose(
        np.sort(ref.lengths.ravel()), np.sort(fast.lengths.ravel()), rtol=1e-12
    )
    ref, fast = _both(monkeypatch, ddg.intrinsic_delaunay_laplacian, V, F)
    _close(ref.W if hasattr(ref, "W") else ref[0], fast.W if hasattr(fast, "W") else fast[0])


def _awkward_meshes():
    """Meshes that exercise every branch of the compiled angle terms."""
    out = {"spot": ddg.load_spot(), "degenerate": _with_degenerate_faces()}
    V, F = ddg.icosphere(subdivisions=2)
    F = np.asarray(F)
    # edges in three faces and a face glued on a single vertex (non-manifold)
    out["non_manifold"] = (V, np.vstack([F, F[:3], [[0, 5, 17]]]))
    out["unreferenced"] = (np.vstack([V, [[9.0, 9.0, 9.0]]]), F)
    Vg, Fg = ddg.grid(8, 6, jitter=0.2, seed=5)
    out["open_far"] = (np.asarray(Vg) * 2.0**-600, Fg)  # a 2^k frame far from 1
    # a bowtie: two disks sharing one vertex (a boundary vertex passed twice)
    Vd, Fd = ddg.disk(n_rings=3)
    Vd, Fd = np.asarray(Vd), np.asarray(Fd)
    V2 = np.vstack([Vd, Vd[1:] + [2.0 * np.abs(Vd).max(), 0.0, 0.0]])
    shift = np.where(Fd == 0, 0, Fd + Vd.shape[0] - 1)
    out["bowtie"] = (V2, np.vstack([Fd, shift]))
    return out


def _force_route(monkeypatch, route):
    """Pick the compiled route of the angle defect and the lumped mass matrix.

    ``"stored"``: lengths measured once and scaled after (the compiled route);
    ``"frame"``: the deferred scaling declined (the general route).
    """
    from ddgkit._kernels import topology

    if route == "frame":
        monkeypatch.setattr(topology, "scaled_policy", lambda *args: None)


@pytest.mark.parametrize("route", ["stored", "frame"])
@pytest.mark.parametrize("block", [16384, 37, 5])
@pytest.mark.parametrize("name", sorted(_awkward_meshes()))
def test_angle_terms_bitwise(monkeypatch, name, block, route):
    """Angle defect, geodesic curvature and chi: the compiled sweep against the NumPy oracle."""
    from ddgkit._kernels import topology

    _force_route(monkeypatch, route)
    monkeypatch.setattr(topology, "ANGLE_BLOCK", block)  # several blocks, mid-sweep switches
    V, F = _awkward_meshes()[name]
    for degenerate in ("mollify", "drop"):
        for fn in (ddg.angle_defect, ddg.boundary_geodesic_curvature):
            ref, fast = _both(monkeypatch, fn, V, F, degenerate=degenerate)
            _close(ref, fast, floor=2 * np.pi)
        ref, fast = _both(monkeypatch, ddg.gauss_bonnet, V, F, degenerate=degenerate)
        assert ref.euler_characteristic == fast.euler_characteristic
        assert fast.total_gaussian == pytest.approx(ref.total_gaussian, rel=0, abs=1e-12)
    l = ddg.face_edge_lengths(V, F)
    ref, fast = _both(monkeypatch, ddg.angle_defect_intrinsic, l, F, n_vertices=len(V))
    _close(ref, fast, floor=2 * np.pi)


def test_angle_terms_on_mended_and_tiny_meshes(monkeypatch):
    """The compiled sweep on mollified faces, a thin tube and a frame far from 1."""
    from ddgkit._kernels import topology

    V, F = ddg.load_spot()
    Vd, Fd = _with_degenerate_faces()  # mollified: the metric mends them
    Vc, Fc = ddg.cylinder(1e-8, 1.0, 16, 40)  # radius 1e-8, nothing degenerate
    monkeypatch.setattr(topology, "ANGLE_BLOCK", 100)
    for VV, FF in ((V, F), (Vd, Fd), (Vc, Fc), (np.asarray(V) * 2.0**-600, F)):
        ref, fast = _both(monkeypatch, ddg.angle_defect, VV, FF)
        _close(ref, fast, floor=2 * np.pi)


def _same_csr(ref, fast):
    """The same sparsity and index types; values to a few ulps of the largest."""
    assert isinstance(fast, sp.csr_array) and fast.has_canonical_format
    for a in ("data", "indices", "indptr"):
        assert getattr(ref, a).dtype == getattr(fast, a).dtype
    _close(ref, fast)


@pytest.mark.parametrize("route", ["stored", "frame"])
@pytest.mark.parametrize("kind", ["barycentric", "voronoi"])
@pytest.mark.parametrize("name", sorted(_awkward_meshes()))
def test_lumped_mass_bitwise(monkeypatch, name, kind, route):
    """The compiled lumped mass matrix (every route of it) against the NumPy oracle."""
    _force_route(monkeypatch, route)
    V, F = _awkward_meshes()[name]
    for degenerate in ("mollify", "drop"):
        _same_csr(*_both(monkeypatch, ddg.mass_matrix, V, F, kind=kind, degenerate=degenerate))


def test_lumped_mass_overflow_raises_on_both_routes(monkeypatch):
    from ddgkit.errors import MeshError

    V, F = ddg.icosphere(subdivisions=1)

    def overflow():
        with pytest.raises(MeshError, match="overflow"):
            ddg.mass_matrix(np.asarray(V) * 1e300, F, kind="barycentric")

    _routes(overflow)


@pytest.mark.parametrize("name", sorted(_awkward_meshes()))
def test_halfedges_identical_on_awkward_meshes(monkeypatch, name):
    """The compiled half-edges equal the general route's, or both raise the same error."""
    from ddgkit.errors import NonManifoldError

    V, F = _awkward_meshes()[name]
    for n in (len(V), 10**10):  # a declared vertex count far beyond the mesh
        try:
            ref, fast = _both(monkeypatch, ddg.halfedges, F, n_vertices=n)
        except NonManifoldError:
            assert name == "non_manifold"
            continue
        for a in ("twin", "next", "prev", "vertex", "edge", "face"):
            x, y = getattr(ref, a), getattr(fast, a)
            assert x.dtype == y.dtype and not y.flags.writeable
            np.testing.assert_array_equal(x, y)
        assert (ref.n_edges, ref.n_vertices) == (fast.n_edges, fast.n_vertices)
        assert ref.n_edges == ddg.edges(F, n_vertices=n).shape[0]


def test_deferred_scaling_gives_the_frame_lengths():
    """Lengths measured before the scale is known, times 1 / s, are the frame's bit for bit."""
    from ddgkit._kernels import geometry, topology

    V, F = ddg.grid(9, 7, jitter=0.3, seed=8)
    F = np.ascontiguousarray(F, dtype=np.int64)
    m = F.shape[0]
    for scale in (1.0, 3.0**40, 7.0**-60):
        Vs = np.ascontiguousarray(np.asarray(V, dtype=float) * scale)
        res = []
        # gather buffers of 64 faces, of 1 and of 5 (a partial last one)
        runs = [(topology.measure_faces, c) for c in (64, 1, 5)]
        for fn, chunk in runs + [(topology.measure_faces.py_func, 5)]:
            l = np.empty((m, 3))
            res.append((fn(Vs, F, l, chunk), l))
        (big, tiny, margin), l = res[0]
        for other in res[1:]:
            np.testing.assert_array_equal(other[1], l)
            assert other[0] == res[0][0]
        assert big == geometry.max_abs_side(Vs, F)
        inv = topology.scaled_policy(big, tiny, margin)
        ref = np.empty((m, 3))
        ref_slack = geometry.side_lengths(Vs, F, 1.0 / inv, ref)
        np.testing.assert_array_equal(l * inv, ref)
        # the margin: least slack minus 1e-10 of the longest side, over the faces
        sl = ref[:, [1, 2, 0]] + ref[:, [2, 0, 1]] - ref
        assert margin * inv == pytest.approx((sl.min(1) - 1e-10 * ref.max(1)).min(), rel=1e-12)
        assert 0 < margin * inv <= ref_slack


@pytest.mark.parametrize("scale", [1.0, 3.7e-7, 7.1e8, 1.3 * 2.0**-150, 1e-70, 1e70])
@pytest.mark.parametrize("kind", ["barycentric", "voronoi"])
def test_lumped_mass_in_the_input_frame(monkeypatch, scale, kind):
    """Areas at any scale: the power-of-two frame's times s**2."""
    V, F = ddg.load_spot()
    V = np.ascontiguousarray(np.asarray(V) * scale)
    F = np.ascontiguousarray(F, dtype=np.int64)
    _same_csr(*_both(monkeypatch, ddg.mass_matrix, V, F, kind=kind))


def _cotan_pairs(V, F):
    """``(F, off, d, n, m)``: contiguous faces, per-corner weights and row sums (compiled)."""
    from ddgkit._kernels import assembly, geometry

    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    n, m = len(V), len(F)
    l = np.empty((m, 3))
    geometry.side_lengths(V, F, 1.0, l)
    off, d = np.empty((m, 3)), np.zeros(n)
    assembly.cotan_weights(l, np.ones(m, dtype=bool), F, n, off, d)
    return F, off, d, n, m


def _fills_agree(ref, fns, F, off, d, n):
    """Run the CSR fill ``ref`` and every one of ``fns`` on the same pairs: the same
    row starts, columns and values bit for bit. Returns ``(nnz, row starts, values)``."""
    cap = 6 * F.shape[0] + n
    ip, c, v = np.empty(n + 1, np.int32), np.empty(cap, np.int32), np.empty(cap)
    k = ref(F, off, d, n, ip, c, v)
    for fn in fns:
        ip2, c2, v2 = np.empty(n + 1, np.int32), np.empty(cap, np.int32), np.empty(cap)
        assert fn(F, off, d, n, ip2, c2, v2) == k
        np.testing.assert_array_equal(ip2, ip)
        np.testing.assert_array_equal(c2[:k], c[:k])
        np.testing.assert_array_equal(v2[:k], v[:k])
    return k, ip, v[:k]


def _two_pass_fill(*args):
    """The general two-pass row fill (the reference order of every sum)."""
    from ddgkit._kernels import assembly

    return assembly._fill_rows(*args, False)


def test_sorted_row_fill_matches_the_two_pass_fill():
    """symmetric_csr's one-scatter fill against the two-pass _fill_rows, bitwise (and in Python)."""
    from ddgkit._kernels import assembly

    for V, F in (ddg.load_spot(), ddg.icosphere(subdivisions=3), ddg.grid(30, 20, jitter=0.2)):
        F, off, d, n, m = _cotan_pairs(V, F)
        off[::7, 1] = 0.0  # entries whose sum vanishes are dropped
        off[::11, 2] = -off[::11, 2]
        fns = [assembly._fill_rows_tri_sorted]
        if m < 2000:
            fns += [assembly._fill_rows_tri_sorted.py_func]
        _, _, v = _fills_agree(_two_pass_fill, fns, F, off, d, n)
        A = assembly.symmetric_csr(F, off, d, n)
        np.testing.assert_array_equal(A.data, v)


def test_sorted_row_fill_with_loop_sides_is_the_general_pairing():
    """Faces repeating a vertex (loop sides): the per-triangle fills sum what _fill_rows does.

    Such faces appear in intrinsic triangulations after flips. Their two non-loop
    pairs join the same two vertices, so the order they are summed in shows in
    the bits: the values are random, and the loop faces share their edge with
    ordinary faces and with each other, so most sums have three or more terms.
    """
    from ddgkit._kernels import assembly

    V, F = ddg.grid(12, 9, jitter=0.2, seed=5)
    F = np.asarray(F, dtype=np.int64)
    rng = np.random.default_rng(11)
    E = F[rng.integers(0, F.shape[0], 40)][:, :2]  # existing edges (a, b)
    loops = np.concatenate([
        np.c_[E[:20, 0], E[:20, 1], E[:20, 1]],  # (a, b, b)
        np.c_[E[20:, 0], E[20:, 0], E[20:, 1]],  # (a, a, b)
        np.c_[E[:10, 1], E[:10, 0], E[:10, 1]],  # (b, a, b): shares with the first ten
        [[3, 3, 3]],  # every side a loop: contributes nothing
    ])
    F = np.vstack([F, loops])
    F = F[rng.permutation(F.shape[0])]
    n, m = int(F.max()) + 1, F.shape[0]
    off = rng.standard_normal((m, 3))
    d = rng.standard_normal(n)
    fns = (assembly._fill_rows_tri_sorted, assembly._fill_rows_tri_sorted.py_func)
    _, _, v = _fills_agree(
        lambda *a: assembly._fill_rows(*a, False), fns, F, off, d, n
    )
    A = assembly.symmetric_csr(F, off, d, n)
    np.testing.assert_array_equal(A.data, v)
    # and against a dense sum of the non-loop pairs, in any order (to rounding)
    D = np.diag(d)
    for kk in range(3):
        i, j = F[:, (kk + 1) % 3], F[:, (kk + 2) % 3]
        ok = i != j
        np.add.at(D, (i[ok], j[ok]), off[ok, kk])
        np.add.at(D, (j[ok], i[ok]), off[ok, kk])
    np.testing.assert_allclose(A.toarray(), D, rtol=0, atol=1e-12)


@pytest.mark.parametrize("degenerate", ["mollify", "drop"])
def test_face_areas_and_star2_match(monkeypatch, degenerate):
    V, F = _with_degenerate_faces()
    ref, fast = _both(monkeypatch, ddg.face_areas, V, F, degenerate=degenerate)
    _close(ref, fast)
    ref, fast = _both(monkeypatch, ddg.hodge2, V, F)
    _close(ref.toarray(), fast.toarray())


def test_sorted_row_fill_on_a_high_valence_fan():
    """Rows with more than 32 distinct columns take the insertion-sort branch: same bits."""
    from ddgkit._kernels import assembly

    k = 45  # the centre of a closed fan (a cone) has 45 neighbours
    t = np.linspace(0, 2 * np.pi, k, endpoint=False)
    rng = np.random.default_rng(3)
    V = np.vstack([[0.0, 0.0, 1.0], np.c_[np.cos(t), np.sin(t), 0.1 * rng.standard_normal(k)]])
    perm = np.concatenate([[0], 1 + rng.permutation(k)])  # neighbours in no particular order
    F = np.array([[0, 1 + i, 1 + (i + 1) % k] for i in range(k)], dtype=np.int64)
    F, off, d, n, m = _cotan_pairs(V, perm[F])
    fns = (assembly._fill_rows_tri_sorted, assembly._fill_rows_tri_sorted.py_func)
    _, ip, _ = _fills_agree(_two_pass_fill, fns, F, off, d, n)
    assert np.diff(ip).max() == k + 1  # the centre's row: itself and its 45 neighbours


def test_row_fill_with_empty_rows():
    """Rows no face references (runs of them, and the last row): the row fill gives
    them their diagonal alone, as the two-pass fill does; symmetric_csr returns it."""
    from ddgkit._kernels import assembly

    V, F = ddg.grid(9, 7, jitter=0.2, seed=2)
    rng = np.random.default_rng(4)
    n0 = len(V)
    # spread the vertices over 3 n0 + 5 rows: blocks of 8 rows with no entry at all
    new = np.sort(rng.choice(3 * n0 + 5, n0, replace=False))
    n = 3 * n0 + 5
    F, off, d0, _, m = _cotan_pairs(V, F)
    F = np.ascontiguousarray(new[F])
    d = rng.standard_normal(n)
    d[new] = d0
    d[n - 1] = 0.0  # an empty row with a zero diagonal stores nothing
    fns = [assembly._fill_rows_tri_sorted, assembly._fill_rows_tri_sorted.py_func]
    k, ip, v = _fills_agree(_two_pass_fill, fns, F, off, d, n)
    assert ip[-1] == ip[-2] and k == ip[-1]
    got = assembly.symmetric_csr(F, off, d, n)
    np.testing.assert_array_equal(got.indptr, ip)
    np.testing.assert_array_equal(got.data, v)


@pytest.mark.parametrize("mesh", ["spot", "grid", "degenerate"])
def test_cotan_laplace_positions_kernel_is_the_bincount_route(mesh, monkeypatch):
    """W @ V from edge differences (mean curvature's core) against the bincount oracle."""
    from ddgkit.geometry import normals

    V, F = {"spot": ddg.load_spot, "grid": lambda: ddg.grid(25, 17, jitter=0.3),
            "degenerate": _with_degenerate_faces}[mesh]()
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    m = metric_unchecked(V, F, "mollify")
    ref, fast = _both(monkeypatch, normals.cotan_laplace_positions, V, F, m)
    _close(ref, fast)
    # and it is W @ V
    W = ddg.cotan_laplacian(V, F)
    np.testing.assert_allclose(fast, W @ V, rtol=0, atol=1e-12 * np.abs(V).max() * abs(W).max())


def _tufted_cases():
    V, F = ddg.load_spot()
    yield "spot with a hole", V, F[50:]  # boundary edges
    # a tuft of three faces on one edge, a face repeating a vertex (a loop side), and
    # a disc with boundary
    V2 = np.array([[0.0, 0, 0], [2, 0, 0], [1, 0.2, 0], [1, 0, 1], [1, -1, -0.5], [3, 1, 0]])
    F2 = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4], [1, 5, 5], [2, 1, 5], [4, 0, 3]])
    yield "tuft and loop", V2, F2
    Vg, Fg = ddg.grid(8, 9)
    yield "open patch", Vg, Fg


@pytest.mark.parametrize("case", [c[0] for c in _tufted_cases()])
def test_tufted_cover_twins_bitwise(monkeypatch, case):
    from ddgkit.operators.intrinsic_delaunay import _tufted_cover

    _, V, F = next(c for c in _tufted_cases() if c[0] == case)
    F = np.asarray(F, dtype=np.int64)
    n = int(np.asarray(V).shape[0])
    l = ddg.face_edge_lengths(V, F)
    rng = np.random.default_rng(3)
    for keep in (np.ones(F.shape[0], dtype=bool), rng.random(F.shape[0]) > 0.2):
        ref, fast = _both(monkeypatch, _tufted_cover, l, F, n, keep)
        for a, b in zip(ref, fast, strict=True):
            np.testing.assert_array_equal(a, b)
        T = fast[2]
        glued = np.flatnonzero(T >= 0)
        assert glued.size > 0 and np.array_equal(T[T[glued]], glued)  # an involution


def test_connected_components_same_labels(monkeypatch):
    """The union-find route numbers the pieces as the NumPy one (by lowest face)."""
    V, F = ddg.load_spot()
    rng = np.random.default_rng(5)
    n = V.shape[0]
    # three pieces (spot, a shifted copy, a lone triangle), shuffled faces, unused vertices
    F3 = np.vstack([F + n, F, [[2 * n + 1, 2 * n + 3, 2 * n + 2]]])
    F3 = F3[rng.permutation(F3.shape[0])]
    for faces, nv in ((F, n), (F3, 2 * n + 5), (F[:100], n)):
        ref, fast = _both(monkeypatch, ddg.connected_components, faces, n_vertices=nv)
        assert ref.count == fast.count
        np.testing.assert_array_equal(ref.face_labels, fast.face_labels)
        np.testing.assert_array_equal(ref.vertex_labels, fast.vertex_labels)
    ref, fast = _both(monkeypatch, ddg.connected_components, F3, n_vertices=2 * n + 5)
    assert fast.count == 3 and (fast.vertex_labels == -1).sum() == 2


def test_hat_gradients_bitwise(monkeypatch):
    V, F = ddg.load_spot()
    l = ddg.face_edge_lengths(V, F)
    l = np.vstack([l, [[1.0, 1.0, 2.0], [0.0, 0.0, 0.0], [3.0, 4.0, 5.0], [1.0, 1.0, 0.0]]])
    (G0, a0), (G1, a1) = _both(monkeypatch, ddg.hat_gradients_intrinsic, l)
    _close(G0, G1)
    assert np.array_equal(np.signbit(G0[G0 == 0]), np.signbit(G1[G0 == 0]))
    _close(a0, a1)


@pytest.mark.parametrize("scale", [1.0, 2.0**-600, 1e200, 3.0**40])
@pytest.mark.parametrize("name", sorted(_awkward_meshes()))
def test_metric_stored_route_bitwise(monkeypatch, name, scale):
    """The lengths are measured once and scaled after (exactly): the oracle's metric.

    Far from 1 (2**-600, 1e200) the scaled policy declines and the two-pass route runs.
    """
    V, F = _awkward_meshes()[name]
    Vv, Ff = ddg._validate.as_mesh(np.asarray(V) * scale, F)
    ref = _numpy_routes.metric(Vv, Ff, "mollify")
    fast = metric_unchecked(Vv, Ff, "mollify")
    assert fast.scale == ref.scale
    _close(ref.lengths, fast.lengths, rtol=4 * np.finfo(float).eps)
    np.testing.assert_array_equal(fast.keep, ref.keep)
    # and the compiled operator built on it
    _same_csr(*_both(monkeypatch, ddg.cotan_laplacian, Vv, Ff))


def test_angle_sweep_declines_a_repeated_vertex():
    from ddgkit._kernels import topology

    V, F = ddg.grid(5, 5, jitter=0.1, seed=4)
    l = ddg.face_edge_lengths(V, F)
    keep = np.ones(len(F) + 1, dtype=bool)
    assert topology.angle_terms_lengths(l, keep[:-1], np.asarray(F, np.int64), len(V)) is not None
    bad = np.vstack([F, [[0, 0, 1]]]).astype(np.int64)
    lb = np.vstack([l, [[1.0, 1.0, 0.0]]])
    assert topology.angle_terms_lengths(lb, keep, bad, len(V)) is None


@pytest.mark.parametrize("k", [-700, -515, -100, 0, 7, 300, 505, 600])
def test_area_normals_one_gather_route_at_every_scale(monkeypatch, k):
    """Cross products measured in the input's frame and scaled after (or, near under- or
    overflow, measured again in the scaled frame) against the NumPy oracle."""
    from ddgkit._kernels import geometry as g
    from ddgkit.geometry.normals import face_cross_unit

    V, F = _with_degenerate_faces()
    V = np.asarray(V, dtype=float) * 2.0**k
    ref = _numpy_routes.face_cross_unit(V, np.asarray(F, dtype=np.int64))
    fast = face_cross_unit(V, np.asarray(F, dtype=np.int64))
    assert ref[1] == fast[1]  # the frame
    for a, b in ((ref[0], fast[0]), (ref[2], fast[2])):
        _close(a, b)
    ref, fast = _both(monkeypatch, ddg.vertex_normals, V, F)
    _close(ref, fast)
    ref, fast = _both(monkeypatch, ddg.vertex_normals, V, F, degenerate="drop")
    _close(ref, fast)
    # face normals from the same cross products: zero on the zero-area faces, both routes;
    # with a sliver whose cross product is tiny but not zero (area 1e-13 of its side^2)
    e = V[1] - V[0]
    V2 = np.vstack([V, V[0] + 0.5 * e + [0.0, 0.0, 2e-13 * np.abs(e).max()]])
    F2 = np.vstack([F, [[0, 1, len(V)]]])
    ref, fast = _both(monkeypatch, ddg.face_normals, V2, F2)
    _close(ref, fast)
    assert not fast[-2:].any() and np.allclose(np.linalg.norm(fast[:-2], axis=1), 1.0)

    def raises():  # "raise" names the same face on both routes
        with pytest.raises(ddg.DegenerateError, match="face 50 ") as err:
            ddg.face_normals(V, F, degenerate="raise")
        assert err.value.face == 50

    _routes(raises)
    # which route ran: the rescaled one away from the ends of the exponent range
    calls = []
    real = g.face_cross
    monkeypatch.setattr(g, "face_cross", lambda *a: calls.append(1) or real(*a))
    ddg.vertex_normals(V, F)
    assert bool(calls) == (k in (-700, -515, 600))


def test_area_normals_probe_is_the_scale_probe():
    from ddgkit._kernels import geometry as g

    V, F = ddg.load_spot()
    V = np.ascontiguousarray(V, dtype=float)
    F = np.ascontiguousarray(F, dtype=np.int64)
    C, b2 = np.empty((len(F), 3)), np.empty(len(F))
    big, tiny, cmin = g.face_cross_probe(V, F, C, b2)
    # through the gather buffer (chunks of 64, and of 7: a partial last one): the same
    for chunk in (7, 64):
        Cb, bb = np.empty_like(C), np.empty_like(b2)
        assert g.face_cross_probe(V, F, Cb, bb, chunk) == (big, tiny, cmin)
        np.testing.assert_array_equal(Cb, C)
        np.testing.assert_array_equal(bb, b2)
    assert big == g.max_abs_corner_sides(V, F)
    d = np.abs(np.concatenate([V[F[:, j]] - V[F[:, i]] for i, j in ((0, 1), (0, 2), (1, 2))]))
    assert tiny == d[d > 0].min()
    assert cmin == np.abs(C)[C != 0].min()
    C1, b1 = np.empty_like(C), np.empty_like(b2)
    g.face_cross(V, F, 1.0, C1, b1)
    np.testing.assert_array_equal(C, C1)
    np.testing.assert_array_equal(b2, b1)


def test_edge_face_slots_give_the_sorted_route(monkeypatch):
    """Dihedral and bending angles from the one-pass edge-face slots and the compiled
    per-edge products against the NumPy oracle (closed and open meshes, a dead edge); an
    inconsistently oriented face is named the same way on both routes."""
    from ddgkit.geometry.angles import bending_unchecked

    # spot, an open grid, and a zero-area face on an interior edge (a zero normal: no fold)
    for V, F in (ddg.load_spot(), ddg.grid(9, 7, jitter=0.2, seed=6), _with_degenerate_faces()):
        for fn in (ddg.dihedral_angles, ddg.bending_angles):
            ref, fast = _both(monkeypatch, fn, V, F)
            _close(ref, fast, floor=np.pi)
        # the (sin, cos) pairs themselves: a dead edge is (0, 1), not (0, 0)
        V, F = np.asarray(V, dtype=float), np.asarray(F, dtype=np.int64)
        ref, fast = _both(monkeypatch, bending_unchecked, V, F, "mollify")
        for a, b in zip(ref, fast, strict=True):
            _close(a, b, floor=1.0)
    V, F = ddg.grid(9, 7, jitter=0.2, seed=6)
    F = np.array(F)
    F[40] = F[40][::-1]  # an interior face turned over: its edges run like its neighbours'
    def message():
        with pytest.raises(ddg.NonManifoldError, match="same direction by faces") as err:
            ddg.dihedral_angles(V, F)
        return str(err.value), err.value.edge, err.value.face

    msgs = _routes(message)
    assert msgs[0] == msgs[1]


def test_exact_geodesic_face_rows_match_the_oracle(monkeypatch):
    """The exact-geodesic solver's face rows (lengths, frames, angle sums) and distances
    from the compiled pass and from the NumPy formulation, on spot and on a grid with a
    zero-length side (a cut face)."""
    from ddgkit.geodesics import ExactGeodesicSolver

    Vg, Fg = ddg.grid(6, 5, jitter=0.2, seed=2)
    Vg = np.asarray(Vg, dtype=float).copy()
    Vg[7] = Vg[8]  # a zero-length side
    for V, F in (ddg.load_spot(), (Vg, Fg)):
        ref, fast = _both(monkeypatch, ExactGeodesicSolver, V, F)
        _close(ref._FG, fast._FG, floor=1.0)
        np.testing.assert_array_equal(ref._FI, fast._FI)
        np.testing.assert_array_equal(ref._pseudo, fast._pseudo)
        _close(ref.distance(0), fast.distance(0), floor=1.0)


@pytest.mark.parametrize("weighting", ["area", "vector_area", "uniform", "angle", "mean_curvature"])
def test_normals_match_the_oracle_on_a_curved_mesh(monkeypatch, weighting):
    V, F = ddg.load_spot()
    ref, fast = _both(monkeypatch, ddg.vertex_normals, V, F, weighting=weighting)
    _close(ref, fast)
    for fn in (ddg.face_normals, ddg.vertex_vector_areas):
        ref, fast = _both(monkeypatch, fn, V, F)
        _close(ref, fast)


@pytest.mark.parametrize("seed", range(6))
def test_strip_triangles_match_the_numpy_formulation(seed):
    from ddgkit._kernels.ply import strip_triangles

    rng = np.random.default_rng(seed)
    nv = 12
    k = rng.integers(0, 9, size=int(rng.integers(1, 30)))
    flat = rng.integers(-1, nv, size=int(k.sum()))  # -1 restarts, repeats (degenerates)
    if seed >= 4 and flat.size:  # one bad index: first position and row reported
        flat[int(rng.integers(0, flat.size))] = nv if seed == 4 else -2
    ref = _numpy_routes.strip_triangles(flat, k, nv)
    got = strip_triangles(flat, k, nv)
    np.testing.assert_array_equal(got[0], ref[0])
    assert got[1:] == ref[1:]
    if seed < 4:
        assert got[0].shape[0] > 0


@pytest.mark.parametrize("cplx", [False, True])
def test_lower_triangle_kernel_matches_the_numpy_formulation(cplx):
    """The lower triangle handed to cholespy / cvxopt: the same arrays on both routes."""
    from ddgkit._kernels.assembly import upper_as_lower_csc

    rng = np.random.default_rng(3)
    R = sp.random_array((50, 50), density=0.2, rng=rng, format="csr")
    if cplx:
        R = R + 1j * sp.random_array((50, 50), density=0.2, rng=rng, format="csr")
    M = sp.csr_array(R + R.T.conj() + sp.eye_array(50))
    M.sort_indices()
    got, want = [], []
    for fn, res in ((upper_as_lower_csc, got), (_numpy_routes.upper_as_lower_csc, want)):
        for itype in (np.int32, np.int64):
            ip = np.empty(51, dtype=np.int32)
            ix = np.empty(M.nnz, dtype=itype)
            out = np.empty(M.nnz, dtype=M.data.dtype)
            k = fn(M.indptr, M.indices, M.data, ip, ix, out)
            res.append((ip, ix[:k], out[:k]))
    for (a, b, c), (x, y, z) in zip(got, want, strict=True):
        np.testing.assert_array_equal(a, x)
        np.testing.assert_array_equal(b, y)
        np.testing.assert_array_equal(c, z)
    ip, ix, out = got[0]
    L = sp.csc_array((out, ix, ip), shape=M.shape)  # the upper triangle, read as CSC
    np.testing.assert_array_equal(L.toarray(), np.triu(M.toarray()).T)
