"""Tests for ddgkit.geometry.areas: face, total and vertex (dual cell) areas (S6, S8)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import MeshError, ParameterError
from ddgkit.operators import mass_matrix

# -- 1. by hand ---------------------------------------------------------------


def test_face_areas_by_hand():
    V = np.array([[0.0, 0, 0], [3, 0, 0], [0, 4, 0], [0.5, np.sqrt(3) / 2, 0], [1, 0, 0]])
    F = [[0, 1, 2], [0, 4, 3]]  # 3-4-5 right triangle (area 6), unit equilateral (sqrt 3 / 4)
    np.testing.assert_allclose(ddg.face_areas(V, F), [6.0, np.sqrt(3) / 4], rtol=1e-15)
    assert ddg.total_area(V, F) == pytest.approx(6 + np.sqrt(3) / 4, rel=1e-15)
    np.testing.assert_allclose(
        ddg.face_areas_intrinsic([[5, 4, 3], [1, 1, 1]], F, n_vertices=5),
        [6.0, np.sqrt(3) / 4], rtol=1e-15,
    )


def test_voronoi_areas_of_an_acute_triangle_are_the_circumcentric_cells():
    # equilateral: the circumcentre is the centroid, every cell is a third
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]])
    np.testing.assert_allclose(ddg.vertex_areas(V, [[0, 1, 2]]), np.sqrt(3) / 12, rtol=1e-14)
    # a right triangle counts as non-obtuse: circumcentre on the hypotenuse midpoint.
    # legs 3 (x) and 4 (y): A_0 = (3^2 cot B + 4^2 cot C)/8 with cot B = 3/4, cot C = 4/3
    V = np.array([[0.0, 0, 0], [3, 0, 0], [0, 4, 0]])
    A = ddg.vertex_areas(V, [[0, 1, 2]])
    # corner 1 (at (3,0)): sides 3 (to 0, opposite corner 2 with cot 4/3) and 5 (cot 0)
    expect = [3.0, (9 * 4 / 3 + 25 * 0) / 8, (16 * 0.75 + 25 * 0) / 8]
    np.testing.assert_allclose(A, expect, rtol=1e-14)
    assert A.sum() == pytest.approx(6.0, rel=1e-15)


def test_mixed_voronoi_rule_on_an_obtuse_triangle():
    # obtuse at vertex 0: it gets A/2, the others A/4
    V = np.array([[0.0, 0, 0], [2, -0.5, 0], [-2, -0.5, 0]])
    A_f = ddg.face_areas(V, [[0, 2, 1]])[0]
    np.testing.assert_allclose(ddg.vertex_areas(V, [[0, 2, 1]]), [A_f / 2, A_f / 4, A_f / 4],
                               rtol=1e-14)


def _circumcentric_cells(P):
    """Brute force: corner i gets the quad (p_i, mid_ij, circumcentre, mid_ik)."""
    a, b = P[1] - P[0], P[2] - P[0]
    n = np.cross(a, b)
    c = P[0] + (np.cross(n, a) * (b @ b) - np.cross(n, b) * (a @ a)) / (2 * (n @ n))
    out = []
    for i in range(3):
        p, q, r = P[i], P[(i + 1) % 3], P[(i + 2) % 3]
        m1, m2 = (p + q) / 2, (p + r) / 2
        # signed areas of the two triangles (p, m1, c) and (p, c, m2) along n
        area = (np.cross(m1 - p, c - p) + np.cross(c - p, m2 - p)) @ n / (2 * np.linalg.norm(n))
        out.append(area)
    return np.array(out)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=9, max_size=9))
def test_mixed_voronoi_matches_brute_force_cells_on_random_triangles(xs):
    # independent route: circumcentre geometry for non-obtuse triangles, Meyer et al.'s
    # A/2 (obtuse corner), A/4 (others) otherwise
    P = np.array(xs).reshape(3, 3)
    l = np.linalg.norm(np.roll(P, -1, axis=0) - np.roll(P, 1, axis=0), axis=1)
    A_f = 0.5 * np.linalg.norm(np.cross(P[1] - P[0], P[2] - P[0]))
    if A_f <= 1e-3 * (l @ l):  # well-shaped only: the brute force itself loses digits
        return
    cos = [(l[(k + 1) % 3] ** 2 + l[(k + 2) % 3] ** 2 - l[k] ** 2) for k in range(3)]
    A = ddg.vertex_areas(P, [[0, 1, 2]])
    if min(cos) < 0:
        k = int(np.argmin(cos))
        expect = np.full(3, A_f / 4)
        expect[k] = A_f / 2
    else:
        expect = _circumcentric_cells(P)
    np.testing.assert_allclose(A, expect, rtol=1e-9, atol=1e-12 * A_f)
    assert A.sum() == pytest.approx(A_f, rel=1e-12)


def test_barycentric_areas_are_thirds():
    V = [[0, 0, 0], [3, 0, 0], [0, 4, 0]]
    np.testing.assert_allclose(ddg.vertex_areas(V, [[0, 1, 2]], kind="barycentric"), 2.0,
                               rtol=1e-15)


def test_unused_vertex_has_zero_area():
    V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [7, 7, 7]]
    for kind in ("voronoi", "barycentric"):
        assert ddg.vertex_areas(V, [[0, 1, 2]], kind=kind)[3] == 0.0


# -- 2. closed forms ---------------------------------------------------------------


@pytest.mark.parametrize("r", [0.5, 1.0, 3.0])
def test_icosphere_area_converges_to_four_pi_r2_from_below(r):
    # inscribed polyhedra always underestimate; the error is O(h^2): ratio ~4 per level
    errs = []
    for k in (2, 3, 4):
        V, F = ddg.icosphere(radius=r, subdivisions=k)
        a = ddg.total_area(V, F)
        assert a < 4 * np.pi * r**2
        errs.append(4 * np.pi * r**2 - a)
    ratios = np.divide(errs[:-1], errs[1:])
    assert np.all((ratios > 3.8) & (ratios < 4.2))
    assert errs[-1] / (4 * np.pi * r**2) < 1.5e-3  # 1.19e-3 at 4 subdivisions


@pytest.mark.parametrize(("R", "r"), [(2.0, 0.7), (3.0, 1.0)])
def test_torus_area_converges_to_4_pi2_R_r(R, r):
    exact = 4 * np.pi**2 * R * r
    errs = []
    for n in (24, 48, 96):
        V, F = ddg.torus(major=R, minor=r, n_major=n, n_minor=n // 2)
        errs.append(abs(ddg.total_area(V, F) - exact) / exact)
    assert errs[-1] < 1.5e-3  # 1.16e-3 at 96 x 48
    assert np.all(np.log2(np.divide(errs[:-1], errs[1:])) > 1.8)


# -- 3. identities -------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["voronoi", "barycentric"])
def test_vertex_areas_tile_the_surface(mesh, kind):
    V, F = mesh
    total = ddg.total_area(V, F)
    A = ddg.vertex_areas(V, F, kind=kind)
    assert np.all(A >= 0)
    assert A.sum() == pytest.approx(total, rel=1e-13)


def test_five_routes_to_the_total_area(mesh):
    # geometry-central's check: faces, both dual cells, lumped and consistent mass, DEC
    V, F = mesh
    total = ddg.total_area(V, F)
    ones = np.ones(len(V))
    routes = [
        ddg.face_areas(V, F).sum(),
        ddg.vertex_areas(V, F).sum(),
        ddg.vertex_areas(V, F, kind="barycentric").sum(),
        ones @ mass_matrix(V, F) @ ones,
        ones @ mass_matrix(V, F, kind="consistent") @ ones,
        0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]),
                             axis=1).sum(),
    ]
    np.testing.assert_allclose(routes, total, rtol=1e-13)


def test_extrinsic_and_intrinsic_routes_agree(mesh):
    V, F = mesh
    l = ddg.face_edge_lengths(V, F)
    n = len(V)
    np.testing.assert_allclose(ddg.face_areas_intrinsic(l, F, n_vertices=n), ddg.face_areas(V, F),
                               rtol=1e-14)
    for kind in ("voronoi", "barycentric"):
        np.testing.assert_allclose(
            ddg.vertex_areas_intrinsic(l, F, n_vertices=n, kind=kind),
            ddg.vertex_areas(V, F, kind=kind), rtol=1e-13,
        )


def test_heron_is_accurate_for_a_flat_triangle():
    # Kahan's formula keeps the accuracy the lengths carry: a height of 1e-5 over a base of
    # 1 leaves lengths 0.5 + 1e-10, known to ~1e-6 relative in their excess over 0.5
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 1e-5, 0]])
    assert ddg.face_areas(V, [[0, 1, 2]], degenerate="raise")[0] == pytest.approx(0.5e-5, rel=1e-5)


def test_areas_from_lengths_cannot_see_heights_below_1e_8():
    # sqrt(0.25 + 1e-18) rounds to 0.5: from lengths, the triangle is flat. This is the
    # limit of every intrinsic (length-based) route; "raise" reports it instead of guessing
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 1e-9, 0]])
    assert ddg.face_edge_lengths(V, [[0, 1, 2]]).tolist() == [[0.5, 0.5, 1.0]]
    assert ddg.face_areas(V, [[0, 1, 2]], degenerate="drop")[0] == 0.0


# -- 4. invariance and scales ------------------------------------------------------


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_areas_scale_by_s_squared_under_similarity(seed, scale):
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=12, n_minor=6)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    V1 = scale * V @ Q.T + rng.normal(size=3)
    np.testing.assert_allclose(ddg.face_areas(V1, F), scale**2 * ddg.face_areas(V, F), rtol=1e-11)
    np.testing.assert_allclose(ddg.vertex_areas(V1, F), scale**2 * ddg.vertex_areas(V, F),
                               rtol=1e-11)


@pytest.mark.parametrize("s", [1e-150, 1e150])
def test_areas_at_extreme_scales(s):
    # 1e+-150 is as far as an area (s^2) stays representable
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    np.testing.assert_allclose(ddg.face_areas(V * s, F), s * s * ddg.face_areas(V, F), rtol=1e-13)
    np.testing.assert_allclose(ddg.vertex_areas(V * s, F), s * s * ddg.vertex_areas(V, F),
                               rtol=1e-13)


def test_relabelling_vertices_permutes_vertex_areas(rng):
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    perm = rng.permutation(len(V))
    inv = np.argsort(perm)  # new index of old vertex i is inv[i]
    A = ddg.vertex_areas(V, F)
    A2 = ddg.vertex_areas(V[perm], inv[F])
    np.testing.assert_allclose(A2, A[perm], rtol=1e-14)


# -- 6. errors ------------------------------------------------------------------------


def test_unknown_kind_lists_the_choices():
    with pytest.raises(ParameterError, match=r"kind.*voronoi"):
        ddg.vertex_areas(np.eye(3), [[0, 1, 2]], kind="mixed")


def test_out_of_range_face_is_named():
    with pytest.raises(MeshError, match=r"face 0 .*vertex 3"):
        ddg.face_areas(np.eye(3), [[0, 1, 3]])


def test_quads_get_a_hint():
    with pytest.raises(MeshError, match="quads"):
        ddg.total_area(np.eye(4)[:, :3], [[0, 1, 2, 3]])


def test_intrinsic_needs_n_vertices():
    with pytest.raises(ParameterError, match="n_vertices"):
        ddg.vertex_areas_intrinsic([[1, 1, 1]], [[0, 1, 2]], n_vertices=2.5)


@pytest.mark.parametrize(
    "fn",
    [
        lambda V, F: ddg.face_areas(V, F),
        lambda V, F: ddg.vertex_areas(V, F),
        lambda V, F: ddg.vertex_areas(V, F, kind="barycentric"),
        lambda V, F: ddg.total_area(V, F),
        lambda V, F: mass_matrix(V, F),
        lambda V, F: mass_matrix(V, F, kind="consistent"),
        lambda V, F: ddg.face_areas_intrinsic(
            ddg.face_edge_lengths(V, F), F, n_vertices=len(V)
        ),
    ],
)
def test_areas_beyond_float64_raise_instead_of_inf(fn):
    V, F = ddg.icosphere(1.0, 1)
    with pytest.raises(MeshError, match=r"overflow float64 \(length scale 2\*\*\d+\)"):
        fn(V * 1e200, F)
    # just inside the range: exactly the unit result times s**2 (s a power of two)
    s = 2.0**500
    unit = fn(V, F)
    got = fn(V * s, F)
    if hasattr(unit, "toarray"):
        unit, got = unit.toarray(), got.toarray()
    np.testing.assert_array_equal(np.asarray(got) / s / s, unit)


def test_total_area_is_summed_before_scaling():
    # every face area fits in float64 but their sum would not if summed scaled
    V, F = ddg.icosphere(1.0, 1)
    s = 2.0**511
    A = ddg.face_areas(V * s, F)
    assert np.isfinite(A).all()
    with pytest.raises(MeshError, match="overflow float64"):
        ddg.total_area(V * s, F)  # 4 pi * 2**1022 > float max
