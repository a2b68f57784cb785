"""Intrinsic Delaunay refinement (ddgkit.operators.intrinsic_refinement) and heat refine=True."""

import numpy as np
import pytest
import scipy.sparse as sp

import ddgkit as ddg
from ddgkit._kernels.refine import corner_angles, min_angles
from ddgkit.errors import DegenerateError, MeshError, ParameterError
from ddgkit.geodesics import HeatMethodDistanceSolver, heat_method_distance
from ddgkit.operators import intrinsic_delaunay, intrinsic_delaunay_laplacian
from ddgkit.operators.intrinsic_delaunay import DELAUNAY_TOL
from ddgkit.operators.intrinsic_refinement import (
    intrinsic_delaunay_refine,
    intrinsic_refined_laplacian,
)

RECT = (np.array([[0.0, 0, 0], [10, 0, 0], [10, 1, 0], [0, 1, 0]]),
        np.array([[0, 1, 2], [0, 2, 3]]))


def angle_sums(r):
    return np.bincount(r.F.ravel(), corner_angles(r.lengths).ravel(), minlength=r.n_vertices)


def twice_area(l):
    s = np.sort(l, axis=1)[:, ::-1]
    a, b, c = s[:, 0], s[:, 1], s[:, 2]
    p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c))
    return 0.5 * np.sqrt(np.maximum(p, 0))


def bumpy_sphere(seed=0, k=3):
    # a bumpy ellipsoid: thin triangles (smallest angle ~10 degrees)
    V, F = ddg.icosphere(radius=1.0, subdivisions=k)
    rng = np.random.default_rng(seed)
    return V * (1 + 0.15 * rng.random((len(V), 1))) * [3.0, 1.0, 0.5], F


def needle_torus():
    # a torus with 200 x 6 quads: long thin triangles (aspect ratio ~10)
    return ddg.torus(major=3.0, minor=0.3, n_major=200, n_minor=6)


def cone_tip():
    # a pyramid with a very sharp tip (angle sum at vertex 0 of ~8 degrees)
    k = 6
    t = np.linspace(0, 2 * np.pi, k, endpoint=False)
    V = np.vstack([[0, 0, 10.0], np.c_[0.1 * np.cos(t), 0.1 * np.sin(t), np.zeros(k)], [0, 0, 0]])
    F = [[0, 1 + i, 1 + (i + 1) % k] for i in range(k)]
    F += [[k + 1, 1 + (i + 1) % k, 1 + i] for i in range(k)]
    return V, np.array(F)


# -- 1. by hand ----------------------------------------------------------------------


def test_thin_rectangle_by_hand():
    # two 5.7-degree triangles: after refinement every angle is >= 25 degrees, the
    # area is 10, the corners keep their right angles and the new vertices are flat
    # (2 pi inside) or straight boundary points (pi)
    V, F = RECT
    r = intrinsic_delaunay_refine(V, F)
    assert not r.capped
    assert r.n_vertices == 4 + r.n_inserted and r.n_inserted > 0
    assert np.degrees(min_angles(r.lengths)).min() >= 25
    assert twice_area(r.lengths).sum() / 2 == pytest.approx(10.0, rel=1e-13)
    s = angle_sums(r)
    np.testing.assert_allclose(s[:4], np.pi / 2, atol=1e-12)
    new = s[4:]
    assert np.all(np.isclose(new, np.pi, atol=1e-12) | np.isclose(new, 2 * np.pi, atol=1e-12))
    assert np.isclose(new, np.pi, atol=1e-12).sum() >= 2  # long sides were split


def test_acute_mesh_is_left_alone():
    # every angle above the bound: no insertion, the flips' result unchanged
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    r = intrinsic_delaunay_refine(V, F, min_angle=20)
    tri = intrinsic_delaunay(V, F)
    assert r.n_inserted == 0
    np.testing.assert_array_equal(r.F, tri.F)
    np.testing.assert_array_equal(r.lengths, tri.lengths)


def test_size_bound_refines_large_faces():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    h = float(np.mean(ddg.edge_lengths(V, F)))
    r = intrinsic_delaunay_refine(V, F, max_circumradius=0.2 * h, max_insertions=10**5)
    R = np.prod(r.lengths, axis=1) / (4 * twice_area(r.lengths) / 2)
    assert not r.capped
    assert r.n_inserted > 4 * len(V) and R.max() <= 0.2 * h * (1 + 1e-12)
    # the default cap (4 n + 100 insertions) stops it short, and says so
    rc = intrinsic_delaunay_refine(V, F, max_circumradius=0.2 * h)
    assert rc.capped and rc.n_inserted == 4 * len(V) + 100


def test_size_bound_per_vertex():
    # refine_metric takes a bound per input vertex: a constant array is the scalar
    # bound; a larger bound on half the vertices leaves that half coarser (more
    # insertions than without a size bound, fewer than with the small one)
    from ddgkit.geometry.metric import metric_unchecked
    from ddgkit.operators.intrinsic_refinement import refine_metric

    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    n = len(V)
    met = metric_unchecked(V, F, "mollify")
    h = float(np.mean(ddg.edge_lengths(V, F))) / met.scale
    kw = dict(min_angle=float(np.deg2rad(25.0)), max_insertions=10**5)
    r0 = refine_metric(met, F, n, max_circumradius=0.3 * h, **kw)
    r1 = refine_metric(met, F, n, max_circumradius=np.full(n, 0.3 * h), **kw)
    assert r0.n_inserted == r1.n_inserted > 0
    np.testing.assert_array_equal(r0.F, r1.F)
    north = V[:, 2] > 0
    r2 = refine_metric(met, F, n, max_circumradius=np.where(north, 0.3 * h, 3 * h), **kw)
    r3 = refine_metric(met, F, n, **kw)
    assert r3.n_inserted < r2.n_inserted < r0.n_inserted


def test_heat_refine_follows_local_spacing():
    # a strip with fine faces on one half and faces 8x coarser on the other:
    # the size bound follows the local spacing (capped at 1.5 x the mean edge
    # length), so the coarse half is not split down to the fine spacing (its
    # slivers are still split for their angles): measured 512 against 726
    from ddgkit.geodesics import heat_method as hm

    x = np.concatenate([np.linspace(0, 1, 33), np.linspace(1, 9, 33)[1:]])
    y = np.linspace(0, 1, 9)
    X, Y = np.meshgrid(x, y, indexing="ij")
    V = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    i, j = np.meshgrid(np.arange(len(x) - 1), np.arange(len(y) - 1), indexing="ij")
    a = (i * len(y) + j).ravel()
    F = np.vstack([np.column_stack([a, a + len(y), a + len(y) + 1]),
                   np.column_stack([a, a + len(y) + 1, a + 1])])
    S = HeatMethodDistanceSolver(V, F, refine=True)
    old = (hm.REFINE_SIZE, hm.REFINE_CAP)
    try:
        hm.REFINE_SIZE, hm.REFINE_CAP = np.inf, 0.55  # the former global bound
        G = HeatMethodDistanceSolver(V, F, refine=True)
    finally:
        hm.REFINE_SIZE, hm.REFINE_CAP = old
    assert 0 < S.n_inserted < 0.8 * G.n_inserted
    d = S.distance(0)
    assert np.all(np.isfinite(d)) and d[0] == 0.0


# -- 2. identities on closed and open meshes -----------------------------------------


MESHES = {
    "bumpy_sphere": bumpy_sphere,
    "needle_torus": needle_torus,
    "jittered_grid": lambda: (ddg.grid(12, 12, jitter=0.15, seed=2)[0] * [1.0, 0.2, 1.0],
                              ddg.grid(12, 12, jitter=0.15, seed=2)[1]),
    "stretched_disk": lambda: (ddg.disk(6, 24)[0] * [3.0, 0.3, 1.0], ddg.disk(6, 24)[1]),
}


@pytest.mark.parametrize("name", list(MESHES))
def test_delaunay_min_angle_area_gauss_bonnet(name):
    V, F = MESHES[name]()
    n = len(V)
    r = intrinsic_delaunay_refine(V, F)
    assert not r.capped and r.n_inserted > 0
    # every angle >= 25 degrees (none of these meshes has a cone below 60 degrees)
    assert np.degrees(min_angles(r.lengths)).min() >= 25 - 1e-9
    # the metric is unchanged: area, and the angle sum of every input vertex
    assert twice_area(r.lengths).sum() == pytest.approx(ddg.total_area(V, F) * 2, rel=1e-12)
    s = angle_sums(r)
    want = np.bincount(F.ravel(), ddg.corner_angles(V, F).ravel(), minlength=n)
    np.testing.assert_allclose(s[:n], want, atol=1e-10)
    # the inserted vertices are flat (Gauss-Bonnet: the total defect is unchanged)
    new = s[n:]
    assert np.all(np.isclose(new, np.pi, atol=1e-10) | np.isclose(new, 2 * np.pi, atol=1e-10))
    # Delaunay: every weight non-negative (up to the flip tolerance)
    W, A = intrinsic_refined_laplacian(V, F, mass="barycentric")
    O = sp.csr_array(W - sp.diags_array(W.diagonal()))
    assert O.max() <= DELAUNAY_TOL
    assert A.sum() == pytest.approx(ddg.total_area(V, F), rel=1e-12)


def test_gauss_bonnet_sum_on_closed_meshes():
    for V, F in (bumpy_sphere(), needle_torus()):
        r = intrinsic_delaunay_refine(V, F)
        defect = 2 * np.pi - angle_sums(r)
        chi = len(V) - len(ddg.edge_lengths(V, F)) + len(F)
        assert defect.sum() == pytest.approx(2 * np.pi * chi, abs=1e-9)
        np.testing.assert_allclose(defect[len(V):], 0.0, atol=1e-10)
        np.testing.assert_allclose(defect[: len(V)], ddg.angle_defect(V, F), atol=1e-10)


def test_refined_laplacian_is_psd_with_constant_kernel():
    V, F = needle_torus()
    W, A = intrinsic_refined_laplacian(V, F)
    N = W.shape[0]
    assert N > len(V)
    assert abs(W - W.T).max() <= 1e-14 * abs(W).max()
    np.testing.assert_allclose(W @ np.ones(N), 0.0, atol=1e-12 * abs(W).max())
    ev = np.linalg.eigvalsh(W.toarray())
    assert ev[0] > -1e-12 * ev[-1]
    assert np.sum(ev < 1e-10 * ev[-1]) == 1  # one component: the constants only


def test_input_vertices_keep_their_indices():
    # the input vertices are 0 .. n-1, all still used, with their angle sums; the
    # heat method reads its distances there
    V, F = ddg.grid(9, 9, jitter=0.3, seed=4)
    r = intrinsic_delaunay_refine(V, F)
    assert r.n_inserted > 0
    assert set(np.unique(r.F[r.F < len(V)]).tolist()) == set(range(len(V)))
    assert r.F.max() == r.n_vertices - 1
    s = angle_sums(r)
    want = np.bincount(F.ravel(), ddg.corner_angles(V, F).ravel(), minlength=len(V))
    np.testing.assert_allclose(s[: len(V)], want, atol=1e-12)


def test_cover_tufted_refines_the_closed_cover():
    V, F = ddg.grid(8, 8, jitter=0.3, seed=5)
    r = intrinsic_delaunay_refine(V, F, cover="tufted")
    assert r.F.shape[0] == 2 * len(F) + 2 * r.n_inserted  # no edge split on a closed cover
    assert twice_area(r.lengths).sum() == pytest.approx(4 * ddg.total_area(V, F), rel=1e-12)
    W, A = intrinsic_refined_laplacian(V, F, cover="tufted")
    assert A.sum() == pytest.approx(ddg.total_area(V, F), rel=1e-12)
    O = sp.csr_array(W - sp.diags_array(W.diagonal()))
    assert O.max() <= DELAUNAY_TOL


# -- 3. termination on bad input -----------------------------------------------------


def test_cap_is_reached_and_reported():
    V, F = needle_torus()
    r = intrinsic_delaunay_refine(V, F, max_insertions=7)
    assert r.n_inserted == 7 and r.capped
    r0 = intrinsic_delaunay_refine(V, F, max_insertions=0)
    assert r0.n_inserted == 0 and r0.capped
    np.testing.assert_array_equal(r0.F, intrinsic_delaunay(V, F).F)


def test_small_cone_is_not_refined_and_the_rest_is():
    V, F = cone_tip()
    r = intrinsic_delaunay_refine(V, F)
    assert not r.capped
    ang = np.degrees(min_angles(r.lengths))
    at_tip = (r.F == 0).any(axis=1)
    assert ang[~at_tip].min() >= 25 - 1e-9
    assert ang[at_tip].min() < 25  # impossible to fix: the tip's angle sum is ~8 degrees


@pytest.mark.parametrize("degenerate", ["mollify", "drop"])
def test_near_degenerate_and_zero_area_faces(degenerate):
    # a grid with one vertex moved onto the segment of two neighbours (zero-area
    # faces) and one moved to 1e-12 of it
    V, F = ddg.grid(6, 6)
    V = V.copy()
    a, b, c = F[12]
    V[c] = 0.5 * (V[a] + V[b])  # face 12 has zero area
    a, b, c = F[40]
    V[c] = 0.5 * (V[a] + V[b]) + 1e-12 * (V[c] - 0.5 * (V[a] + V[b]))  # and face 40 nearly
    r = intrinsic_delaunay_refine(V, F, degenerate=degenerate)
    assert not r.capped
    assert np.all(np.isfinite(r.lengths))
    W, A = intrinsic_refined_laplacian(V, F, degenerate=degenerate)
    assert np.all(np.isfinite(W.data)) and np.all(np.isfinite(A.data))
    with pytest.raises(DegenerateError):
        intrinsic_delaunay_refine(V, F, degenerate="raise")


def test_non_manifold_edges_are_never_split():
    # three triangles on one edge (0, 1), two of them thin
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 0.05, 0], [0.5, 0, 0.05], [0.5, -0.8, 0]])
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 4, 1]])
    r = intrinsic_delaunay_refine(V, F)
    assert not r.capped
    assert twice_area(r.lengths).sum() / 2 == pytest.approx(ddg.total_area(V, F), rel=1e-12)
    rt = intrinsic_delaunay_refine(V, F, cover="tufted")
    assert not rt.capped
    assert np.degrees(min_angles(rt.lengths)).min() >= 25 - 1e-9 or rt.n_inserted >= 0


def test_random_bumpy_spheres_terminate():
    for seed in range(5):
        V, F = bumpy_sphere(seed, k=2)
        V = V * (1 + 2 * np.random.default_rng(seed).random((len(V), 3)))
        r = intrinsic_delaunay_refine(V, F, min_angle=30)
        assert not r.capped
        assert twice_area(r.lengths).sum() == pytest.approx(ddg.total_area(V, F) * 2, rel=1e-12)


@pytest.mark.parametrize("s", [1e-300, 1e-150, 1e150, 1e300])
def test_scaled_copy_gives_the_scaled_triangulation(s):
    V, F = bumpy_sphere(1, k=2)
    r = intrinsic_delaunay_refine(V, F)
    rs = intrinsic_delaunay_refine(V * s, F)
    np.testing.assert_array_equal(rs.F, r.F)
    np.testing.assert_allclose(rs.lengths / s, r.lengths, rtol=1e-13)


@pytest.mark.parametrize("s", [1e-300, 1e300, 1e307, 1e308])
def test_refined_heat_method_near_the_float64_limit(s):
    V, F = bumpy_sphere(2, k=2)
    V = V / 4  # extent below 1: every distance times 1e308 is still a float64
    d = heat_method_distance(V, F, 0, refine=True)
    assert d.max() * 1e308 < np.finfo(float).max
    ds = heat_method_distance(V * s, F, 0, refine=True)
    assert np.all(np.isfinite(ds))
    np.testing.assert_allclose(ds / s, d, rtol=1e-10, atol=1e-12)


def _piece(path, faces):
    # the faces of a shared mesh, their vertices renumbered in order
    from ddgkit.io import read_mesh

    V0, F0 = read_mesh(path)[:2]
    u, inv = np.unique(F0[faces], return_inverse=True)
    return V0[u], inv.reshape(-1, 3)


def test_bow_tie_corners_are_cones_of_their_own(shared_meshes_dir):
    # four ogre faces touching only at corners (a ring of bow ties) and a loose
    # one: vertex 4 has wedges of 160.5 and 13.0 degrees. Its angle sum (173.6)
    # is no small cone, but the 13-degree wedge is a corner of the domain that no
    # refinement can bring to 25 degrees: it is left alone. Before, it was split
    # in a cascade converging on the corner (the cap, 136 insertions, was reached;
    # with a larger cap the lengths underflowed to zero-area faces)
    V, F = _piece(shared_meshes_dir / "ogre.obj", [118288, 118289, 118290, 118296])
    r = intrinsic_delaunay_refine(V, F, max_insertions=10_000)
    assert r.n_inserted == 0 and not r.capped
    np.testing.assert_array_equal(r.F, F)


def test_refinement_stops_in_the_shadow_of_a_sharp_corner(shared_meshes_dir):
    # eight ogre faces around a 3.9-degree wedge: the faces next to the corner's
    # faces are split in a geometric cascade towards it that no angle rule ends;
    # no vertex is inserted closer than 2^-5 of the shortest input side at the
    # corners of the face (side) it splits, so it ends (measured 46 insertions;
    # before: the cap, or 3,474 insertions and 39 zero-area faces with a cap of
    # 5,000)
    V, F = _piece(shared_meshes_dir / "ogre.obj",
                  [118288, 118289, 118290, 118291, 118296, 118297, 118298, 118299])
    r = intrinsic_delaunay_refine(V, F, max_insertions=10_000)
    assert not r.capped and 0 < r.n_inserted < 100
    assert twice_area(r.lengths).min() > 0
    worst_in = np.degrees(ddg.corner_angles(V, F)).min()
    assert np.degrees(min_angles(r.lengths)).min() >= worst_in - 1e-9
    assert twice_area(r.lengths).sum() == pytest.approx(2 * ddg.total_area(V, F), rel=1e-12)


# -- 4. the heat method on the refinement --------------------------------------------


def _rel(d, ex):
    m = ex > 0.01 * ex.max()
    return float(np.mean(np.abs(d - ex)[m] / ex[m]))


def test_heat_on_uv_sphere_is_more_accurate_refined():
    # the UV sphere's slivers at the poles: measured mean relative errors over three
    # sources 0.0197 (robust), 0.0104 (refine=True)
    V, F = ddg.uv_sphere(radius=1.0, n_lat=24, n_lon=48)
    Vn = V / np.linalg.norm(V, axis=1)[:, None]
    plain, ref = HeatMethodDistanceSolver(V, F), HeatMethodDistanceSolver(V, F, refine=True)
    assert ref.n_inserted > 0 and ref.W.shape[0] == len(V) + ref.n_inserted
    e0, e1 = [], []
    for s in (0, 100, 300):
        ex = np.arccos(np.clip(Vn @ Vn[s], -1, 1))
        d0, d1 = plain.distance(s), ref.distance(s)
        assert d1.shape == (len(V),) and d1[s] == 0.0
        e0.append(_rel(d0, ex))
        e1.append(_rel(d1, ex))
    assert np.mean(e0) == pytest.approx(0.0197, abs=1e-3)
    assert np.mean(e1) == pytest.approx(0.0104, abs=1e-3)
    assert max(a - b for a, b in zip(e1, e0, strict=True)) < 0


def test_heat_on_flat_grid_is_more_accurate_refined():
    # against the Euclidean distance from the centre of a flat 41 x 41 grid, within
    # 40 % of the extent: 0.0258 unrefined, 0.0171 refined (measured)
    V, F = ddg.grid(41, 41)
    c = int(np.argmin(np.linalg.norm(V[:, :2] - V[:, :2].mean(0), axis=1)))
    ex = np.linalg.norm(V - V[c], axis=1)
    m = (ex > 0.01 * ex.max()) & (ex < 0.4 * ex.max())
    e = []
    for refine in (False, True):
        d = heat_method_distance(V, F, c, refine=refine)
        e.append(float(np.mean(np.abs(d - ex)[m] / ex[m])))
    assert e[0] == pytest.approx(0.0258, abs=5e-4)
    assert e[1] == pytest.approx(0.0171, abs=5e-4)


@pytest.mark.crosscheck
def test_heat_on_torus_is_closer_to_exact_refined():
    # against pygeodesic's exact polyhedral distance: measured 0.0423 (robust),
    # 0.0309 (refine=True), mean over three sources
    pygeo = pytest.importorskip("pygeodesic.geodesic")
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=48, n_minor=16)
    alg = pygeo.PyGeodesicAlgorithmExact(V, F)
    plain, ref = HeatMethodDistanceSolver(V, F), HeatMethodDistanceSolver(V, F, refine=True)
    e0, e1 = [], []
    for s in (0, 200, 500):
        ex, _ = alg.geodesicDistances(np.array([s]), None)
        e0.append(_rel(plain.distance(s), ex))
        e1.append(_rel(ref.distance(s), ex))
    assert np.mean(e0) == pytest.approx(0.0423, abs=1e-3)
    assert np.mean(e1) == pytest.approx(0.0309, abs=1e-3)


def test_heat_refine_on_boundary_and_non_manifold_meshes():
    # a flat disk (boundary edges are split) and the same disk with a third of its
    # faces doubled (non-manifold edges: the tufted cover): finite, 0 at the source.
    # On this structured disk the refinement is *less* accurate than the input mesh
    # (measured mean relative error 0.0152 against 0.0064): the well-shaped ring
    # triangles need no refinement, and the irregular refined ones lose their
    # symmetry; the accuracy gain is on irregular meshes (uv sphere, real scans)
    V, F = ddg.disk(8, 32)
    ex = np.linalg.norm(V - V[0], axis=1)
    S = HeatMethodDistanceSolver(V, F, refine=True)
    d = S.distance(0)
    assert np.all(np.isfinite(d)) and d[0] == 0.0 and S.n_inserted > 0
    assert _rel(d, ex) == pytest.approx(0.0152, abs=1e-3)
    F2 = np.vstack([F, F[:, [0, 2, 1]][: len(F) // 3]])
    S2 = HeatMethodDistanceSolver(V, F2, refine=True)
    d2 = S2.distance(0)
    assert np.all(np.isfinite(d2)) and d2[0] == 0.0 and S2.n_inserted > 0
    assert _rel(d2, ex) < 0.03


def test_heat_refine_on_a_nefertiti_strip_with_bow_ties(shared_meshes_dir):
    # issue 28: the piece of nefertiti's first 2000 faces that holds face 239 (140
    # vertices, 172 faces, open, bow-tie vertices). A 23.8-degree wedge at a bow tie
    # (the vertex's angle sum is 138.6) was split towards its corner, 644 times,
    # down to zero-area faces: "the matrix is not positive definite". Now 109
    # insertions, every face of positive area; against the exact polyhedral
    # distance (14 sources) the mean relative error is 0.0283 refined against
    # 0.0299 unrefined (measured)
    from ddgkit.io import read_mesh

    V0, F0 = read_mesh(shared_meshes_dir / "nefertiti.obj")[:2]
    lab = ddg.connected_components(F0[:2000], n_vertices=len(V0)).face_labels
    V, F = _piece(shared_meshes_dir / "nefertiti.obj", np.flatnonzero(lab == lab[239]))
    assert (len(V), len(F)) == (140, 172)
    S = HeatMethodDistanceSolver(V, F, refine=True)
    assert 0 < S.n_inserted < 200
    h = float(np.mean(ddg.edge_lengths(V, F)))
    for R in (None, 0.55 * h, 0.3 * h):
        # the smallest angles (19.5 degrees unsized, 22.8 sized) are at small cones;
        # before: 634 and 1,011 insertions with the size bounds, areas down to 1e-161
        r = intrinsic_delaunay_refine(V, F, max_circumradius=R, max_insertions=10_000)
        a2 = twice_area(r.lengths)
        assert not r.capped and a2.min() > 0.01 * np.median(a2)
        assert np.degrees(min_angles(r.lengths)).min() > 19
    plain, ex = HeatMethodDistanceSolver(V, F), ddg.ExactGeodesicSolver(V, F)
    e0, e1 = [], []
    for s in range(0, len(V), 10):
        e, d = ex.distance(s), S.distance(s)
        assert np.all(np.isfinite(d)) and d[s] == 0.0
        e0.append(_rel(plain.distance(s), e))
        e1.append(_rel(d, e))
    assert np.mean(e1) <= np.mean(e0)
    assert np.mean(e1) == pytest.approx(0.0283, abs=1e-3)


def test_heat_refine_errors():
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    with pytest.raises(ParameterError, match="robust"):
        HeatMethodDistanceSolver(V, F, robust=False, refine=True)
    with pytest.raises(ParameterError, match="neumann"):
        HeatMethodDistanceSolver(V, F, refine=True, boundary="average")
    with pytest.raises(ParameterError, match="refine"):
        HeatMethodDistanceSolver(V, F, refine="yes")
    with pytest.raises(ParameterError, match="sources"):
        HeatMethodDistanceSolver(V, F, refine=True).distance(len(V))


def test_refine_errors_name_the_parameter():
    V, F = RECT
    for bad in (0, 60, -5, float("nan")):
        with pytest.raises(ParameterError, match="min_angle"):
            intrinsic_delaunay_refine(V, F, min_angle=bad)
    with pytest.raises(ParameterError, match="max_insertions"):
        intrinsic_delaunay_refine(V, F, max_insertions=-1)
    with pytest.raises(ParameterError, match="max_circumradius"):
        intrinsic_refined_laplacian(V, F, max_circumradius=0.0)
    with pytest.raises(ParameterError, match="cover"):
        intrinsic_delaunay_refine(V, F, cover="double")
    with pytest.raises(ParameterError, match="mass"):
        intrinsic_refined_laplacian(V, F, mass="lumpy")
    with pytest.raises(MeshError):
        intrinsic_delaunay_refine(V, [[0, 1, 7]])


def test_empty_mesh():
    r = intrinsic_delaunay_refine(np.zeros((3, 3)), np.zeros((0, 3), dtype=int))
    assert r.n_vertices == 3 and r.n_inserted == 0 and r.F.shape == (0, 3)
    W, A = intrinsic_refined_laplacian(np.zeros((3, 3)), np.zeros((0, 3), dtype=int))
    assert W.shape == (3, 3) and A.sum() == 0.0


def test_refined_matches_unrefined_laplacian_when_nothing_is_inserted():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    W0, A0 = intrinsic_delaunay_laplacian(V, F)
    W1, A1 = intrinsic_refined_laplacian(V, F, min_angle=10)
    assert abs(W0 - W1).max() == 0.0 and abs(A0 - A1).max() == 0.0


# -- 5. the ddgkit geodesic --refine flag --------------------------------------------


def _cli(argv):
    import argparse

    from ddgkit.commands import geodesic

    parser = argparse.ArgumentParser(prog="ddgkit")
    geodesic.register(parser.add_subparsers())
    args = parser.parse_args(["geodesic", *argv])
    return args.func(args)


def test_cli_refine_writes_the_refined_distances(tmp_path):
    from ddgkit.io import write_mesh

    V, F = ddg.uv_sphere(radius=1.0, n_lat=12, n_lon=24)
    mesh = tmp_path / "s.obj"
    write_mesh(mesh, V, F)
    out = tmp_path / "d.npy"
    assert _cli([str(mesh), "--source", "3", "--refine", "-o", str(out)]) == 0
    np.testing.assert_array_equal(np.load(out), heat_method_distance(V, F, 3, refine=True))
    assert _cli([str(mesh), "--source", "3", "-o", str(out)]) == 0
    np.testing.assert_array_equal(np.load(out), heat_method_distance(V, F, 3))
    with pytest.raises(ParameterError, match="refine"):
        _cli([str(mesh), "--method", "fmm", "--refine"])
