"""Tests for ddgkit.geodesics.dijkstra (SCOPE A8)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import MeshError, ParameterError
from ddgkit.geodesics import dijkstra_distance

SQUARE_V = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
SQUARE_F = np.array([[0, 1, 2], [0, 2, 3]])


# -- 1. by hand -----------------------------------------------------------------


def test_square_split_along_its_diagonal():
    # edges 01, 12, 23, 30 of length 1 and the diagonal 02 of length sqrt 2
    d = dijkstra_distance(SQUARE_V, SQUARE_F, 1)
    np.testing.assert_allclose(d, [1.0, 0.0, 1.0, 2.0], rtol=0, atol=1e-15)
    d = dijkstra_distance(SQUARE_V, SQUARE_F, 0)
    np.testing.assert_allclose(d, [0.0, 1.0, np.sqrt(2), 1.0], rtol=0, atol=1e-15)


def test_returns_float64_of_length_n():
    d = dijkstra_distance(SQUARE_V, SQUARE_F, [0])
    assert d.dtype == np.float64 and d.shape == (4,)


# -- 2. closed forms --------------------------------------------------------------


def test_exact_along_a_straight_row_of_a_grid():
    V, F = ddg.grid(9, 5, size=(2.0, 1.0))
    row = np.flatnonzero(np.abs(V[:, 1]) < 1e-12)
    d = dijkstra_distance(V, F, row[0])
    np.testing.assert_allclose(d[row], V[row, 0] - V[row[0], 0], rtol=0, atol=1e-14)


def test_upper_bound_of_euclidean_distance_on_a_flat_mesh(flat_grid):
    # every edge path is at least as long as the straight segment
    V, F = flat_grid
    d = dijkstra_distance(V, F, 40)
    assert np.all(d >= np.linalg.norm(V - V[40], axis=1) - 1e-14)


def test_sphere_error_does_not_vanish_under_refinement():
    # graph distance on an icosphere overestimates great circles by ~8 % at any level
    errs = []
    for k in (2, 3):
        V, F = ddg.icosphere(radius=1.0, subdivisions=k)
        exact = np.arccos(np.clip(V @ V[0], -1, 1))
        d = dijkstra_distance(V, F, 0)
        m = exact > 0
        errs.append(np.mean((d - exact)[m] / exact[m]))
    assert 0.05 < errs[0] < 0.12 and 0.05 < errs[1] < 0.12


# -- 3. identities -----------------------------------------------------------------


def test_symmetric_and_triangle_inequality(mesh):
    V, F = mesh
    a, b, c = 0, len(V) // 3, 2 * len(V) // 3
    da, db = dijkstra_distance(V, F, a), dijkstra_distance(V, F, b)
    assert da[b] == pytest.approx(db[a], rel=1e-14)
    assert da[c] <= da[b] + db[c] + 1e-12


def test_multiple_sources_is_the_minimum_of_single_sources(mesh):
    V, F = mesh
    s = [0, len(V) // 2, len(V) - 1]
    single = np.min([dijkstra_distance(V, F, i) for i in s], axis=0)
    np.testing.assert_array_equal(dijkstra_distance(V, F, s), single)


def test_duplicate_sources_are_harmless():
    V, F = ddg.icosphere(1.0, 1)
    np.testing.assert_array_equal(dijkstra_distance(V, F, [3, 3]), dijkstra_distance(V, F, 3))


def test_limit_marks_far_vertices_unreachable():
    V, F = ddg.icosphere(1.0, 2)
    full = dijkstra_distance(V, F, 0)
    lim = dijkstra_distance(V, F, 0, limit=1.0)
    near = full <= 1.0
    np.testing.assert_array_equal(lim[near], full[near])
    assert np.all(np.isinf(lim[~near]))


def test_unreachable_vertices_are_inf():
    V1, F1 = ddg.icosphere(1.0, 1)
    V = np.vstack([V1, V1 + 5.0, [[9.0, 9, 9]]])           # two spheres and a lone vertex
    F = np.vstack([F1, F1 + len(V1)])
    d = dijkstra_distance(V, F, 0)
    assert np.all(np.isfinite(d[: len(V1)]))
    assert np.all(np.isinf(d[len(V1):]))
    # the lone vertex as a source: 0 at itself, inf everywhere else
    d = dijkstra_distance(V, F, len(V) - 1)
    assert d[-1] == 0.0 and np.all(np.isinf(d[:-1]))


# -- 4. invariance --------------------------------------------------------------------


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_rigid_motion_and_scaling(seed, scale):
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=12, n_minor=6)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    d0 = dijkstra_distance(V, F, 5)
    d1 = dijkstra_distance(scale * V @ Q.T + rng.normal(size=3), F, 5)
    np.testing.assert_allclose(d1, scale * d0, rtol=1e-9)


# -- 6. errors -------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [4, -1, [0, 7]])
def test_source_out_of_range_names_the_argument(bad):
    with pytest.raises(ParameterError, match="sources"):
        dijkstra_distance(SQUARE_V, SQUARE_F, bad)


def test_empty_sources_rejected():
    with pytest.raises(ParameterError, match="sources"):
        dijkstra_distance(SQUARE_V, SQUARE_F, [])


@pytest.mark.parametrize("limit", [0.0, -1.0, np.nan])
def test_bad_limit_names_the_argument(limit):
    with pytest.raises(ParameterError, match="limit"):
        dijkstra_distance(SQUARE_V, SQUARE_F, 0, limit=limit)


def test_bad_face_index_names_the_face():
    with pytest.raises(MeshError, match=r"face 1 .*vertex 9"):
        dijkstra_distance(SQUARE_V, [[0, 1, 2], [0, 2, 9]], 0)


@settings(max_examples=20, deadline=None)
@given(sources=st.lists(st.integers(0, 191), min_size=1, max_size=6))
def test_any_source_set_gives_the_minimum_of_single_sources(sources):
    # Dijkstra from a set is exactly the pointwise minimum over its members
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=12)
    single = np.min([dijkstra_distance(V, F, s) for s in sources], axis=0)
    np.testing.assert_array_equal(dijkstra_distance(V, F, sources), single)


def test_exact_on_a_regular_grid_in_the_grid_metric():
    # on a grid whose squares are split along one diagonal direction, the edge
    # graph distance from a corner is dx + dy - (2 - sqrt 2) min(dx, dy) when the
    # diagonals point away from the corner, else dx + dy (closed form of the graph)
    V, F = ddg.grid(6, 6)
    h = 1.0 / 5
    d = dijkstra_distance(V, F, 0)
    dx, dy = np.abs(V[:, 0] - V[0, 0]) / h, np.abs(V[:, 1] - V[0, 1]) / h
    with_diag = h * (dx + dy - (2 - np.sqrt(2)) * np.minimum(dx, dy))
    without = h * (dx + dy)
    ok = np.isclose(d, with_diag, atol=1e-12) | np.isclose(d, without, atol=1e-12)
    assert ok.all()
    assert np.isclose(d, with_diag, atol=1e-12).all() or np.isclose(d, without, atol=1e-12).all()


# -- regression: extreme scales (reliability issue F2) ---------------------------


@pytest.mark.parametrize("s", [1e-300, 1e-200, 1e200, 1e300])
def test_extreme_scales_give_the_scaled_distance(s):
    V, F = ddg.icosphere(1.0, 2)
    base = dijkstra_distance(V, F, [0])
    d = dijkstra_distance(V * s, F, [0])
    assert np.abs(d / s - base).max() <= 1e-12 * base.max()
    # the limit is measured in the same units
    lim = dijkstra_distance(V * s, F, [0], limit=1.0 * s)
    assert np.array_equal(np.isinf(lim), base > 1.0)
