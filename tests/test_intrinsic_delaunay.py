"""Tests for ddgkit.operators.intrinsic_delaunay: edge flips and the IDT Laplacian (S15)."""

import functools

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import example, given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DegenerateError, MeshError, ParameterError
from ddgkit.operators import (
    cotan_laplacian,
    cotan_laplacian_intrinsic,
    intrinsic_delaunay,
    intrinsic_delaunay_laplacian,
    intrinsic_delaunay_laplacian_intrinsic,
    intrinsic_delaunay_lengths,
    mass_matrix,
)
from ddgkit.operators.intrinsic_delaunay import DELAUNAY_TOL


def relmax(M):
    return abs(M).max()


def off_diagonal(W):
    O = sp.csr_array(W - sp.diags_array(W.diagonal(), dtype=np.float64))
    O.eliminate_zeros()
    return O


def interior_edge_weights(tri, n):
    """(cot a + cot b)/2 on every interior edge of an intrinsic triangulation."""
    W = cotan_laplacian_intrinsic(tri.lengths, tri.F, n_vertices=n)
    return W


def obtuse_meshes():
    """Meshes with non-Delaunay edges (plain uv spheres and tori are not: their quads are
    isosceles trapezoids, cocircular, so their diagonals have weight exactly 0)."""
    Vi, Fi = ddg.icosphere(radius=1.0, subdivisions=2)
    Vu, Fu = ddg.uv_sphere(radius=1.0, n_lat=10, n_lon=12)
    Vt, Ft = ddg.torus(major=2.0, minor=0.5, n_major=40, n_minor=8)
    Vt = Vt + np.random.default_rng(0).normal(size=Vt.shape) * 0.03
    return {
        "jittered_grid": ddg.grid(14, 14, jitter=0.3, seed=7),
        "ellipsoid": (Vi * [3.0, 1.0, 0.5], Fi),
        "stretched_uv_sphere": (Vu * [3.0, 1.0, 1.0], Fu),  # long thin caps at the poles
        "jittered_torus": (Vt, Ft),
    }


@functools.cache
def _shared(path):
    import ddgkit.io as io
    return io.read_mesh(path, triangulate=True)


# -- 1. by hand ---------------------------------------------------------------


def test_one_flip_by_hand():
    # the edge (0, 2) sees two obtuse angles (~157 degrees); the flip gives the diagonal 1-3,
    # of length 0.4, and two triangles (1, 2, 3) and (3, 0, 1)
    V = [[0, 0, 0], [1, -0.2, 0], [2, 0, 0], [1, 0.2, 0]]
    F = [[0, 1, 2], [0, 2, 3]]
    tri = intrinsic_delaunay(V, F)
    assert tri.n_flips == 1
    assert tri.F.tolist() == [[1, 2, 3], [3, 0, 1]]
    np.testing.assert_allclose(tri.lengths, ddg.face_edge_lengths(V, tri.F), rtol=1e-14)
    W, A = intrinsic_delaunay_laplacian(V, F)
    assert off_diagonal(W).max() <= 0
    # the flipped triangulation is a planar one: W equals the cotan matrix of the new faces
    assert relmax(W - cotan_laplacian(V, tri.F)) <= 1e-14 * relmax(W)


def test_non_convex_looking_quad_on_a_bent_surface():
    # a hinge folded by 90 degrees: the flip happens in the intrinsic (unfolded) quad,
    # so the new diagonal is longer than the straight 3D chord between 1 and 3
    V = np.array([[0, 0, 0], [1, -0.2, 0], [2, 0, 0], [1, 0, 0.2]])
    tri = intrinsic_delaunay(V, [[0, 1, 2], [0, 2, 3]])
    assert tri.n_flips == 1
    assert tri.lengths[0, 1] == pytest.approx(0.4, rel=1e-14)
    assert tri.lengths[0, 1] > np.linalg.norm(V[1] - V[3])


# -- 3. identities and properties on meshes with obtuse triangles ------------------------


@pytest.mark.parametrize("name", sorted(obtuse_meshes()))
def test_all_interior_weights_become_non_negative(name):
    V, F = obtuse_meshes()[name]
    n = len(V)
    O0 = off_diagonal(cotan_laplacian(V, F))
    assert O0.max() > 1e-3  # the input really has negative cotan weights
    tri = intrinsic_delaunay(V, F)
    assert tri.n_flips > 0
    W, A = intrinsic_delaunay_laplacian(V, F)
    assert isinstance(W, sp.csr_array) and isinstance(A, sp.csr_array)
    # interior edges: (cot a + cot b)/2 >= -tol/2; boundary edges are never flipped
    boundary = ddg.boundary_vertex_mask(F, n_vertices=n)
    O = off_diagonal(W).tocoo()
    inner = ~(boundary[O.row] & boundary[O.col])
    assert O.data[inner].max() <= DELAUNAY_TOL
    assert relmax(W - W.T) <= 1e-15 * relmax(W)
    np.testing.assert_allclose(W @ np.ones(n), 0.0, atol=1e-13 * relmax(W))
    assert A.sum() == pytest.approx(ddg.total_area(V, F), rel=1e-13)
    np.testing.assert_allclose(ddg.face_areas_intrinsic(tri.lengths, tri.F, n_vertices=n).sum(),
                               ddg.total_area(V, F), rtol=1e-13)
    assert np.linalg.eigvalsh(W.toarray())[0] >= -1e-10 * relmax(W)


@pytest.mark.parametrize("name", sorted(obtuse_meshes()))
def test_gauss_curvature_is_unchanged_by_flips(name):
    # the metric is kept, so every vertex keeps its angle sum
    V, F = obtuse_meshes()[name]
    n = len(V)
    tri = intrinsic_delaunay(V, F)
    before = np.bincount(F.ravel(), ddg.corner_angles(V, F).ravel(), minlength=n)
    after = np.bincount(tri.F.ravel(),
                        ddg.corner_angles_intrinsic(tri.lengths, tri.F, n_vertices=n).ravel(),
                        minlength=n)
    np.testing.assert_allclose(after, before, rtol=1e-12)


def test_flat_mesh_gives_the_delaunay_triangulation_of_its_points():
    # intrinsic Delaunay of a planar mesh with a convex boundary = Delaunay of the point set
    from scipy.spatial import Delaunay

    for seed in range(3):
        V, F = ddg.grid(12, 12, jitter=0.3, seed=seed)
        W, _ = intrinsic_delaunay_laplacian(V, F)
        Wd = cotan_laplacian(V, Delaunay(V[:, :2]).simplices)
        assert relmax(W - Wd) <= 1e-13 * relmax(W)


def test_linear_precision_on_flat_meshes(flat_grid):
    V, F = flat_grid
    inner = ~ddg.boundary_vertex_mask(F, n_vertices=len(V))
    W, _ = intrinsic_delaunay_laplacian(V, F)
    np.testing.assert_allclose((W @ V[:, :2])[inner], 0.0, atol=1e-12 * relmax(W))


def test_delaunay_mesh_is_left_exactly_alone():
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    tri = intrinsic_delaunay(V, F)
    assert tri.n_flips == 0
    np.testing.assert_array_equal(tri.F, F)
    np.testing.assert_array_equal(tri.lengths, ddg.face_edge_lengths(V, F))
    for mass in ("voronoi", "barycentric", "consistent"):
        W, A = intrinsic_delaunay_laplacian(V, F, mass=mass)
        assert relmax(W - cotan_laplacian(V, F)) == 0
        assert relmax(A - mass_matrix(V, F, kind=mass)) == 0


def test_flipping_twice_changes_nothing():
    V, F = obtuse_meshes()["jittered_torus"]
    tri = intrinsic_delaunay(V, F)
    again = intrinsic_delaunay_lengths(tri.lengths, tri.F, n_vertices=len(V))
    assert again.n_flips == 0


def test_extrinsic_and_intrinsic_routes_agree():
    V, F = obtuse_meshes()["jittered_grid"]
    W, A = intrinsic_delaunay_laplacian(V, F)
    W2, A2 = intrinsic_delaunay_laplacian_intrinsic(ddg.face_edge_lengths(V, F), F,
                                                    n_vertices=len(V))
    assert relmax(W - W2) <= 1e-13 * relmax(W)
    assert relmax(A - A2) <= 1e-13 * relmax(A)


def test_multi_edges_and_self_loops_are_handled():
    # a low-valence closed mesh (a tetrahedron squashed flat) forces flips that create
    # faces sharing two edges; the result must stay a valid triangulation of the same area
    V = np.array([[0, 0, 0], [4, 0, 0], [2, 3, 0], [2, 1, 0.05]], dtype=float)
    F = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]
    tri = intrinsic_delaunay(V, F)
    n = len(V)
    assert tri.n_flips >= 1
    # two faces now span the same three vertices: the edges are multi-edges
    assert len({tuple(sorted(f)) for f in tri.F.tolist()}) < len(F)
    W, A = intrinsic_delaunay_laplacian(V, F)
    assert np.isfinite(W.data).all()
    assert A.sum() == pytest.approx(ddg.total_area(V, F), rel=1e-12)
    assert off_diagonal(W).max() <= DELAUNAY_TOL
    assert ddg.triangle_inequality_violations(tri.lengths, tri.F, n_vertices=n).size == 0


# -- shared meshes --------------------------------------------------------------------------


@pytest.mark.shared_meshes
@pytest.mark.parametrize("name", ["spot.obj", "fandisk.obj", "stanford-bunny.obj"])
def test_real_meshes(shared_meshes_dir, name):
    V, F = _shared(str(shared_meshes_dir / name))
    n = len(V)
    W, A = intrinsic_delaunay_laplacian(V, F)
    from ddgkit.mesh.edges import edge_topology

    t = edge_topology(F, n_vertices=n)
    special = np.zeros(n, dtype=bool)  # endpoints of boundary / non-manifold edges
    special[t.E[t.edge_face_count != 2].ravel()] = True
    O = off_diagonal(W).tocoo()
    ok = ~(special[O.row] & special[O.col])
    assert O.data[ok].max() <= DELAUNAY_TOL
    assert relmax(W - W.T) <= 1e-15 * relmax(W)
    np.testing.assert_allclose(W @ np.ones(n), 0.0, atol=1e-12 * relmax(W))
    assert A.sum() == pytest.approx(ddg.total_area(V, F), rel=1e-12)


# -- cross-check ---------------------------------------------------------------------------------


@pytest.mark.crosscheck
@pytest.mark.parametrize("name", sorted(obtuse_meshes()))
def test_matches_robust_laplacian(name):
    rl = pytest.importorskip("robust_laplacian")
    V, F = obtuse_meshes()[name]
    # robust-laplacian mollifies by default; switch it off (these meshes need none)
    L, M = rl.mesh_laplacian(np.asarray(V), np.asarray(F), mollify_factor=0.0)
    W, A = intrinsic_delaunay_laplacian(V, F, mass="barycentric")
    assert relmax(sp.csr_array(L) - W) <= 1e-12 * relmax(W)
    # the Laplacian is unique, the triangulation is not where four vertices are cocircular
    # (the symmetric ellipsoid and uv sphere): then the barycentric masses may differ
    assert M.sum() == pytest.approx(A.sum(), rel=1e-13)
    if name.startswith("jittered"):
        assert relmax(sp.csr_array(M) - A) <= 1e-12 * relmax(A)


# -- degenerate input and errors ------------------------------------------------------------------


def test_degenerate_input():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, -1, 0]])
    F = [[0, 1, 3], [1, 0, 2], [0, 4, 2]]
    W, A = intrinsic_delaunay_laplacian(V, F)
    assert np.isfinite(W.data).all() and np.isfinite(A.data).all()
    with pytest.raises(DegenerateError, match="face 1 "):
        intrinsic_delaunay(V, F, degenerate="raise")
    Wd, Ad = intrinsic_delaunay_laplacian(V, F, degenerate="drop")
    assert np.isfinite(Wd.data).all()


def test_round_cap_is_enforced():
    V, F = obtuse_meshes()["ellipsoid"]
    with pytest.raises(ParameterError, match="max_rounds"):
        intrinsic_delaunay(V, F, max_rounds=1)
    with pytest.raises(ParameterError, match="max_rounds"):
        intrinsic_delaunay(V, F, max_rounds=0)


def test_errors_name_the_culprit():
    with pytest.raises(MeshError, match=r"face 0 .*vertex 3"):
        intrinsic_delaunay(np.eye(3), [[0, 1, 3]])
    with pytest.raises(MeshError, match=r"face 0"):
        intrinsic_delaunay_lengths([[1, 1, -1]], [[0, 1, 2]], n_vertices=3)
    with pytest.raises(ParameterError, match="mass"):
        intrinsic_delaunay_laplacian(np.eye(3), [[0, 1, 2]], mass="lumped")


def test_non_manifold_and_misoriented_edges_are_never_flipped():
    # edge (0, 2) is shared by three faces, each seeing an obtuse angle; edge (4, 5)-(4, 6)
    # pairs are shared by two faces with opposite orientations. Neither may be flipped.
    V = np.array([[0, 0, 0], [1, -0.2, 0], [2, 0, 0], [1, 0.2, 0], [1, 0, 0.2],
                  [5, 0, 0], [6, -0.2, 0], [7, 0, 0], [6, 0.2, 0]], dtype=float)
    F = [[0, 1, 2], [0, 2, 3], [2, 0, 4],  # three faces on edge (0, 2)
         [5, 6, 7], [5, 8, 7]]             # (5, 7) shared with inconsistent orientation
    tri = intrinsic_delaunay(V, F)
    assert tri.n_flips == 0
    np.testing.assert_array_equal(tri.F, F)
    W, A = intrinsic_delaunay_laplacian(V, F)
    assert relmax(W - cotan_laplacian(V, F)) == 0


# -- 4. property-based: random bumpy spheres in random poses ----------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_random_bumpy_spheres_in_random_poses(seed, scale):
    rng = np.random.default_rng(seed)
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    n = len(V)
    # radial bumps and tangential shuffles make many obtuse, non-Delaunay triangles
    V = V * rng.uniform(0.7, 1.3, size=(n, 1)) + rng.normal(scale=0.06, size=V.shape)
    tri = intrinsic_delaunay(V, F)
    W, A = intrinsic_delaunay_laplacian(V, F)
    # closed mesh: every edge is flippable, so every weight ends up non-negative
    assert cotan_laplacian(V, F).toarray().max(initial=0, where=~np.eye(n, dtype=bool)) > 0
    assert off_diagonal(W).max() <= DELAUNAY_TOL / 2
    # the metric is kept: angle sums and total area are unchanged
    before = np.bincount(F.ravel(), ddg.corner_angles(V, F).ravel(), minlength=n)
    after = np.bincount(tri.F.ravel(),
                        ddg.corner_angles_intrinsic(tri.lengths, tri.F, n_vertices=n).ravel(),
                        minlength=n)
    np.testing.assert_allclose(after, before, rtol=1e-10)
    assert A.sum() == pytest.approx(ddg.total_area(V, F), rel=1e-12)
    # similarity invariance: W unchanged, A scaled by s^2 (the flip count may differ
    # on a cocircular quad, where either diagonal gives the same W)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    V1 = scale * V @ Q.T + rng.normal(size=3)
    W1, A1 = intrinsic_delaunay_laplacian(V1, F)
    assert relmax(W1 - W) <= 1e-8 * relmax(W)
    assert relmax(A1 - scale**2 * A) <= 1e-8 * scale**2 * relmax(A)


@settings(max_examples=60, deadline=None)
@example([0.3, 0.25], [1.2, 1.3])  # a flip: the angles at p and s are obtuse
@example([0.9, 0.9], [0.5, 0.5])  # Delaunay already: no flip
@given(st.lists(st.floats(0.05, 1.0), min_size=2, max_size=2),
       st.lists(st.floats(0.05, 3.1), min_size=2, max_size=2))
def test_new_diagonal_follows_the_law_of_cosines(sides, angles):
    # Quad p, q, s, r laid out around vertex q: |qp| = a at angle alpha above the
    # shared edge qr (length 1) and |qs| = b at angle beta below it. When
    # alpha + beta < pi the flip (if it happens) gives, by the law of cosines at q,
    #     |ps|^2 = a^2 + b^2 - 2 a b cos(alpha + beta).
    # Only lengths go in, so this checks the flip formula without any layout.
    (a, b), (alpha, beta) = sides, angles
    if alpha + beta > 3.0:
        return
    p = a * np.array([np.cos(alpha), np.sin(alpha)])
    s = b * np.array([np.cos(beta), -np.sin(beta)])
    r = np.array([1.0, 0.0])
    l_pr, l_sr = np.linalg.norm(p - r), np.linalg.norm(s - r)
    if min(l_pr, l_sr, np.sin(alpha) * a, np.sin(beta) * b) < 1e-2:
        return  # keep both triangles well shaped
    # faces f = (p, q, r) and g = (s, r, q) as vertices 0, 1, 2, 3 = p, q, r, s
    F = [[0, 1, 2], [3, 2, 1]]
    l = [[1.0, l_pr, a], [1.0, b, l_sr]]
    tri = intrinsic_delaunay_lengths(l, F, n_vertices=4)
    # Delaunay test for edge qr: the angles at p and s opposite it
    q = np.zeros(2)
    ang_p = np.arccos(np.clip((q - p) @ (r - p) / (a * l_pr), -1, 1))
    ang_s = np.arccos(np.clip((q - s) @ (r - s) / (b * l_sr), -1, 1))
    if ang_p + ang_s < np.pi - 1e-9:
        assert tri.n_flips == 0
        return
    if ang_p + ang_s < np.pi + 1e-9:
        return  # cocircular to rounding: either choice is right
    assert tri.n_flips == 1
    expect = np.sqrt(a * a + b * b - 2 * a * b * np.cos(alpha + beta))
    # the side joining vertices 0 (p) and 3 (s), seen from both new faces
    ends = np.sort(np.stack([np.roll(tri.F, -1, axis=1), np.roll(tri.F, -2, axis=1)], -1), -1)
    diag = tri.lengths[(ends == [0, 3]).all(axis=-1)]
    assert diag.size == 2
    np.testing.assert_allclose(diag, expect, rtol=1e-12)
    # the metric is kept: total area unchanged
    assert ddg.face_areas_intrinsic(tri.lengths, tri.F, n_vertices=4).sum() == pytest.approx(
        ddg.face_areas_intrinsic(l, F, n_vertices=4).sum(), rel=1e-12
    )
