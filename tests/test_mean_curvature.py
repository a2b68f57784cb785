"""Tests for ddgkit.curvature.mean (SCOPE S13 and the A^-1 W V = 2 H N convention)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.curvature import integrated_mean_curvature, mean_curvature, mean_curvature_normal
from ddgkit.errors import DegenerateError, MeshError, NonManifoldError, ParameterError
from ddgkit.geometry.normals import vertex_normals

TETRA_V = np.array([[1.0, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]])
TETRA_F = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
METHODS = ("cotan", "dihedral")


def cube():
    V = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    F = np.array(
        [
            [0, 1, 3],
            [0, 3, 2],
            [4, 6, 7],
            [4, 7, 5],
            [0, 4, 5],
            [0, 5, 1],
            [2, 3, 7],
            [2, 7, 6],
            [0, 2, 6],
            [0, 6, 4],
            [1, 5, 7],
            [1, 7, 3],
        ]
    )
    return V, F


def torus_closed_form(R, r, nu, nv):
    V, F = ddg.torus(major=R, minor=r, n_major=nu, n_minor=nv)
    v = 2 * np.pi * (np.arange(len(V)) % nv) / nv
    return V, F, (R + 2 * r * np.cos(v)) / (2 * r * (R + r * np.cos(v)))


# -- 1. by hand ------------------------------------------------------------------------


def test_cube_edge_form_by_hand():
    # each vertex meets three cube edges of length 1 bent by pi/2 (the face
    # diagonals are flat): H_i = (1/4) * 3 * 1 * pi/2 = 3 pi / 8
    V, F = cube()
    np.testing.assert_allclose(integrated_mean_curvature(V, F), 3 * np.pi / 8, atol=1e-15)


def test_tetrahedron_edge_form_by_hand():
    # three edges of length 2 sqrt 2, each bent by pi - arccos(1/3)
    expect = 0.25 * 3 * 2 * np.sqrt(2) * (np.pi - np.arccos(1 / 3))
    np.testing.assert_allclose(integrated_mean_curvature(TETRA_V, TETRA_F), expect, rtol=1e-15)


def test_pyramid_apex_mean_curvature_normal_by_hand():
    # apex (0, 0, h) over the square with corners (+-1, 0, 0), (0, +-1, 0). By
    # symmetry every angle opposite a spoke (apex, j) is the base-corner angle
    # between a base edge and a slant edge, so (W V)_apex = (1/2) sum_j 2 cot (p0 - p_j).
    h = 0.5
    V = np.array([[0, 0, h], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]], float)
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]])
    p1, p2, p0 = V[1], V[2], V[0]
    u, w = p2 - p1, p0 - p1
    cot = u @ w / np.linalg.norm(np.cross(u, w))
    WV0 = 0.5 * sum(2 * cot * (p0 - V[j]) for j in range(1, 5))  # two angles per spoke
    A0 = ddg.vertex_areas(V, F)[0]
    np.testing.assert_allclose(mean_curvature_normal(V, F)[0], WV0 / (2 * A0), atol=1e-15)
    assert mean_curvature_normal(V, F)[0, 2] > 0  # convex apex: outward (up)


# -- 2. closed forms: the pinned convention --------------------------------------------


@pytest.mark.parametrize("r", [0.5, 1.0, 3.0])
def test_sphere_convention(r):
    # A^-1 W V = 2 H N with outward N and H = 1/r > 0
    V, F = ddg.icosphere(radius=r, subdivisions=3)
    W, A = ddg.cotan_laplacian(V, F), ddg.vertex_areas(V, F)
    HN = mean_curvature_normal(V, F)
    np.testing.assert_allclose(2 * HN, (W @ V) / A[:, None], rtol=1e-10, atol=1e-12 / r)
    np.testing.assert_allclose(np.linalg.norm(HN, axis=1), 1 / r, rtol=1e-4)
    assert np.all(np.einsum("ij,ij->i", HN, V) > 0)  # outward
    np.testing.assert_allclose(mean_curvature(V, F), 1 / r, rtol=1e-4)  # measured 2.9e-5
    np.testing.assert_allclose(mean_curvature(V, F, method="dihedral"), 1 / r, rtol=5e-3)
    # integrated over the whole sphere: 4 pi r^2 * (1/r)
    for method in METHODS:
        assert integrated_mean_curvature(V, F, method=method).sum() == pytest.approx(
            4 * np.pi * r, rel=5e-3
        )


@pytest.mark.parametrize("method", METHODS)
def test_inward_orientation_flips_the_sign(method):
    V, F = ddg.icosphere(radius=2.0, subdivisions=2)
    np.testing.assert_allclose(
        mean_curvature(V, F[:, ::-1], method=method),
        -mean_curvature(V, F, method=method),
        atol=1e-13,
    )
    # the mean-curvature *normal* H N does not depend on the orientation
    np.testing.assert_allclose(
        mean_curvature_normal(V, F[:, ::-1]), mean_curvature_normal(V, F), atol=1e-13
    )


@pytest.mark.parametrize("r", [0.5, 2.0])
def test_cylinder_half_inverse_radius(r):
    V, F = ddg.cylinder(radius=r, height=2.0, n_around=48, n_height=9)
    inner = ~ddg.boundary_vertex_mask(F, n_vertices=len(V))
    # cotan: exact on this mesh (the quads are planar rectangles)
    np.testing.assert_allclose(mean_curvature(V, F)[inner], 1 / (2 * r), rtol=1e-12)
    # dihedral: (pi/n) / sin(pi/n) times 1/(2r), second order in 1/n
    np.testing.assert_allclose(
        mean_curvature(V, F, method="dihedral")[inner], 1 / (2 * r), rtol=1e-3
    )


def test_torus_pointwise_against_closed_form():
    V, F, H = torus_closed_form(2.0, 0.7, 96, 48)
    np.testing.assert_allclose(mean_curvature(V, F), H, atol=6e-4)  # measured 3.9e-4
    np.testing.assert_allclose(mean_curvature(V, F, method="dihedral"), H, atol=2e-3)  # 1.2e-3


def test_torus_with_negative_mean_curvature():
    # R = 1, r = 0.8: H < 0 where cos v < -R / 2r; the sign must follow
    V, F, H = torus_closed_form(1.0, 0.8, 96, 48)
    for method in METHODS:
        Hm = mean_curvature(V, F, method=method)
        strong = np.abs(H) > 0.1
        assert np.array_equal(np.sign(Hm[strong]), np.sign(H[strong]))
        # a fat torus: |H| reaches 1.9 on the inner equator, where the triangles are
        # 8 times longer than wide; measured errors 2.6e-2 (cotan), 2.1e-2 (dihedral)
        np.testing.assert_allclose(Hm, H, atol=3.5e-2)


def test_plane_is_zero(flat_grid):
    V, F = flat_grid
    for method in METHODS:
        np.testing.assert_allclose(mean_curvature(V, F, method=method), 0.0, atol=1e-12)
    # inside, the mean-curvature normal vanishes too (linear precision of W)
    inner = ~ddg.boundary_vertex_mask(F, n_vertices=len(V))
    np.testing.assert_allclose(mean_curvature_normal(V, F)[inner], 0.0, atol=1e-11)


# -- 3. identities ---------------------------------------------------------------------


def test_pointwise_times_area_is_integrated(mesh):
    V, F = mesh
    for method in METHODS:
        for kind in ("voronoi", "barycentric"):
            A = ddg.vertex_areas(V, F, kind=kind)
            np.testing.assert_allclose(
                mean_curvature(V, F, method=method, area=kind) * A,
                integrated_mean_curvature(V, F, method=method),
                rtol=1e-12,
                atol=1e-14,
            )


def test_cotan_integrated_is_the_normal_part_of_half_WV(mesh):
    V, F = mesh
    W = ddg.cotan_laplacian(V, F)
    N = vertex_normals(V, F)
    np.testing.assert_allclose(
        integrated_mean_curvature(V, F, method="cotan"),
        0.5 * np.einsum("ij,ij->i", W @ V, N),
        atol=1e-12,
    )


def test_unreferenced_vertex_gives_zero():
    V, F = ddg.icosphere(subdivisions=1)
    V = np.vstack([V, [np.nan, 1, 1]])
    for method in METHODS:
        H = mean_curvature(V, F, method=method)
        assert H[-1] == 0.0 and np.all(np.isfinite(H))
    assert mean_curvature_normal(V, F)[-1].tolist() == [0.0, 0.0, 0.0]


def test_translation_far_from_the_origin():
    # W V is summed from edge differences, so a large offset costs no digits
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    H0 = mean_curvature_normal(V, F)
    H1 = mean_curvature_normal(V + 1e6, F)  # positions keep ~1e-10 absolute accuracy
    np.testing.assert_allclose(H1, H0, atol=1e-6)


# -- 4. invariance, property based -----------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_rigid_motion_and_scaling(seed, scale):
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=8)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    V2 = scale * (V @ Q.T + rng.normal(size=3))
    for method in METHODS:
        np.testing.assert_allclose(
            mean_curvature(V2, F, method=method) * scale,
            mean_curvature(V, F, method=method),
            atol=1e-10,
        )
        np.testing.assert_allclose(
            integrated_mean_curvature(V2, F, method=method) / scale,
            integrated_mean_curvature(V, F, method=method),
            atol=1e-10,
        )
    np.testing.assert_allclose(
        mean_curvature_normal(V2, F) * scale, mean_curvature_normal(V, F) @ Q.T, atol=1e-10
    )


def test_relabelling_vertices_permutes(rng):
    # the edge numbering changes completely; per-vertex results just permute
    V, F = ddg.torus(n_major=12, n_minor=8)
    p = rng.permutation(len(V))
    inv = np.argsort(p)
    for method in METHODS:
        np.testing.assert_allclose(
            mean_curvature(V[p], inv[F], method=method),
            mean_curvature(V, F, method=method)[p],
            atol=1e-13,
        )
    np.testing.assert_allclose(
        mean_curvature_normal(V[p], inv[F]), mean_curvature_normal(V, F)[p], atol=1e-13
    )


# -- 5. convergence --------------------------------------------------------------------


def sphere_errors(method, area, levels=(2, 3, 4)):
    errs = []
    for k in levels:
        V, F = ddg.icosphere(radius=1.0, subdivisions=k)
        errs.append(np.abs(mean_curvature(V, F, method=method, area=area) - 1).max())
    return np.array(errs)


@pytest.mark.parametrize("method", METHODS)
def test_voronoi_second_order_on_icospheres(method):
    # measured: cotan 1.2e-4, 2.9e-5, 7.2e-6; dihedral 1.4e-2, 3.7e-3, 9.4e-4
    errs = sphere_errors(method, "voronoi")
    assert np.all(np.log2(errs[:-1] / errs[1:]) > 1.8)


@pytest.mark.parametrize("method", METHODS)
def test_barycentric_does_not_converge_pointwise_on_icospheres(method):
    # documented non-convergence: about 14-15 % at every level
    errs = sphere_errors(method, "barycentric")
    assert errs.min() > 0.1 and errs[-1] > 0.9 * errs[0]


def test_both_forms_agree_to_second_order_on_spheres():
    gaps = []
    for k in (2, 3, 4):
        V, F = ddg.icosphere(radius=1.0, subdivisions=k)
        gaps.append(np.abs(mean_curvature(V, F) - mean_curvature(V, F, method="dihedral")).max())
    assert np.all(np.log2(np.divide(gaps[:-1], gaps[1:])) > 1.8)


@pytest.mark.slow
def test_torus_second_order():
    errs = []
    for nu, nv in ((48, 24), (96, 48), (192, 96)):
        V, F, H = torus_closed_form(2.0, 0.7, nu, nv)
        errs.append([np.abs(mean_curvature(V, F, method=m) - H).max() for m in METHODS])
    errs = np.array(errs)
    assert np.all(np.log2(errs[:-1] / errs[1:]) > 1.8)


# -- degenerate input ------------------------------------------------------------------


def test_cap_triangle_inside_a_sphere_stays_finite():
    V, F = ddg.icosphere(subdivisions=2)
    a, b, c = F[0]
    m = len(V)
    V = np.vstack([V, (V[a] + V[b]) / 2])
    F = np.vstack([F[1:], [[a, m, c], [m, b, c], [m, a, b]]])
    for policy in ("mollify", "drop"):
        for method in METHODS:
            assert np.all(np.isfinite(mean_curvature(V, F, method=method, degenerate=policy)))
        assert np.all(np.isfinite(mean_curvature_normal(V, F, degenerate=policy)))
    # away from the cap the sphere is untouched
    far = np.linalg.norm(V - V[m], axis=1) > 0.8
    np.testing.assert_allclose(mean_curvature(V, F)[far], 1.0, rtol=3e-3)
    with pytest.raises(DegenerateError, match=rf"face {len(F) - 1} "):
        mean_curvature(V, F, degenerate="raise")


# -- 6. errors name the culprit --------------------------------------------------------


def test_errors():
    V, F = ddg.icosphere(subdivisions=0)
    with pytest.raises(ParameterError, match=r"dihedral"):
        mean_curvature(V, F, method="quadric")
    with pytest.raises(ParameterError, match=r"barycentric"):
        mean_curvature_normal(V, F, area="mixed")
    with pytest.raises(MeshError, match=r"face 1 .*vertex 99"):
        integrated_mean_curvature(V, [[0, 1, 2], [0, 1, 99]])
    Vn = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]])
    Fn = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    with pytest.raises(NonManifoldError, match=r"edge 0 \[0, 1\]"):
        mean_curvature(Vn, Fn, method="dihedral")
    assert np.all(np.isfinite(mean_curvature(Vn, Fn)))  # cotan needs no manifold


@pytest.mark.parametrize("s", [2.0**-700, 2.0**-990, 2.0**700, 2.0**990])
def test_pointwise_curvature_at_extreme_scales(s):
    # areas (s**2) under- or overflow here; the pointwise values must not:
    # they are the unit copy's times 1/s exactly (s a power of two)
    V, F = ddg.icosphere(1.0, 2)
    V = V * np.array([1.0, 0.8, 1.3])
    for fn in (
        lambda W: mean_curvature(W, F),
        lambda W: mean_curvature(W, F, method="dihedral"),
        lambda W: mean_curvature_normal(W, F),
        lambda W: ddg.principal_curvatures(W, F).k1,
        lambda W: ddg.principal_curvatures(W, F).k2,
        # the fit squares edge vectors and its eigenvalues square curvatures: done on the
        # unit-size copy (it returned zero curvatures at 2^700 before)
        lambda W: ddg.principal_curvatures(W, F, method="shape_operator").k1,
        lambda W: ddg.principal_curvatures(W, F, method="shape_operator").k2,
    ):
        unit = fn(V)
        got = fn(V * s)
        np.testing.assert_allclose(got * s, unit, rtol=1e-12, atol=1e-13 * np.abs(unit).max())
