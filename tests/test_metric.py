"""Tests for ddgkit.geometry.metric: lengths, triangle inequality, degenerate policy (S11)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DegenerateError, MeshError, ParameterError
from ddgkit.geometry.metric import mollification_delta
from ddgkit.operators import (
    cotan_laplacian,
    hodge1,
    intrinsic_delaunay_laplacian,
    mass_matrix,
)

# Degenerate triangles, each as face 1 beside a healthy face 0 (vertices 0, 1, 5).
DEGENERATE = {
    # three collinear points
    "zero_area": (np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), [0, 1, 2]),
    # one side 1e-13 long next to two of length 1 (two right angles, one ~0)
    "needle": (np.array([[0.0, 0, 0], [1, 0, 0], [1, 1e-13, 0]]), [0, 1, 2]),
    # one angle within 1e-14 of pi
    "cap": (np.array([[0.0, 0, 0], [2, 0, 0], [1, 1e-14, 0]]), [0, 1, 2]),
    # two distinct vertex indices at the same position
    "coincident": (np.array([[0.0, 0, 0], [1, 0, 0], [1, 0, 0]]), [0, 1, 2]),
    # a face that repeats a vertex index
    "repeated": (np.array([[0.0, 0, 0], [1, 0, 0], [5, 5, 5]]), [0, 1, 1]),
}


def with_healthy_face(name):
    P, f = DEGENERATE[name]
    V = np.vstack([P, [[0.3, 1.0, 0.2], [9.0, 9.0, 9.0], [0.0, -1.0, 0.1]]])
    F = np.array([[0, 1, 5], f])
    return V, F


# -- 1. by hand ---------------------------------------------------------------


def test_face_edge_lengths_of_a_3_4_5_triangle():
    V = [[0, 0, 0], [3, 0, 0], [0, 4, 0]]
    # column k is the side opposite corner k: |p2 - p1| = 5, |p0 - p2| = 4, |p1 - p0| = 3
    assert ddg.face_edge_lengths(V, [[0, 1, 2]]).tolist() == [[5.0, 4.0, 3.0]]
    assert ddg.face_edge_lengths(V, [[1, 2, 0]]).tolist() == [[4.0, 3.0, 5.0]]


def test_edge_lengths_follow_the_global_edge_order():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    F = [[0, 1, 2], [0, 2, 3]]
    E = ddg.edges(F, n_vertices=4)
    np.testing.assert_allclose(
        ddg.edge_lengths(V, F), np.linalg.norm(V[E[:, 1]] - V[E[:, 0]], axis=1), rtol=1e-15
    )
    assert ddg.edge_lengths(V, F)[E.tolist().index([0, 2])] == pytest.approx(np.sqrt(2))


def test_triangle_inequality_violations_and_check():
    l = [[3, 4, 5], [1, 1, 2], [1, 1, 1], [1, 1, 3]]
    F = [[0, 1, 2], [0, 2, 3], [1, 2, 3], [0, 1, 3]]
    assert ddg.triangle_inequality_violations(l, F, n_vertices=4).tolist() == [1, 3]
    with pytest.raises(DegenerateError, match=r"face 1 violates") as info:
        ddg.check_triangle_inequality(l, F, n_vertices=4)
    assert info.value.face == 1
    ddg.check_triangle_inequality(l[:1], F[:1], n_vertices=4)


def test_mollification_delta_by_hand():
    # eps = 1e-6 * the face's longest side = 2e-6 ; the worst slack is 1 + 1 - 2 = 0
    l = np.array([[2.0, 1.0, 1.0]])
    assert mollification_delta(l) == pytest.approx(1e-6 * 2, rel=1e-12)
    lm, d = ddg.mollify_lengths(l, [[0, 1, 2]], n_vertices=3)
    assert d == mollification_delta(l)
    np.testing.assert_array_equal(lm, l + d)
    slack = lm[0, 1] + lm[0, 2] - lm[0, 0]
    # slack after = eps of the original lengths (up to cancellation in l1 + l2 - l0)
    assert slack == pytest.approx(1e-6 * l.max(), rel=1e-6)


def test_a_gross_violation_is_refused_not_mollified():
    # Lengths [1, 1, 3] violate the triangle inequality by 1: they are not a metric.
    # mollify_lengths still computes the face's increment (1 + eps) on request, but the
    # metric functions refuse such input under the default policy instead of inflating
    # the healthy equilateral face beside it (its shared edge by 1 + eps); "drop" leaves
    # the face out and "raise" names it.
    l = np.array([[1.0, 1, 1], [1, 1, 3]])
    F = [[0, 1, 2], [0, 2, 3]]
    lm, d = ddg.mollify_lengths(l, F, n_vertices=4)
    eps = 1e-6 * 3
    assert d == pytest.approx(1 + eps, rel=1e-12)
    for policy in ("mollify", "raise"):
        with pytest.raises(DegenerateError, match="face 1 ") as info:
            ddg.face_areas_intrinsic(l, F, n_vertices=4, degenerate=policy)
        assert info.value.face == 1
    A = ddg.face_areas_intrinsic(l, F, n_vertices=4, degenerate="drop")
    np.testing.assert_allclose(A, [np.sqrt(3) / 4, 0.0], rtol=1e-15)


def test_a_violation_at_rounding_level_is_mollified():
    # a flat triangle whose lengths miss the inequality by one rounding is still repaired
    l = np.array([[2.0, 1.0, 1.0 - 1e-15]])
    A = ddg.face_areas_intrinsic(l, [[0, 1, 2]], n_vertices=3)
    assert np.isfinite(A).all() and A[0] > 0


def test_mollify_leaves_a_clean_mesh_unchanged(mesh):
    V, F = mesh
    l = ddg.face_edge_lengths(V, F)
    lm, d = ddg.mollify_lengths(l, F, n_vertices=len(V))
    assert d == 0.0
    np.testing.assert_array_equal(lm, l)


# -- 3. identities --------------------------------------------------------------


def test_lengths_agree_with_the_edge_numbering(mesh):
    V, F = mesh
    t = ddg.face_edges(F, n_vertices=len(V))
    np.testing.assert_array_equal(ddg.edge_lengths(V, F)[t], ddg.face_edge_lengths(V, F))


# -- mollify is exactly a no-op on clean meshes ------------------------------------


def _all_outputs(V, F, policy, dense=True):
    def mat(M):
        return M.toarray() if dense else M.data

    return [
        ddg.face_areas(V, F, degenerate=policy),
        ddg.vertex_areas(V, F, degenerate=policy),
        ddg.vertex_areas(V, F, kind="barycentric", degenerate=policy),
        ddg.corner_angles(V, F, degenerate=policy),
        ddg.corner_cotangents(V, F, degenerate=policy),
        mat(cotan_laplacian(V, F, degenerate=policy)),
        mat(mass_matrix(V, F, kind="consistent", degenerate=policy)),
        hodge1(V, F, degenerate=policy).diagonal(),
    ]


def test_mollify_is_bitwise_raise_on_a_clean_mesh(mesh):
    V, F = mesh
    for a, b in zip(_all_outputs(V, F, "mollify"), _all_outputs(V, F, "raise"), strict=True):
        np.testing.assert_array_equal(a, b)


# -- degenerate faces ---------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(DEGENERATE))
def test_mollify_gives_finite_outputs(name):
    V, F = with_healthy_face(name)
    for out in _all_outputs(V, F, "mollify"):
        assert np.isfinite(out).all()
    W, A = intrinsic_delaunay_laplacian(V, F)
    assert np.isfinite(W.data).all() and np.isfinite(A.data).all()
    # mollified areas of the bad face are tiny but the healthy face is barely changed
    A_f = ddg.face_areas(V, F)
    A0 = ddg.face_areas(V[:, :], F[:1], degenerate="raise")[0]
    assert A_f[0] == pytest.approx(A0, rel=1e-4)


@pytest.mark.parametrize("name", sorted(DEGENERATE))
def test_raise_names_the_degenerate_face(name):
    V, F = with_healthy_face(name)
    fns = [ddg.face_areas, ddg.vertex_areas, ddg.corner_angles, ddg.corner_cotangents,
           cotan_laplacian, mass_matrix, hodge1]
    for fn in fns:
        with pytest.raises(DegenerateError, match=r"face 1 ") as info:
            fn(V, F, degenerate="raise")
        assert info.value.face == 1


@pytest.mark.parametrize("name", sorted(DEGENERATE))
def test_drop_removes_the_face_contribution(name):
    V, F = with_healthy_face(name)
    clean = F[:1]
    assert ddg.face_areas(V, F, degenerate="drop")[1] == 0.0
    np.testing.assert_array_equal(ddg.corner_angles(V, F, degenerate="drop")[1], 0.0)
    np.testing.assert_array_equal(ddg.corner_cotangents(V, F, degenerate="drop")[1], 0.0)
    for a, b in [
        (ddg.vertex_areas(V, F, degenerate="drop"), ddg.vertex_areas(V, clean)),
        (cotan_laplacian(V, F, degenerate="drop").toarray(), cotan_laplacian(V, clean).toarray()),
        (mass_matrix(V, F, kind="consistent", degenerate="drop").toarray(),
         mass_matrix(V, clean, kind="consistent").toarray()),
    ]:
        np.testing.assert_array_equal(a, b)


def test_unknown_policy_names_the_parameter():
    with pytest.raises(ParameterError, match="degenerate"):
        ddg.face_areas(np.eye(3), [[0, 1, 2]], degenerate="ignore")


# -- 4. invariance and extreme scales -----------------------------------------------


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_lengths_scale_linearly_and_ignore_rigid_motion(seed, scale):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    l0 = ddg.face_edge_lengths(V, F)
    l1 = ddg.face_edge_lengths(scale * V @ Q.T + rng.normal(size=3), F)
    np.testing.assert_allclose(l1, scale * l0, rtol=1e-12)


@pytest.mark.parametrize("s", [1e-300, 1e300])
def test_extreme_scales_do_not_overflow(s):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    np.testing.assert_allclose(ddg.face_edge_lengths(V * s, F), s * ddg.face_edge_lengths(V, F),
                               rtol=1e-14)
    np.testing.assert_allclose(ddg.edge_lengths(V * s, F), s * ddg.edge_lengths(V, F), rtol=1e-14)


def test_translation_far_from_the_origin_is_exact():
    # coordinates on a 2^-20 lattice stay exact after adding 1e8, so lengths are bitwise equal
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    V = np.round(V * 2**20) / 2**20
    np.testing.assert_array_equal(ddg.face_edge_lengths(V + 1e8, F), ddg.face_edge_lengths(V, F))


# -- 6. errors -------------------------------------------------------------------------


def test_lengths_shape_mismatch_is_reported():
    with pytest.raises(MeshError, match=r"shape \(1, 3\)"):
        ddg.face_areas_intrinsic([[1, 1]], [[0, 1, 2]], n_vertices=3)


def test_negative_length_names_the_face():
    with pytest.raises(MeshError, match=r"face 1") as info:
        ddg.corner_angles_intrinsic([[1, 1, 1], [1, -1, 1]], [[0, 1, 2], [0, 2, 3]], n_vertices=4)
    assert info.value.face == 1


def test_nan_length_names_the_face():
    with pytest.raises(MeshError, match=r"face 0"):
        ddg.corner_cotangents_intrinsic([[1, np.nan, 1]], [[0, 1, 2]], n_vertices=3)


def test_non_finite_vertex_used_by_a_face_is_named():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, np.inf, 0]])
    with pytest.raises(MeshError, match=r"row 2 .*face 0"):
        ddg.face_edge_lengths(V, [[0, 1, 2]])


def test_out_of_range_face_is_named():
    with pytest.raises(MeshError, match=r"face 1 .*vertex 3"):
        ddg.edge_lengths(np.eye(3), [[0, 1, 2], [0, 1, 3]])


def test_bad_n_vertices_is_named():
    with pytest.raises(ParameterError, match="n_vertices"):
        ddg.triangle_inequality_violations([[1, 1, 1]], [[0, 1, 2]], n_vertices=-1)


def test_bad_mollify_factor_is_named():
    with pytest.raises(ParameterError, match="factor"):
        ddg.mollify_lengths([[1, 1, 1]], [[0, 1, 2]], n_vertices=3, factor=0.0)


# -- shared real meshes: nothing returns NaN or inf ----------------------------------------


@pytest.mark.shared_meshes
@pytest.mark.parametrize("name", ["spot.obj", "stanford-bunny.obj", "fandisk.obj",
                                  "rocker-arm.obj", "cow.obj", "nefertiti.obj", "ogre.obj",
                                  "cheburashka.obj", "homer.obj"])
def test_everything_is_finite_on_the_shared_meshes(shared_meshes_dir, name):
    import ddgkit.io as io
    from ddgkit.operators import hodge2

    V, F = io.read_mesh(str(shared_meshes_dir / name), triangulate=True)
    for out in _all_outputs(V, F, "mollify", dense=False):
        assert np.isfinite(out).all()
    assert np.isfinite(hodge2(V, F).diagonal()).all()
    W, A = intrinsic_delaunay_laplacian(V, F)
    assert np.isfinite(W.data).all() and np.isfinite(A.data).all()
    assert A.sum() == pytest.approx(ddg.total_area(V, F), rel=1e-12)


def test_flat_cap_is_degenerate_despite_heron_rounding():
    """Apex on the opposite side: Heron on rounded lengths leaves ~3e-9 relative area."""
    V, F = ddg.icosphere(1.0, 1)
    a, b, c = F[3]
    V = V.copy()
    V[a] = 0.5 * (V[b] + V[c])
    with pytest.raises(DegenerateError, match=r"face 3\b") as info:
        ddg.cotan_laplacian(V, F, degenerate="raise")
    assert info.value.face == 3
    # mollification (delta ~ 1e-6 of the mean length) gives moderate cotangents
    cot = ddg.corner_cotangents(V, F)
    assert np.isfinite(cot).all() and np.abs(cot).max() < 1e4
    # drop leaves exactly that face out
    cot = ddg.corner_cotangents(V, F, degenerate="drop")
    assert np.all(cot[3] == 0) and np.abs(np.delete(cot, 3, axis=0)).max() < 10


def test_intrinsic_mollification_equals_mollification_delta(rng):
    """metric_intrinsic_unchecked shares one slack array between its check and the mollification."""
    from ddgkit.geometry.metric import metric_intrinsic_unchecked, mollification_delta

    l = rng.uniform(1.0, 2.0, size=(200, 3))
    l[7] = [2.0, 1.0, 1.0]  # flat: mollified
    l[9] = [1.0, 0.5, 0.5 + 1e-12]  # nearly flat, but "raise" accepts it: left alone
    F = np.arange(600).reshape(200, 3)  # separate faces: each mended alone
    met = metric_intrinsic_unchecked(l, "mollify", F, 600)
    s = met.scale
    assert mollification_delta(l / s) == pytest.approx(1e-6 * 2 / s, rel=1e-12)
    expected = l / s
    # the face's own increment: 1e-6 of its longest side minus its slack (0)
    expected[7] += 1e-6 * l[7].max() / s
    np.testing.assert_array_equal(met.lengths, expected)
    ddg.face_areas_intrinsic(l[9:10], [[0, 1, 2]], n_vertices=3, degenerate="raise")
    assert met.keep.all()
