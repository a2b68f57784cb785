"""Tests for angle_defect and gaussian_curvature (ddgkit.curvature.gaussian, SCOPE S12)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.curvature import (
    angle_defect,
    angle_defect_intrinsic,
    gauss_bonnet,
    gaussian_curvature,
    gaussian_curvature_intrinsic,
)
from ddgkit.errors import DegenerateError, MeshError, ParameterError

TETRA_V = np.array([[1.0, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]])
TETRA_F = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
OCTA_V = np.array([[0.0, 0, 1], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0], [0, 0, -1]])
OCTA_F = np.array(
    [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1], [5, 2, 1], [5, 3, 2], [5, 4, 3], [5, 1, 4]]
)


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


def sphere_with_cap_triangle(subdivisions=2):
    """An icosphere with one edge split at its midpoint on one side only.

    Face (a, b, c) becomes (a, m, c) and (m, b, c), and the hole between
    a -> m -> b and the untouched neighbour's b -> a is closed by the zero-area
    triangle (m, a, b), the last face: a closed manifold with one cap triangle.
    """
    V, F = ddg.icosphere(subdivisions=subdivisions)
    a, b, c = F[0]
    m = len(V)
    V = np.vstack([V, (V[a] + V[b]) / 2])
    F = np.vstack([F[1:], [[a, m, c], [m, b, c], [m, a, b]]])
    return V, F


# -- 1. by hand ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name, V, F, defect",
    [
        ("tetrahedron", TETRA_V, TETRA_F, np.pi),  # 2 pi - 3 (pi/3)
        ("octahedron", OCTA_V, OCTA_F, 2 * np.pi / 3),  # 2 pi - 4 (pi/3)
        ("cube", *cube(), np.pi / 2),  # 2 pi - 3 (pi/2), however the squares are split
        ("icosahedron", *ddg.icosphere(subdivisions=0), np.pi / 3),  # 2 pi - 5 (pi/3)
    ],
)
def test_platonic_solids_by_hand(name, V, F, defect):
    np.testing.assert_allclose(angle_defect(V, F), defect, rtol=0, atol=1e-14)


def test_flat_fan_has_zero_defect():
    # seven triangles around an interior vertex in a plane, irregular angles
    rng = np.random.default_rng(3)
    t = 2 * np.pi * (np.arange(7) + rng.uniform(-0.3, 0.3, 7)) / 7
    rho = rng.uniform(0.5, 2.0, 7)
    rim = np.stack([rho * np.cos(t), rho * np.sin(t), np.zeros(7)], 1)
    V = np.vstack([[0.05, -0.05, 0], rim])
    F = np.array([[0, 1 + i, 1 + (i + 1) % 7] for i in range(7)])
    K = angle_defect(V, F)
    assert K[0] == pytest.approx(0.0, abs=1e-14)
    np.testing.assert_array_equal(K[1:], 0.0)  # rim vertices are on the boundary


def test_pyramid_apex_by_hand():
    # a square pyramid of height 1 over the square [-1, 1]^2: each apex corner
    # sees a base edge of length 2 from slant edges sqrt(3): angle 2 asin(1/sqrt 3)
    V = [[0, 0, 1], [1, 1, 0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0]]
    F = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]]
    expect = 2 * np.pi - 4 * 2 * np.arcsin(1 / np.sqrt(3))
    assert angle_defect(V, F)[0] == pytest.approx(expect, abs=1e-14)


def test_tetrahedron_pointwise_by_hand():
    # edge 2 sqrt 2; equilateral faces of area 2 sqrt 3; Voronoi = barycentric = area / 3 each
    # vertex has 3 of them: A_i = 2 sqrt 3, K_i = pi / (2 sqrt 3)
    for kind in ("voronoi", "barycentric"):
        np.testing.assert_allclose(
            gaussian_curvature(TETRA_V, TETRA_F, area=kind), np.pi / (2 * np.sqrt(3)), rtol=1e-14
        )


# -- 2. closed forms -------------------------------------------------------------------


@pytest.mark.parametrize("r", [0.5, 1.0, 3.0])
def test_sphere(r):
    V, F = ddg.icosphere(radius=r, subdivisions=3)
    K = gaussian_curvature(V, F)
    np.testing.assert_allclose(K, 1 / r**2, rtol=6e-3)  # measured 5.5e-3 at 3 subdivisions
    assert angle_defect(V, F).sum() == pytest.approx(4 * np.pi, abs=1e-12)


def test_torus_pointwise_against_closed_form():
    R, r, nu, nv = 2.0, 0.7, 96, 48
    V, F = ddg.torus(major=R, minor=r, n_major=nu, n_minor=nv)
    v = 2 * np.pi * (np.arange(len(V)) % nv) / nv
    K_exact = np.cos(v) / (r * (R + r * np.cos(v)))
    K = gaussian_curvature(V, F)
    np.testing.assert_allclose(K, K_exact, atol=2.5e-3)  # measured 1.8e-3; max |K| = 0.53
    assert (
        np.sign(K[np.abs(K_exact) > 0.05]).tolist()
        == np.sign(K_exact[np.abs(K_exact) > 0.05]).tolist()
    )
    assert angle_defect(V, F).sum() == pytest.approx(0.0, abs=1e-11)


def test_cylinder_is_flat_inside():
    V, F = ddg.cylinder(radius=0.5, height=2.0, n_around=32, n_height=9)
    rim = ddg.boundary_vertex_mask(F, n_vertices=len(V))
    K = gaussian_curvature(V, F)
    np.testing.assert_allclose(K[~rim], 0.0, atol=1e-10)
    np.testing.assert_array_equal(K[rim], 0.0)  # boundary convention: curvature is in k_g


def test_plane_is_flat(flat_grid):
    V, F = flat_grid
    np.testing.assert_allclose(angle_defect(V, F), 0.0, atol=1e-13)
    np.testing.assert_allclose(gaussian_curvature(V, F), 0.0, atol=1e-11)


# -- 3. identities ---------------------------------------------------------------------


def test_intrinsic_route_agrees(mesh):
    V, F = mesh
    l = ddg.face_edge_lengths(V, F)
    np.testing.assert_allclose(
        angle_defect_intrinsic(l, F, n_vertices=len(V)), angle_defect(V, F), atol=1e-13
    )
    for kind in ("voronoi", "barycentric"):
        np.testing.assert_allclose(
            gaussian_curvature_intrinsic(l, F, n_vertices=len(V), area=kind),
            gaussian_curvature(V, F, area=kind),
            rtol=1e-12,
            atol=1e-12,
        )


def test_pointwise_times_area_is_integrated(mesh):
    V, F = mesh
    for kind in ("voronoi", "barycentric"):
        A = ddg.vertex_areas(V, F, kind=kind)
        np.testing.assert_allclose(
            gaussian_curvature(V, F, area=kind) * A, angle_defect(V, F), rtol=1e-12, atol=1e-14
        )


def test_unreferenced_and_zero_area_vertices_give_zero():
    V, F = ddg.icosphere(subdivisions=1)
    V = np.vstack([V, [np.inf, 0, 0]])
    K = gaussian_curvature(V, F)
    assert K[-1] == 0.0 and angle_defect(V, F)[-1] == 0.0
    assert np.all(np.isfinite(K))


# -- 4. invariance, property based -----------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_defect_invariant_and_pointwise_scales(seed, scale):
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=8)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    V2 = scale * (V @ Q.T + rng.normal(size=3))
    np.testing.assert_allclose(angle_defect(V2, F), angle_defect(V, F), atol=1e-12)
    K0 = gaussian_curvature(V, F)
    np.testing.assert_allclose(gaussian_curvature(V2, F) * scale**2, K0, atol=1e-10)


def test_relabelling_vertices_permutes(rng):
    V, F = ddg.torus(n_major=12, n_minor=8)
    p = rng.permutation(len(V))
    inv = np.argsort(p)
    np.testing.assert_allclose(
        gaussian_curvature(V[p], inv[F]), gaussian_curvature(V, F)[p], atol=1e-13
    )


# -- 5. convergence --------------------------------------------------------------------


def test_voronoi_converges_at_second_order_on_icospheres():
    errs = []
    for k in (2, 3, 4):
        V, F = ddg.icosphere(radius=1.0, subdivisions=k)
        errs.append(np.abs(gaussian_curvature(V, F) - 1).max())
    # measured 2.0e-2, 5.5e-3, 1.4e-3 (ratio 3.7 then 3.9)
    assert np.all(np.log2(np.divide(errs[:-1], errs[1:])) > 1.8)


def test_barycentric_does_not_converge_pointwise_on_icospheres():
    # documented non-convergence: the largest error stays near 15 % under refinement
    errs = []
    for k in (2, 3, 4):
        V, F = ddg.icosphere(radius=1.0, subdivisions=k)
        errs.append(np.abs(gaussian_curvature(V, F, area="barycentric") - 1).max())
    assert min(errs) > 0.1
    assert errs[-1] > 0.9 * errs[0]


@pytest.mark.slow
def test_torus_converges_at_second_order():
    R, r = 2.0, 0.7
    errs = []
    for nu, nv in ((48, 24), (96, 48), (192, 96)):
        V, F = ddg.torus(major=R, minor=r, n_major=nu, n_minor=nv)
        v = 2 * np.pi * (np.arange(len(V)) % nv) / nv
        errs.append(np.abs(gaussian_curvature(V, F) - np.cos(v) / (r * (R + r * np.cos(v)))).max())
    assert np.all(np.log2(np.divide(errs[:-1], errs[1:])) > 1.8)


# -- degenerate input ------------------------------------------------------------------


def test_cap_triangle_inside_a_sphere_stays_finite():
    V, F = sphere_with_cap_triangle()
    for policy in ("mollify", "drop"):
        K = gaussian_curvature(V, F, degenerate=policy)
        assert np.all(np.isfinite(K))
        gb = gauss_bonnet(V, F, degenerate=policy)
        assert abs(gb.defect_error) < 1e-12
    # the split vertex has a flat star (defect 0); mollification (eps = 1e-6 of
    # the mean length) opens the cap's pi angle by O(sqrt(eps)): measured 2.9e-3
    K = angle_defect(V, F)
    assert abs(K[-1]) < 1e-2


# -- 6. errors name the culprit --------------------------------------------------------


def test_zero_area_face_named_with_raise():
    V, F = sphere_with_cap_triangle()
    f = len(F) - 1
    with pytest.raises(DegenerateError, match=rf"face {f} ") as info:
        angle_defect(V, F, degenerate="raise")
    assert info.value.face == f


def test_bad_options_and_input():
    V, F = ddg.icosphere(subdivisions=0)
    with pytest.raises(ParameterError, match=r"voronoi"):
        gaussian_curvature(V, F, area="mixed")
    with pytest.raises(MeshError, match=r"face 2 .*vertex 12"):
        angle_defect(V, np.vstack([F[:2], [[0, 1, 12]]]))
    with pytest.raises(MeshError, match=r"face 0"):
        angle_defect_intrinsic([[1, 1, -1]], [[0, 1, 2]], n_vertices=3)


def test_pointwise_gaussian_curvature_scales_or_raises():
    V, F = ddg.icosphere(1.0, 2)
    K = ddg.gaussian_curvature(V, F)
    for s in (2.0**-510, 2.0**500):
        np.testing.assert_allclose(ddg.gaussian_curvature(V * s, F) * s * s, K, rtol=1e-13)
    # K ~ 2**-1800 is below the float64 range: it rounds to 0, finite
    assert np.all(ddg.gaussian_curvature(V * 2.0**900, F) == 0)
    with pytest.raises(MeshError, match="curvatures of this mesh overflow float64"):
        ddg.gaussian_curvature(V * 2.0**-700, F)  # K ~ 2**1400
