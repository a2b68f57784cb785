"""Tests for ddgkit.geometry.normals (SCOPE S6, S9)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DegenerateError, MeshError, ParameterError
from ddgkit.geometry.normals import face_normals, vertex_normals, vertex_vector_areas

WEIGHTINGS = ("area", "vector_area", "angle", "mean_curvature", "uniform")


def rownorm(X):
    return np.linalg.norm(X, axis=1)


def corner_fan(a=1.0, b=2.0, c=3.0):
    # three right triangles at the origin, one in each coordinate plane
    V = np.array([[0.0, 0, 0], [a, 0, 0], [0, b, 0], [0, 0, c]])
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1]])
    return V, F


# -- 1. by hand ------------------------------------------------------------------------


def test_face_normal_follows_the_right_hand_rule():
    V = [[0, 0, 0], [2, 0, 0], [0, 3, 0]]
    np.testing.assert_array_equal(face_normals(V, [[0, 1, 2]]), [[0, 0, 1]])
    np.testing.assert_array_equal(face_normals(V, [[0, 2, 1]]), [[0, 0, -1]])


def test_corner_fan_weightings_by_hand():
    # faces (0,1,2), (0,2,3), (0,3,1) have normals +z, +x, +y and areas
    # ab/2 = 1, bc/2 = 3, ca/2 = 1.5; every corner angle at vertex 0 is 90 deg.
    V, F = corner_fan(1.0, 2.0, 3.0)
    area = np.array([3.0, 1.5, 1.0])  # weights of +x, +y, +z
    expect_area = area / np.linalg.norm(area)
    expect_equal = np.ones(3) / np.sqrt(3)
    np.testing.assert_allclose(vertex_normals(V, F, weighting="area")[0], expect_area, atol=1e-15)
    np.testing.assert_allclose(
        vertex_normals(V, F, weighting="vector_area")[0], expect_area, atol=1e-15
    )
    np.testing.assert_allclose(vertex_normals(V, F, weighting="angle")[0], expect_equal, atol=1e-15)
    np.testing.assert_allclose(
        vertex_normals(V, F, weighting="uniform")[0], expect_equal, atol=1e-15
    )
    # vector area of vertex 0's barycentric cell: a third of sum A_f N_f
    np.testing.assert_allclose(vertex_vector_areas(V, F)[0], area / 3, atol=1e-15)


def test_pyramid_apex_points_up_for_every_weighting():
    V = [[0, 0, 1], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
    F = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]]
    for w in WEIGHTINGS:
        np.testing.assert_allclose(vertex_normals(V, F, weighting=w)[0], [0, 0, 1], atol=1e-15)


def test_zero_area_face_has_zero_normal_and_no_weight():
    V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]]
    F = [[0, 1, 2], [0, 3, 1]]  # the second face is a segment
    N = face_normals(V, F)
    np.testing.assert_array_equal(N, [[0, 0, 1], [0, 0, 0]])
    for w in WEIGHTINGS:
        Nv = vertex_normals(V, F, weighting=w)
        assert np.all(np.isfinite(Nv))
        np.testing.assert_allclose(Nv[:3], [[0, 0, 1]] * 3, atol=1e-15)
        np.testing.assert_array_equal(Nv[3], [0, 0, 0])  # only on the flat face


def test_drop_policy_matches_mollify_for_normals():
    # mollification changes lengths, not positions: zero-area faces get a zero
    # normal under both policies, and the angle weights agree away from them
    V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]]
    F = [[0, 1, 2], [0, 3, 1]]
    np.testing.assert_array_equal(face_normals(V, F, degenerate="drop"), face_normals(V, F))
    for w in WEIGHTINGS:
        np.testing.assert_allclose(
            vertex_normals(V, F, weighting=w, degenerate="drop"),
            vertex_normals(V, F, weighting=w),
            atol=1e-15,
        )


def test_unreferenced_vertex_gets_zero_normal_even_if_not_finite():
    V, F = ddg.icosphere(subdivisions=1)
    V = np.vstack([V, [np.nan, 0, 0]])
    for w in WEIGHTINGS:
        N = vertex_normals(V, F, weighting=w)
        np.testing.assert_array_equal(N[-1], [0, 0, 0])
        np.testing.assert_allclose(rownorm(N[:-1]), 1.0, atol=1e-14)
    np.testing.assert_array_equal(vertex_vector_areas(V, F)[-1], [0, 0, 0])


# -- 2. closed forms -------------------------------------------------------------------


@pytest.mark.parametrize("w", WEIGHTINGS)
def test_sphere_normals_are_radial(w):
    V, F = ddg.icosphere(radius=2.0, subdivisions=3)
    N = vertex_normals(V, F, weighting=w)
    cos = np.einsum("ij,ij->i", N, V / 2.0)
    assert cos.min() > 1 - 1e-4  # within about 1 degree; all outward
    np.testing.assert_allclose(rownorm(face_normals(V, F)), 1.0, atol=1e-15)


def test_flat_grid_normals_are_up(flat_grid):
    V, F = flat_grid
    np.testing.assert_allclose(face_normals(V, F), np.tile([0, 0, 1.0], (len(F), 1)), atol=1e-15)
    for w in WEIGHTINGS:  # mean_curvature falls back to the area normal: W V = 0 here
        np.testing.assert_allclose(
            vertex_normals(V, F, weighting=w), [[0, 0, 1.0]] * len(V), atol=1e-12
        )


def torus_exact_normals(R, r, nu, nv):
    i = np.arange(nu * nv)
    u, v = 2 * np.pi * (i // nv) / nu, 2 * np.pi * (i % nv) / nv
    N = np.stack([np.cos(v) * np.cos(u), np.cos(v) * np.sin(u), np.sin(v)], 1)
    H = (R + 2 * r * np.cos(v)) / (2 * r * (R + r * np.cos(v)))
    return N, H


@pytest.mark.parametrize("w", WEIGHTINGS)
def test_torus_normals_against_the_exact_normal(w):
    # torus R = 1, r = 0.8: H < 0 on the inner part of the tube (cos v < -R / 2r)
    V, F = ddg.torus(major=1.0, minor=0.8, n_major=48, n_minor=24)
    N_exact, H = torus_exact_normals(1.0, 0.8, 48, 24)
    assert (H < 0).sum() > 0
    deg = np.degrees(
        np.arccos(np.clip(np.einsum("ij,ij->i", vertex_normals(V, F, weighting=w), N_exact), -1, 1))
    )
    if w == "mean_curvature":
        # outward also where H < 0 (a missing flip would give 180 degrees); near the
        # lines H = 0 the direction of W V is poor (measured 4.5 deg), elsewhere good
        assert deg.max() < 8
        assert deg[np.abs(H) > 0.3].max() < 1.5
    else:
        assert deg.max() < 1.0  # measured 0.87 (area), 0.31 (angle), 0.16 (uniform)


def test_cylinder_boundary_uses_area_normal_for_mean_curvature_weighting():
    V, F = ddg.cylinder(radius=1.0, height=1.0, n_around=12, n_height=4)
    N_H = vertex_normals(V, F, weighting="mean_curvature")
    N_A = vertex_normals(V, F, weighting="area")
    rim = ddg.boundary_vertex_mask(F, n_vertices=len(V))
    np.testing.assert_array_equal(N_H[rim], N_A[rim])
    # inside, W V is exactly radial on this cylinder (its quads are planar rectangles)
    radial = V.copy()
    radial[:, 2] = 0
    np.testing.assert_allclose(N_H[~rim], radial[~rim], atol=1e-14)


# -- 3. identities on every fixture mesh -----------------------------------------------


def test_vector_area_and_area_weighting_agree(mesh):
    V, F = mesh
    Na = vertex_normals(V, F, weighting="area")
    Nv = vertex_normals(V, F, weighting="vector_area")
    np.testing.assert_allclose(Na, Nv, atol=1e-13)
    VA = vertex_vector_areas(V, F)
    np.testing.assert_allclose(VA / rownorm(VA)[:, None], Na, atol=1e-13)


def test_vector_areas_bounded_by_barycentric_areas(mesh):
    V, F = mesh
    VA = vertex_vector_areas(V, F)
    A = ddg.vertex_areas(V, F, kind="barycentric")
    assert np.all(rownorm(VA) <= A * (1 + 1e-12))


@pytest.mark.parametrize("closed", ["icosphere", "torus"])
def test_vector_areas_of_a_closed_surface_sum_to_zero(closed):
    V, F = ddg.icosphere(subdivisions=3) if closed == "icosphere" else ddg.torus()
    np.testing.assert_allclose(vertex_vector_areas(V, F).sum(axis=0), 0.0, atol=1e-13)


def test_all_weightings_unit_and_close_to_each_other(mesh):
    V, F = mesh
    ref = vertex_normals(V, F)
    for w in WEIGHTINGS:
        N = vertex_normals(V, F, weighting=w)
        np.testing.assert_allclose(rownorm(N), 1.0, atol=1e-14)
        assert np.einsum("ij,ij->i", N, ref).min() > 0.95


def test_face_normals_orthogonal_to_face_edges(mesh):
    V, F = mesh
    N = face_normals(V, F)
    for k in range(3):
        e = V[F[:, (k + 1) % 3]] - V[F[:, k]]
        np.testing.assert_allclose(np.einsum("ij,ij->i", N, e), 0.0, atol=1e-14)


def test_extreme_scales_give_unit_normals():
    V, F = ddg.icosphere(subdivisions=2)
    for s in (1e-150, 1e150):
        np.testing.assert_allclose(face_normals(s * V, F), face_normals(V, F), atol=1e-14)
        np.testing.assert_allclose(vertex_normals(s * V, F), vertex_normals(V, F), atol=1e-14)


# -- 4. invariance, property based -----------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_normals_rotate_with_the_mesh(seed, scale):
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=12, n_minor=8)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1  # a rotation: reflections flip orientation
    V2 = scale * V @ Q.T + rng.normal(size=3)
    np.testing.assert_allclose(face_normals(V2, F), face_normals(V, F) @ Q.T, atol=1e-12)
    for w in WEIGHTINGS:
        np.testing.assert_allclose(
            vertex_normals(V2, F, weighting=w),
            vertex_normals(V, F, weighting=w) @ Q.T,
            atol=1e-10,
        )
    np.testing.assert_allclose(
        vertex_vector_areas(V2, F),
        scale**2 * vertex_vector_areas(V, F) @ Q.T,
        atol=1e-10 * scale**2,
    )


def test_relabelling_vertices_permutes_normals(rng):
    V, F = ddg.torus(n_major=12, n_minor=8)
    p = rng.permutation(len(V))  # new index of old vertex i is inv[i]
    inv = np.argsort(p)
    V2, F2 = V[p], inv[F]
    for w in WEIGHTINGS:
        np.testing.assert_allclose(
            vertex_normals(V2, F2, weighting=w), vertex_normals(V, F, weighting=w)[p], atol=1e-14
        )


def test_reversed_orientation_negates_normals(mesh):
    V, F = mesh
    for w in WEIGHTINGS:
        np.testing.assert_allclose(
            vertex_normals(V, F[:, ::-1], weighting=w),
            -vertex_normals(V, F, weighting=w),
            atol=1e-13,
        )


# -- 6. errors name the culprit --------------------------------------------------------


def test_zero_area_face_raises_with_its_index():
    V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]]
    F = [[0, 1, 2], [0, 3, 1]]
    with pytest.raises(DegenerateError, match=r"face 1 .*zero area") as info:
        face_normals(V, F, degenerate="raise")
    assert info.value.face == 1
    with pytest.raises(DegenerateError, match=r"face 1 "):
        vertex_normals(V, F, degenerate="raise")


def test_unknown_weighting_lists_choices():
    V, F = corner_fan()
    with pytest.raises(ParameterError, match=r"angle"):
        vertex_normals(V, F, weighting="cotan")
    with pytest.raises(ParameterError, match=r"mollify"):
        face_normals(V, F, degenerate="ignore")


def test_bad_face_index_names_the_face():
    with pytest.raises(MeshError, match=r"face 1 .*vertex 5"):
        face_normals(np.eye(3), [[0, 1, 2], [0, 1, 5]])
    with pytest.raises(MeshError, match=r"face 0 .*vertex -1"):
        vertex_normals(np.eye(3), [[0, 1, -1]])


# -- 5. convergence ------------------------------------------------------------------


@pytest.mark.parametrize("w", ["area", "angle", "vector_area", "uniform"])
def test_normals_converge_second_order_on_tori_first_order_on_icospheres(w):
    # measured (degrees, largest error): torus 48x24 / 96x48 / 192x96 for "area"
    # 0.87, 0.23, 0.057 (ratio 3.9); icospheres 2 / 3 / 4 for "area" 1.35, 0.68, 0.34
    # (ratio 2: the valence-5 vertices keep a first-order error for every weighting;
    # "uniform" 0.76, 0.47, 0.25 is still approaching it)
    errs = []
    for n in (24, 48, 96):
        V, F = ddg.torus(major=1.0, minor=0.8, n_major=2 * n, n_minor=n)
        N_exact, _ = torus_exact_normals(1.0, 0.8, 2 * n, n)
        c = np.einsum("ij,ij->i", vertex_normals(V, F, weighting=w), N_exact)
        errs.append(np.arccos(np.clip(c, -1, 1)).max())
    assert np.all(np.log2(np.divide(errs[:-1], errs[1:])) > 1.8), errs
    errs = []
    for k in (2, 3, 4):
        V, F = ddg.icosphere(radius=1.0, subdivisions=k)
        c = np.einsum("ij,ij->i", vertex_normals(V, F, weighting=w), V)
        errs.append(np.arccos(np.clip(c, -1, 1)).max())
    rates = np.log2(np.divide(errs[:-1], errs[1:]))
    assert np.all((rates > 0.6) & (rates < 1.3)), errs


def test_vertex_vector_areas_at_extreme_scales():
    V, F = ddg.icosphere(1.0, 2)
    unit = vertex_vector_areas(V, F)
    s = 2.0**510
    np.testing.assert_array_equal(vertex_vector_areas(V * s, F) / s / s, unit)
    with pytest.raises(MeshError, match="vector areas of this mesh overflow float64"):
        vertex_vector_areas(V * 1e200, F)  # was inf - inf = NaN
