"""Tests for ddgkit.geodesics.paths: geodesic paths and isolines (SCOPE A8)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import ParameterError
from ddgkit.geodesics import FastMarchingDistanceSolver, heat_method_distance
from ddgkit.geodesics.paths import geodesic_path, isolines


def polyline_length(P):
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())


def on_mesh_edges(P, V, F, tol=1e-9):
    """Every point lies on some edge segment of the mesh."""
    E = ddg.edges(F, n_vertices=len(V))
    A, B = V[E[:, 0]], V[E[:, 1]]
    AB = B - A
    proj = np.einsum("ped,ed->pe", P[:, None, :] - A[None], AB)
    t = np.clip(proj / np.einsum("ed,ed->e", AB, AB), 0, 1)
    dist = np.linalg.norm(P[:, None, :] - (A[None] + t[..., None] * AB[None]), axis=2).min(axis=1)
    return np.all(dist < tol)


# -- geodesic_path -----------------------------------------------------------------


def test_straight_line_down_a_linear_field():
    # d = x is the distance to the side x = 0 and is linear on every face, so
    # the path is exactly the horizontal segment to that side
    V, F = ddg.grid(9, 9, jitter=0.3, seed=2)
    tgt = int(np.argmin(np.linalg.norm(V[:, :2] - [0.8, 0.45], axis=1)))
    P = geodesic_path(V, F, V[:, 0], tgt)
    np.testing.assert_array_equal(P[0], V[tgt])
    np.testing.assert_allclose(P[:, 1], V[tgt, 1], atol=1e-12)
    assert P[-1, 0] == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.diff(P[:, 0]) < 0)
    assert on_mesh_edges(P, V, F)


def test_nearly_straight_to_a_point_on_a_jittered_grid():
    V, F = ddg.grid(15, 15, jitter=0.3, seed=2)
    h = ddg.edge_lengths(V, F).mean()
    src, tgt = 16, 208
    d = np.linalg.norm(V - V[src], axis=1)
    P = geodesic_path(V, F, d, tgt)
    np.testing.assert_allclose(P[-1], V[src], atol=1e-12)
    u = (V[src] - V[tgt]) / np.linalg.norm(V[src] - V[tgt])
    off = (P - V[tgt]) - np.outer((P - V[tgt]) @ u, u)
    assert np.abs(off).max() < 0.5 * h
    assert polyline_length(P) == pytest.approx(d[tgt], rel=0.01)
    assert on_mesh_edges(P, V, F)


def test_great_circle_on_a_sphere_from_the_exact_distance():
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    exact = np.arccos(np.clip(V @ V[0], -1, 1))
    for tgt in (100, 400):
        P = geodesic_path(V, F, exact, tgt)
        np.testing.assert_allclose(P[-1], V[0], atol=1e-12)
        # the chordal polyline on the faces is within 1 % of the arc length
        assert polyline_length(P) == pytest.approx(exact[tgt], rel=0.01)
        n = np.cross(V[0], V[tgt])
        assert np.abs(P @ (n / np.linalg.norm(n))).max() < 0.03    # close to the plane


@pytest.mark.parametrize("method", ["fmm", "heat"])
def test_path_down_a_computed_distance_reaches_the_source(method):
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=32, n_minor=16)
    d = (FastMarchingDistanceSolver(V, F).distance(0) if method == "fmm"
         else heat_method_distance(V, F, 0))
    tgt = int(np.argsort(d)[len(d) // 2])
    P = geodesic_path(V, F, d, tgt)
    np.testing.assert_allclose(P[-1], V[0], atol=1e-12)
    assert polyline_length(P) == pytest.approx(d[tgt], rel=0.05)
    assert on_mesh_edges(P, V, F)


def test_path_values_decrease_monotonically():
    V, F = ddg.icosphere(1.0, 3)
    d = FastMarchingDistanceSolver(V, F).distance([0, 50])
    P = geodesic_path(V, F, d, 500)
    # distance along the path to the source reached decreases to 0
    end = int(np.argmin(np.linalg.norm(V - P[-1], axis=1)))
    assert end in (0, 50)
    steps = np.linalg.norm(P - V[end], axis=1)
    assert steps[-1] < 1e-12 and steps[0] > steps[-1]


def test_path_from_a_source_is_one_point():
    V, F = ddg.icosphere(1.0, 1)
    d = np.arccos(np.clip(V @ V[0], -1, 1))
    assert geodesic_path(V, F, d, 0).shape == (1, 3)


def test_path_to_an_unreachable_target_raises_naming_it():
    # reliability issue F19: two disjoint spheres, the source on the first
    V1, F1 = ddg.icosphere(1.0, 1)
    V = np.vstack([V1, V1 + [5.0, 0, 0]])
    F = np.vstack([F1, F1 + len(V1)])
    d = ddg.fast_marching_distance(V, F, [0])
    far = len(V1) + 3
    assert np.isinf(d[far])
    with pytest.raises(ParameterError, match=rf"`target` vertex {far}\b.*no source") as e:
        geodesic_path(V, F, d, far)
    assert e.value.parameter == "target" and e.value.vertex == far
    assert geodesic_path(V, F, d, 3).shape[0] >= 2  # the reachable sphere still works


def test_max_steps_bounds_the_path():
    V, F = ddg.icosphere(1.0, 3)
    d = np.arccos(np.clip(V @ V[0], -1, 1))
    P = geodesic_path(V, F, d, int(np.argmin(V @ V[0])), max_steps=3)
    assert len(P) <= 7


def test_path_errors_name_the_argument():
    V, F = ddg.icosphere(1.0, 1)
    d = np.zeros(len(V))
    with pytest.raises(ParameterError, match="distance"):
        geodesic_path(V, F, d[:-1], 0)
    bad = d.copy()
    bad[3] = np.nan
    with pytest.raises(ParameterError, match=r"distance.*vertex 3"):
        geodesic_path(V, F, bad, 0)
    with pytest.raises(ParameterError, match="target"):
        geodesic_path(V, F, d, len(V))
    with pytest.raises(ParameterError, match="max_steps"):
        geodesic_path(V, F, d, 0, max_steps=0)


# -- isolines ----------------------------------------------------------------------------


def test_isoline_of_a_linear_function_by_hand():
    # u = x on the unit square: the level 0.25 crosses both triangles, at x = 0.25
    V = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    F = [[0, 1, 2], [0, 2, 3]]
    (seg,) = isolines(V, F, V[:, 0], [0.25])
    assert seg.shape == (2, 2, 3)
    np.testing.assert_allclose(seg[..., 0], 0.25, atol=1e-15)
    # the two segments join into the line x = 0.25 from y = 0 to y = 1
    ys = np.sort(seg[..., 1].ravel())
    np.testing.assert_allclose(ys, [0.0, 0.25, 0.25, 1.0], atol=1e-15)


def test_isolines_of_the_exact_sphere_distance_are_circles():
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    exact = np.arccos(np.clip(V @ V[0], -1, 1))
    levels = [0.5, 1.5, 2.5]
    for c, seg in zip(levels, isolines(V, F, exact, levels), strict=True):
        P = seg.reshape(-1, 3)
        assert len(seg) > 10
        # on the chordal mesh the points sit at angle c from the source, to O(h^2)
        ang = np.arccos(np.clip(P @ V[0] / np.linalg.norm(P, axis=1), -1, 1))
        assert np.abs(ang - c).max() < 0.02


def test_isolines_levels_as_a_count_and_inf_skipped():
    V, F = ddg.icosphere(1.0, 2)
    u = V[:, 2].copy()
    segs = isolines(V, F, u, 3)
    assert len(segs) == 3 and all(s.shape[1:] == (2, 3) for s in segs)
    np.testing.assert_allclose(segs[1].reshape(-1, 3)[:, 2], 0.0, atol=1e-12)   # middle level z=0
    u[0] = np.inf
    assert all(np.isfinite(s).all() for s in isolines(V, F, u, [0.0, 0.5]))


def test_level_outside_the_range_gives_no_segments():
    V, F = ddg.icosphere(1.0, 1)
    (seg,) = isolines(V, F, V[:, 0], [5.0])
    assert seg.shape == (0, 2, 3)


def test_isolines_errors_name_the_argument():
    V, F = ddg.icosphere(1.0, 1)
    with pytest.raises(ParameterError, match="`u`"):
        isolines(V, F, np.zeros(3), [0.0])
    with pytest.raises(ParameterError, match="levels"):
        isolines(V, F, np.zeros(len(V)), [[0.0]])
    with pytest.raises(ParameterError, match="levels"):
        isolines(V, F, np.zeros(len(V)), [np.nan])
    with pytest.raises(ParameterError, match="levels"):
        isolines(V, F, np.zeros(len(V)), 0)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_isolines_of_a_linear_function_are_exact_lines(seed):
    # u = g . x is linear on every face, so each segment lies on the line g . x = c,
    # and the level set is cut into one segment per face that it crosses
    rng = np.random.default_rng(seed)
    V, F = ddg.grid(8, 8, jitter=0.25, seed=int(rng.integers(0, 1000)))
    g = rng.normal(size=3)
    g[2] = 0.0
    u = V @ g
    levels = np.sort(rng.uniform(u.min(), u.max(), size=3))
    for c, seg in zip(levels, isolines(V, F, u, levels), strict=True):
        np.testing.assert_allclose(seg.reshape(-1, 3) @ g, c, atol=1e-12 * np.abs(g).sum())
        above = u[F] >= c
        crossed = above.any(axis=1) & ~above.all(axis=1)
        assert len(seg) == int(crossed.sum())


def test_geodesic_path_on_a_plane_with_the_exact_distance():
    # the exact Euclidean distance from the centre of a regular grid: along the
    # grid axes and diagonals the path is the straight segment to rounding; in
    # other directions the piecewise-linear interpolant of |x - x0| bends it a
    # little (measured +0.9 % for target 3, most of it in the source's ring)
    V, F = ddg.grid(9, 9)
    src = 40
    d = np.linalg.norm(V - V[src], axis=1)
    for tgt in (0, 8, 72, 80, 4, 36, 44, 76, 3, 77, 20):
        P = geodesic_path(V, F, d, tgt)
        np.testing.assert_allclose(P[-1], V[src], atol=1e-12)
        straight = tgt in (0, 8, 72, 80, 4, 36, 44, 76)
        rel = 1e-9 if straight else 0.015
        assert polyline_length(P) == pytest.approx(d[tgt], rel=rel)
        assert on_mesh_edges(P, V, F)
