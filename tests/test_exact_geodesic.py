"""Exact polyhedral geodesic distance (SCOPE G1): closed forms, pygeodesic, odd input."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import ParameterError
from ddgkit.geodesics import ExactGeodesicSolver, exact_geodesic_distance


def _pygeodesic(V, F, s):
    pg = pytest.importorskip("pygeodesic.geodesic")
    return pg.PyGeodesicAlgorithmExact(V, F).geodesicDistances(np.array([s]), None)[0]


def _rel(d, e):
    return float(np.max(np.abs(d - e)) / np.max(e))


# -- closed forms ----------------------------------------------------------------------------


@pytest.mark.parametrize("jitter", [0.0, 0.3])
def test_flat_grid_gives_the_euclidean_distance(jitter):
    V, F = ddg.grid(12, 9, size=(1.3, 1.0), jitter=jitter, seed=3)  # a convex rectangle
    for s in (0, 50, 107):
        d = exact_geodesic_distance(V, F, s)
        e = np.linalg.norm(V - V[s], axis=1)
        assert np.max(np.abs(d - e)) < 1e-12 * e.max()


def test_open_cylinder_is_its_unrolled_strip():
    N, H, r = 16, 6, 1.0
    V, F = ddg.cylinder(radius=r, height=2.0, n_around=N, n_height=H)
    s = 2  # angle 0, ring 2
    d = exact_geodesic_distance(V, F, s)
    j, i = np.divmod(np.arange(N * H), H)
    chord = 2 * r * np.sin(np.pi / N)
    e = np.hypot(np.minimum(j, N - j) * chord, V[:, 2] - V[s, 2])
    assert np.max(np.abs(d - e)) < 1e-12


def test_flat_cone_unrolled():
    # a fan of 6 triangles with apex angle sum pi (a cone); the distance from the apex
    # is the radius, and between two rim vertices the unrolled chord
    n = 6
    total = np.pi
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    # a cone with apex angle sum `total`: rim vertices at slant distance 1
    h = np.sqrt(1 - (total / (2 * np.pi)) ** 2)
    rr = total / (2 * np.pi)
    V = np.vstack([[0, 0, h], np.c_[rr * np.cos(a), rr * np.sin(a), np.zeros(n)]])
    F = np.array([[0, 1 + k, 1 + (k + 1) % n] for k in range(n)])
    d = exact_geodesic_distance(V, F, 0)
    assert np.allclose(d[1:], 1.0, atol=1e-15, rtol=0)
    d = exact_geodesic_distance(V, F, 1)
    step = np.arccos(np.dot(V[1] - V[0], V[2] - V[0]))  # unrolled angle per face
    k = np.minimum(np.arange(n), n - np.arange(n))
    # at most pi apart in the unrolled fan: the chord; otherwise through the apex
    e = np.where(k * step < np.pi, 2 * np.sin(k * step / 2), 2.0)
    assert np.max(np.abs(d[1:] - e)) < 1e-14


# -- against pygeodesic ----------------------------------------------------------------------


def _jittered_sphere():
    V, F = ddg.icosphere(1.0, 3)
    rng = np.random.default_rng(7)
    return V * rng.uniform(0.9, 1.1, size=(len(V), 1)), F


SHAPES = {
    "icosphere": lambda: ddg.icosphere(1.0, 3),
    "uv_sphere": lambda: ddg.uv_sphere(radius=2.0, n_lat=12, n_lon=24),
    "torus": lambda: ddg.torus(major=2.0, minor=0.7, n_major=24, n_minor=12),
    "jittered_grid": lambda: ddg.grid(9, 9, jitter=0.3, seed=1),
    "cylinder": lambda: ddg.cylinder(radius=1.0, height=2.0, n_around=16, n_height=6),
    "jittered_sphere": _jittered_sphere,
}


@pytest.mark.crosscheck
@pytest.mark.parametrize("name", sorted(SHAPES))
def test_matches_pygeodesic_on_shapes(name):
    V, F = SHAPES[name]()
    solver = ExactGeodesicSolver(V, F)
    for s in (0, len(V) // 3, len(V) - 1):
        assert _rel(solver.distance(s), _pygeodesic(V, F, s)) < 1e-10


SHARED_SMALL = ["spot.obj", "cow.obj", "fandisk.obj", "homer.obj", "cheburashka.obj",
                "rocker-arm.obj"]


@pytest.mark.crosscheck
@pytest.mark.parametrize("name", SHARED_SMALL)
def test_matches_pygeodesic_on_shared_meshes(name, shared_meshes_dir):
    from ddgkit.io import read_mesh

    V, F = read_mesh(shared_meshes_dir / name)
    d = exact_geodesic_distance(V, F, 0)
    assert _rel(d, _pygeodesic(V, F, 0)) < 1e-10


def _midpoint_subdivision(V, F):
    """1-to-4 split at edge midpoints, not moved: every new vertex is flat (angle sum 2 pi)."""
    n = len(V)
    E = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    key, inv = np.unique(E[:, 0] * n + E[:, 1], return_inverse=True)
    mid = n + inv.reshape(3, -1).T  # ab, bc, ca
    V2 = np.vstack([V, 0.5 * (V[key // n] + V[key % n])])
    a, b, c = F.T
    ab, bc, ca = mid.T
    F2 = np.concatenate([np.c_[a, ab, ca], np.c_[ab, b, bc], np.c_[ca, bc, c], np.c_[ab, bc, ca]])
    return V2, F2


@pytest.mark.crosscheck
@pytest.mark.parametrize("name", ["icosphere", "torus", "jittered_sphere"])
def test_flat_vertices_of_a_subdivided_surface_match_pygeodesic(name):
    # the midpoints are flat and emit no windows (pygeodesic's do); shortest paths run
    # straight through them, along the rays where the windows split at them meet, and
    # the old vertices lie exactly on such rays from the sources (collinear with
    # midpoints), the case a missing pseudo-source would get wrong
    V, F = _midpoint_subdivision(*SHAPES[name]())
    solver = ExactGeodesicSolver(V, F)
    n_old = len(SHAPES[name]()[0])
    # no midpoint is treated as a saddle (the solver's vertices are renumbered)
    assert not solver._pseudo[solver._inv[n_old:]].any()
    for s in (0, n_old // 2, len(V) - 1):  # old vertices and a midpoint
        assert _rel(solver.distance(s), _pygeodesic(V, F, s)) < 1e-10


def test_growing_tables_give_the_same_distances():
    # the window table starts at 8 rows and the heap small, so both double many
    # times (the library reserves about as many rows as it expects windows)
    from ddgkit._kernels import exact_geodesic as K

    V, F = ddg.load_spot()
    S = ExactGeodesicSolver(V, F)
    ref = S.distance(0)
    src = np.unique(S._inv[[0]])
    d = np.full(len(V), np.inf)
    nw = K.propagate(S._FI, S._FG, S._n_edges, S._pseudo, S._vf_ptr, S._vf_face,
                     S._vf_corner, src, np.zeros(0, dtype=np.int64), d, 1e-12, 8)
    assert nw == S.n_windows > 10_000
    from ddgkit._frame import scale_back

    np.testing.assert_array_equal(scale_back(d[S._inv], S._scale), ref)


def test_flat_vertices_leave_the_plane_euclidean():
    # a subdivided flat grid: every interior vertex is flat; straight lines through
    # rows of vertices (collinear, exactly) still give the Euclidean distance
    V, F = _midpoint_subdivision(*ddg.grid(6, 5, size=(1.3, 1.0)))
    for s in (0, 7, len(V) - 1):
        d = exact_geodesic_distance(V, F, s)
        e = np.linalg.norm(V - V[s], axis=1)
        assert np.max(np.abs(d - e)) < 1e-12 * e.max()


@pytest.mark.crosscheck
@pytest.mark.slow
def test_matches_pygeodesic_on_the_bunny(shared_meshes_dir):
    from ddgkit.io import read_mesh

    V, F = read_mesh(shared_meshes_dir / "stanford-bunny.obj")
    d = exact_geodesic_distance(V, F, 100)
    e = _pygeodesic(V, F, 100)
    fin = np.isfinite(d)
    assert np.array_equal(fin, e < 1e100)  # the bunny has unreachable pieces
    assert _rel(d[fin], e[fin]) < 1e-10


# -- identities ------------------------------------------------------------------------------


def test_symmetric_and_several_sources_are_the_minimum():
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=24, n_minor=12)
    S = ExactGeodesicSolver(V, F)
    a, b = 5, 200
    da, db = S.distance(a), S.distance(b)
    assert abs(da[b] - db[a]) < 1e-12 * da[b]
    both = S.distance([a, b])
    assert np.max(np.abs(both - np.minimum(da, db))) < 1e-12 * da.max()
    assert both[a] == 0.0 and both[b] == 0.0


def test_targets_are_the_full_values_in_order():
    V, F = ddg.icosphere(1.0, 3)
    S = ExactGeodesicSolver(V, F)
    full = S.distance(0)
    near4 = np.argsort(full)[1:4]  # three vertices near the source
    t = np.r_[near4[2], near4[0], near4[0], near4[1]]
    assert np.array_equal(S.distance(0, targets=t), full[t])
    near = S.n_windows
    S.distance(0)
    assert near < S.n_windows  # stopped early: the targets are near the source
    assert exact_geodesic_distance(V, F, 0, targets=400).tolist() == [full[400]]


def test_triangle_inequality_and_bounds_against_dijkstra():
    V, F = _jittered_sphere()
    d = exact_geodesic_distance(V, F, 0)
    assert np.all(d <= ddg.dijkstra_distance(V, F, 0) + 1e-12)
    assert np.all(d >= np.linalg.norm(V - V[0], axis=1) - 1e-12)


def test_scale_near_the_float64_limits():
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=12, n_minor=8)
    d = exact_geodesic_distance(V, F, 0)
    for s in (2.0**-1000, 1e300):
        ds = exact_geodesic_distance(V * s, F, 0)
        assert np.all(np.isfinite(ds))
        assert np.max(np.abs(ds / s - d)) < 1e-12 * d.max()


# -- odd input -------------------------------------------------------------------------------


def test_pieces_and_unused_vertices_are_unreachable():
    V1, F1 = ddg.icosphere(1.0, 1)
    V = np.vstack([V1, V1 + 5, [[9, 9, 9]]])
    F = np.vstack([F1, F1 + len(V1)])
    d = exact_geodesic_distance(V, F, 0)
    assert np.all(np.isfinite(d[: len(V1)]))
    assert np.all(np.isinf(d[len(V1):]))


def test_non_manifold_edge_is_cut():
    # three pages hinged on the edge 0-1 (z axis); tips 2, 3, 4
    V = np.array([[0, 0, 0], [0, 0, 1], [1, 0, 0.5], [-1, 0, 0.5], [0, 1, 0.5]], float)
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    d = exact_geodesic_distance(V, F, 2)
    # no path crosses the hinge's interior: through an endpoint, |2 0| + |0 t|
    via = np.linalg.norm(V[2] - V[0]) + np.linalg.norm(V[[3, 4]] - V[0], axis=1)
    assert np.allclose(d[[3, 4]], via, rtol=1e-15)
    assert d[0] == d[1] == np.linalg.norm(V[2] - V[0])


def test_pinched_vertex_passes_distance_between_fans():
    # two cones (angle sums below 2 pi) sharing only their apex 0
    a = np.linspace(0, 2 * np.pi, 5, endpoint=False)
    ring = np.c_[np.cos(a), np.sin(a), np.zeros(5)]
    V = np.vstack([[0, 0, 0], ring + [0, 0, 1], ring - [0, 0, 1]])
    F = np.array([[0, 1 + k, 1 + (k + 1) % 5] for k in range(5)]
                 + [[0, 6 + (k + 1) % 5, 6 + k] for k in range(5)])
    d = exact_geodesic_distance(V, F, 1)
    assert np.isclose(d[6], 2 * np.sqrt(2), rtol=1e-15)


def test_inconsistent_orientation_does_not_matter():
    V, F = ddg.icosphere(1.0, 2)
    G = F.copy()
    G[::3] = G[::3, ::-1]
    assert np.max(np.abs(exact_geodesic_distance(V, G, 0) - exact_geodesic_distance(V, F, 0))) \
        < 1e-13


def test_degenerate_face_keeps_distances_finite():
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0]], float)
    F = np.array([[0, 1, 3], [1, 2, 3], [0, 2, 1]])  # the last one has zero area
    d = exact_geodesic_distance(V, F, 0)
    assert np.allclose(d, [0, 1, 2, np.sqrt(2)], rtol=1e-15)


@pytest.mark.parametrize("bad", [[], [-1], [99], [0.5]])
def test_bad_sources_name_the_argument(bad):
    V, F = ddg.icosphere(1.0, 1)
    with pytest.raises(ParameterError, match="sources"):
        exact_geodesic_distance(V, F, bad)


@pytest.mark.parametrize("bad", [[], [42], [-3]])
def test_bad_targets_name_the_argument(bad):
    V, F = ddg.icosphere(1.0, 1)
    with pytest.raises(ParameterError, match="targets"):
        ExactGeodesicSolver(V, F).distance(0, targets=bad)


def test_no_faces():
    d = exact_geodesic_distance(np.zeros((3, 3)), np.zeros((0, 3), dtype=int), 1)
    assert d.tolist() == [np.inf, 0.0, np.inf]


# -- the ddgkit geodesic command -------------------------------------------------------------


def test_cli_method_exact(tmp_path, capsys):
    from ddgkit.commands import geodesic
    from ddgkit.io import write_mesh

    V, F = ddg.grid(6, 6)
    p = tmp_path / "g.obj"
    write_mesh(p, V, F)
    out = tmp_path / "d.npy"
    parser = argparse.ArgumentParser(prog="ddgkit")
    geodesic.register(parser.add_subparsers())
    args = parser.parse_args(["geodesic", str(p), "--method", "exact", "-o", str(out)])
    assert args.func(args) == 0
    d = np.load(out)
    assert np.max(np.abs(d - np.linalg.norm(V - V[0], axis=1))) < 1e-12
    assert "method exact" in capsys.readouterr().out
