"""Tests for ddgkit.geodesics.fast_marching (Kimmel-Sethian FMM, SCOPE A8)."""

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import ParameterError
from ddgkit.geodesics import (
    FastMarchingDistanceSolver,
    _fmm_kernels,
    dijkstra_distance,
    fast_marching_distance,
)


def sphere_errors(k):
    V, F = ddg.icosphere(radius=1.0, subdivisions=k)
    exact = np.arccos(np.clip(V @ V[0], -1, 1))
    m = exact > 0
    d = fast_marching_distance(V, F, 0)
    rel = np.abs(d - exact)[m] / exact[m]
    return rel.mean(), rel.max(), V, F, exact


# -- 1. by hand -----------------------------------------------------------------


def test_equilateral_triangle():
    V = np.array([[0.0, 0, 0], [2, 0, 0], [1, np.sqrt(3), 0]])
    np.testing.assert_allclose(fast_marching_distance(V, [[0, 1, 2]], 0), [0, 2, 2], atol=1e-15)


def test_crosses_faces_where_dijkstra_follows_edges():
    # square split along 1-3: the corner 2 is sqrt 2 from 0 through the faces;
    # the edge graph has to go 0-1-2 (length 2)
    V = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    F = [[0, 1, 3], [1, 2, 3]]
    assert fast_marching_distance(V, F, 0)[2] == pytest.approx(np.sqrt(2), abs=1e-14)
    assert dijkstra_distance(V, F, 0)[2] == pytest.approx(2.0)


def test_non_causal_update_falls_back_to_edges():
    # both known vertices at distance 0 (two sources): no planar source fits,
    # the third vertex gets the shorter edge
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.3, 0.4, 0]])
    d = fast_marching_distance(V, [[0, 1, 2]], [0, 1])
    assert d[2] == pytest.approx(0.5, abs=1e-15)


# -- 2. closed forms --------------------------------------------------------------


def test_exact_for_a_point_source_on_a_regular_flat_grid():
    # the virtual-source update reproduces a planar point source exactly
    V, F = ddg.grid(11, 11)
    d = fast_marching_distance(V, F, 60)
    np.testing.assert_allclose(d, np.linalg.norm(V - V[60], axis=1), rtol=0, atol=1e-13)


def test_nearly_exact_on_a_jittered_flat_grid_with_obtuse_triangles():
    V, F = ddg.grid(21, 21, jitter=0.3, seed=3)
    c = int(np.argmin(np.linalg.norm(V[:, :2] - 0.5, axis=1)))
    solver = FastMarchingDistanceSolver(V, F)
    assert solver.n_obtuse > 50 and solver.n_unfolded > 0.9 * solver.n_obtuse
    h = ddg.edge_lengths(V, F).mean()
    err = np.abs(solver.distance(c) - np.linalg.norm(V - V[c], axis=1))
    assert err.max() < 1e-3 * h


def test_unfolding_obtuse_corners_improves_accuracy(monkeypatch):
    V, F = ddg.grid(21, 21, jitter=0.3, seed=3)
    c = int(np.argmin(np.linalg.norm(V[:, :2] - 0.5, axis=1)))
    exact = np.linalg.norm(V - V[c], axis=1)
    with_unfold = np.abs(fast_marching_distance(V, F, c) - exact).mean()
    monkeypatch.setattr(_fmm_kernels, "MAX_UNFOLD", 0)
    without = np.abs(fast_marching_distance(V, F, c) - exact).mean()
    assert with_unfold < 0.1 * without


def test_sphere_antipode_and_first_order_convergence():
    means = []
    for k in (2, 3, 4):
        mean, mx, V, F, exact = sphere_errors(k)
        means.append(mean)
    assert means[-1] < 5e-3
    orders = np.log2(np.divide(means[:-1], means[1:]))
    assert np.all(orders > 0.9), orders


def test_beats_dijkstra_by_a_wide_margin():
    mean, _, V, F, exact = sphere_errors(4)
    m = exact > 0
    dij = np.mean(np.abs(dijkstra_distance(V, F, 0) - exact)[m] / exact[m])
    assert mean < dij / 10


# -- 3. identities -------------------------------------------------------------------


def test_zero_at_sources_and_positive_elsewhere(mesh):
    V, F = mesh
    s = [0, len(V) // 2]
    d = fast_marching_distance(V, F, s)
    assert np.all(d[s] == 0.0)
    others = np.setdiff1d(np.arange(len(V)), s)
    assert np.all(d[others] > 0) and np.all(np.isfinite(d))


def test_nearly_symmetric_and_triangle_inequality():
    V, F = ddg.icosphere(1.0, 3)
    a, b, c = 0, 200, 500
    solver = FastMarchingDistanceSolver(V, F)
    da, db = solver.distance(a), solver.distance(b)
    assert da[b] == pytest.approx(db[a], rel=0.02)
    assert da[c] <= da[b] + db[c] + 1e-12


def test_multiple_sources_equal_min_of_single_sources_off_the_bisector():
    # the joint front equals the nearest single front wherever the two single
    # distances differ by more than a few edges; near the equidistant set a
    # triangle update mixes the fronts, which is within the O(h) error
    V, F = ddg.icosphere(1.0, 3)
    h = ddg.edge_lengths(V, F).mean()
    solver = FastMarchingDistanceSolver(V, F)
    a, b = solver.distance(0), solver.distance(100)
    ab = solver.distance([0, 100])
    far = np.abs(a - b) > 3 * h
    np.testing.assert_array_equal(ab[far], np.minimum(a, b)[far])
    assert np.abs(ab - np.minimum(a, b)).max() < 0.5 * h
    assert np.all(ab <= np.minimum(a, b) + 1e-12)


def test_solver_equals_one_off(mesh):
    V, F = mesh
    solver = FastMarchingDistanceSolver(V, F)
    np.testing.assert_array_equal(solver.distance([1, 2]), fast_marching_distance(V, F, [1, 2]))


def test_scaling():
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=8)
    np.testing.assert_allclose(
        fast_marching_distance(3.5 * V, F, 4), 3.5 * fast_marching_distance(V, F, 4), rtol=1e-12
    )


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_rigid_motion_and_scaling(seed, scale):
    # the internal Z-order renumbering depends on the placement; the result must not
    V, F = ddg.grid(12, 9, jitter=0.3, seed=5)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    d0 = fast_marching_distance(V, F, 17)
    d1 = fast_marching_distance(scale * V @ Q.T + rng.normal(size=3), F, 17)
    np.testing.assert_allclose(d1, scale * d0, rtol=1e-9)


def test_unreachable_components_are_inf():
    V1, F1 = ddg.icosphere(1.0, 1)
    V = np.vstack([V1, V1 + 5.0, [[9.0, 9, 9]]])
    F = np.vstack([F1, F1 + len(V1)])
    d = fast_marching_distance(V, F, 0)
    assert np.all(np.isfinite(d[: len(V1)])) and np.all(np.isinf(d[len(V1):]))
    d = fast_marching_distance(V, F, [0, len(V1)])
    assert np.all(np.isfinite(d[:-1])) and np.isinf(d[-1])


def test_degenerate_face_gives_no_nan():
    # a zero-area sliver is mollified, not divided by
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0]])
    d = fast_marching_distance(V, [[0, 1, 3], [1, 2, 3], [0, 2, 1]], 0)
    assert np.all(np.isfinite(d)) and d[2] == pytest.approx(2.0, rel=1e-5)


def test_import_ddgkit_does_not_import_numba():
    code = "import sys, ddgkit, ddgkit.geodesics; assert 'numba' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


# -- 6. errors -------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [12, -1, [0, 99], 1.5])
def test_source_out_of_range_names_the_argument(bad):
    V, F = ddg.icosphere(1.0, 0)
    with pytest.raises(ParameterError, match="sources"):
        fast_marching_distance(V, F, bad)
    with pytest.raises(ParameterError, match="sources"):
        FastMarchingDistanceSolver(V, F).distance(bad)


# -- regression: extreme scales and zero-length sides (reliability F1, F23) -------


@pytest.mark.parametrize("s", [1e-300, 1e-200, 1e200, 1e300])
def test_extreme_scales_give_the_scaled_distance(s):
    V, F = ddg.icosphere(1.0, 2)
    base = ddg.fast_marching_distance(V, F, [0])
    d = ddg.fast_marching_distance(V * s, F, [0])
    assert np.abs(d / s - base).max() <= 1e-12 * base.max()


def test_coincident_vertices_give_zero_distance():
    d = ddg.fast_marching_distance(np.zeros((3, 3)), [[0, 1, 2]], [0])
    assert d.tolist() == [0.0, 0.0, 0.0]


def test_a_collapsed_side_beside_a_good_face_stays_finite():
    # vertices 2 and 3 coincide: face (0, 2, 3) has a zero-length side
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, 1, 0]])
    d = ddg.fast_marching_distance(V, [[0, 1, 2], [0, 2, 3]], [1])
    assert np.isfinite(d).all()
    assert d[2] == pytest.approx(np.hypot(0.5, 1.0))
