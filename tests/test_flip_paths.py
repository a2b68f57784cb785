"""FlipOut shortest paths and loops by intrinsic edge flips (SCOPE V4)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.spatial import ConvexHull

import ddgkit as ddg
from ddgkit.cli import main
from ddgkit.errors import MeshError, NonManifoldError, ParameterError
from ddgkit.shapes import cylinder, grid, icosphere, torus


def _convex(k: int = 600, seed: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Convex hull of random points on an ellipsoid, faces outward (an irregular convex mesh)."""
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(k, 3))
    X = X / np.linalg.norm(X, axis=1)[:, None] * [1.5, 1.0, 0.7]
    F = ConvexHull(X).simplices.copy()
    nrm = np.cross(X[F[:, 1]] - X[F[:, 0]], X[F[:, 2]] - X[F[:, 0]])
    inward = (nrm * X[F].mean(axis=1)).sum(axis=1) < 0
    F[inward] = F[inward][:, [0, 2, 1]]
    return X, F


def _pairs(n: int, k: int, seed: int = 0) -> list[tuple[int, int]]:
    rng = np.random.default_rng(seed)
    return [(int(a), int(b)) for a, b in rng.integers(0, n, (k, 2)) if a != b]


def _polyline_length(P: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())


def _check_on_surface(V, F, p) -> None:
    """Every point is its barycentric combination of its face (to 1e-12), barycentrics valid."""
    assert p.faces.min() >= 0 and p.faces.max() < len(F)
    assert (p.barycentric >= 0).all()
    np.testing.assert_allclose(p.barycentric.sum(axis=1), 1.0, atol=1e-14)
    Q = np.einsum("ki,kij->kj", p.barycentric, V[F[p.faces]])
    scale = float(np.abs(V).max())
    assert np.abs(Q - p.points).max() <= 1e-12 * scale
    # the path's vertices are points of the polyline, ends included
    np.testing.assert_array_equal(p.points[0], V[p.vertices[0]])
    np.testing.assert_array_equal(p.points[-1], V[p.vertices[-1]])


def test_flat_grid_gives_the_straight_segment():
    V, F = grid(12, 9, size=(2.0, 1.0), jitter=0.2, seed=3)
    s = ddg.EdgeFlipGeodesicSolver(V, F)
    dj = ddg.dijkstra_distance(V, F, 0)
    for a, b in [(0, len(V) - 1), (5, 100), (17, 88), (3, 60)]:
        p = s.path(a, b)
        straight = float(np.linalg.norm(V[b] - V[a]))
        assert p.is_geodesic
        assert p.length == pytest.approx(straight, rel=1e-12)
        assert _polyline_length(p.points) == pytest.approx(straight, rel=1e-12)
        # every point on the segment a-b
        d = V[b] - V[a]
        t = (p.points - V[a]) @ d / (d @ d)
        assert np.abs(p.points - (V[a] + t[:, None] * d)).max() < 1e-12
        assert (np.diff(t) >= -1e-12).all()  # in order
        _check_on_surface(V, F, p)
        if a == 0:
            assert p.length <= dj[b]


def test_sphere_great_circle_distance():
    V, F = icosphere(radius=1.0, subdivisions=4)
    s = ddg.EdgeFlipGeodesicSolver(V, F)
    pairs = [(a, b) for a, b in _pairs(len(V), 12, seed=2) if V[a] @ V[b] > -0.9]
    for a, b in pairs[:8]:  # not nearly antipodal (there many geodesics are nearly shortest)
        p = s.path(a, b)
        gc = float(np.arccos(np.clip(V[a] @ V[b], -1, 1)))
        # the inscribed polyhedron's geodesics are shorter than the great circle, by the
        # discretisation (measured <= 0.06 %)
        assert gc * (1 - 2e-3) < p.length <= gc
        assert _polyline_length(p.points) == pytest.approx(p.length, rel=1e-9)
        _check_on_surface(V, F, p)
        # the polyline stays near the great circle's plane
        n = np.cross(V[a], V[b])
        n /= np.linalg.norm(n)
        assert np.abs(p.points @ n).max() < 0.02  # measured 0.011


def test_convex_mesh_exact_distance():
    geo = pytest.importorskip("pygeodesic.geodesic")
    V, F = _convex()
    s = ddg.EdgeFlipGeodesicSolver(V, F)
    exact = geo.PyGeodesicAlgorithmExact(V, F)
    rel = []
    for a, b in _pairs(len(V), 30):
        p = s.path(a, b)
        d = exact.geodesicDistance(a, b)[0]
        dj = ddg.dijkstra_distance(V, F, a)[b]
        assert p.is_geodesic
        assert d * (1 - 1e-12) <= p.length <= dj * (1 + 1e-15)
        assert _polyline_length(p.points) == pytest.approx(p.length, rel=1e-9)
        rel.append(p.length / d - 1)
    rel = np.array(rel)
    # locally shortest = shortest for most pairs (measured: 24 of 29, to 5e-15); the others
    # are longer geodesics around the far side (potpourri3d finds the same ones)
    assert np.count_nonzero(np.abs(rel) < 1e-8) >= 0.8 * len(rel)


@pytest.mark.crosscheck
def test_matches_potpourri3d(shared_meshes_dir):
    pp3d = pytest.importorskip("potpourri3d")
    for name in ("spot.obj", "homer.obj"):  # (cow.obj is not manifold)
        V, F = ddg.read_mesh(shared_meshes_dir / name)
        ours, theirs = ddg.EdgeFlipGeodesicSolver(V, F), pp3d.EdgeFlipGeodesicSolver(V, F)
        agree = 0
        pairs = _pairs(len(V), 12, seed=5)
        for a, b in pairs:
            p = ours.path(a, b)
            q = _polyline_length(theirs.find_geodesic_path(a, b))
            agree += abs(p.length - q) <= 1e-9 * q
            # never longer than the Dijkstra path
            assert p.length <= ddg.dijkstra_distance(V, F, a)[b] * (1 + 1e-15)
        # the same locally shortest path nearly always (a wedge order may pick another)
        assert agree >= len(pairs) - 2, (name, agree)


@pytest.mark.crosscheck
def test_waypoints_and_loops_match_potpourri3d():
    pp3d = pytest.importorskip("potpourri3d")
    V, F = torus(major=2.0, minor=0.7, n_major=48, n_minor=24)
    ours, theirs = ddg.EdgeFlipGeodesicSolver(V, F), pp3d.EdgeFlipGeodesicSolver(V, F)
    for way in ([0, 500, 900], [3, 700, 1000]):  # pp3d frees the waypoints
        p = ours.path_through(way, pinned=False)
        q = theirs.find_geodesic_path_poly(way)
        assert p.length == pytest.approx(_polyline_length(q), rel=1e-9)
        # pinned: each piece is a shortest path, at least as long
        assert ours.path_through(way).length >= p.length
    loop = [0, 8, 16]  # around the tube
    p = ours.loop(loop)
    q = theirs.find_geodesic_loop(loop)
    assert p.length == pytest.approx(_polyline_length(q), rel=1e-9)


@pytest.mark.crosscheck
def test_loops_on_a_genus_one_part_match_potpourri3d(shared_meshes_dir):
    pp3d = pytest.importorskip("potpourri3d")
    V, F = ddg.read_mesh(shared_meshes_dir / "rocker-arm.obj")
    ours, theirs = ddg.EdgeFlipGeodesicSolver(V, F), pp3d.EdgeFlipGeodesicSolver(V, F)
    # measured: equal to 1e-15; the first shortens to a loop through one vertex
    for loop in ([0, 3000, 6000], [100, 2000, 4000, 8000], [5, 3005, 6005]):
        p = ours.loop(loop)
        assert p.is_geodesic
        q = _polyline_length(theirs.find_geodesic_loop(loop))
        assert p.length == pytest.approx(q, rel=1e-9)
        assert _polyline_length(p.points) == pytest.approx(p.length, rel=1e-9)
    # a loop that bounds a disc: potpourri3d returns a tiny leftover, ddgkit says so
    with pytest.raises(ParameterError, match="shrinks to a point"):
        ours.loop([7, 2500, 7000])


def test_waypoints_are_kept():
    V, F = grid(9, 9)
    s = ddg.EdgeFlipGeodesicSolver(V, F)
    p = s.path_through([0, 8, 80, 80])  # the repeated waypoint is skipped
    assert p.length == pytest.approx(2.0, rel=1e-12)
    assert 8 in p.vertices.tolist()
    q = ddg.flip_geodesic_path(V, F, 0, 80, via=[8])
    assert q.length == pytest.approx(2.0, rel=1e-12)
    assert s.path_through([0, 80]).length == pytest.approx(np.sqrt(2.0), rel=1e-12)
    # there and back: pinned, twice the diagonal; free, it shrinks to the end vertex
    assert s.path_through([0, 80, 0]).length == pytest.approx(2 * np.sqrt(2.0), rel=1e-12)
    z = s.path_through([0, 80, 0], pinned=False)
    assert z.length == 0.0 and z.vertices.tolist() == [0]


def test_loop_around_a_cylinder_is_a_circle():
    r = 1.3
    V, F = cylinder(radius=r, height=3.0, n_around=40, n_height=12)
    ring = [int(np.argmin(((V - p) ** 2).sum(1))) for p in
            [[r, 0, 0.5], [-0.6, 1.1, 1.5], [-0.6, -1.1, 2.5]]]
    p = ddg.EdgeFlipGeodesicSolver(V, F).loop(ring)
    polygon = 2 * 40 * r * np.sin(np.pi / 40)  # the inscribed 40-gon
    assert p.is_geodesic
    assert p.length == pytest.approx(polygon, rel=1e-9)
    np.testing.assert_array_equal(p.points[0], p.points[-1])
    assert np.ptp(p.points[:, 2]) < 1e-9  # horizontal
    assert _polyline_length(p.points) == pytest.approx(p.length, rel=1e-9)


def test_loop_around_a_torus_tube():
    R, r = 2.0, 0.7
    V, F = torus(major=R, minor=r, n_major=48, n_minor=24)
    # a wobbly loop around the tube shortens to a loop around the tube no longer than a
    # meridian (the inscribed 24-gon); between two rings of vertices the section is a
    # 24-gon squeezed by cos(pi / 48) towards the axis, slightly shorter
    p = ddg.EdgeFlipGeodesicSolver(V, F).loop([0, 9, 40, 17])
    meridian = 2 * 24 * r * np.sin(np.pi / 24)
    assert p.is_geodesic
    assert meridian * np.cos(np.pi / 48) <= p.length <= meridian
    # it stays within one strip between two rings of vertices (measured spread 0.034 rad)
    theta = np.arctan2(p.points[:, 1], p.points[:, 0])
    assert np.ptp(theta) < 2 * np.pi / 48
    assert ddg.EdgeFlipGeodesicSolver(V, F).loop([0, 8, 16]).length == pytest.approx(
        p.length, rel=1e-12)


def test_flip_cap_returns_the_path_so_far():
    V, F = icosphere(1.0, 3)
    full = ddg.EdgeFlipGeodesicSolver(V, F).path(0, 300)
    p = ddg.EdgeFlipGeodesicSolver(V, F, max_flips=3).path(0, 300)
    assert full.is_geodesic and not p.is_geodesic and p.n_flips == 3
    assert full.length < p.length <= ddg.dijkstra_distance(V, F, 0)[300]
    _check_on_surface(V, F, p)
    assert _polyline_length(p.points) == pytest.approx(p.length, rel=1e-9)
    with pytest.raises(ParameterError, match="max_flips"):
        ddg.EdgeFlipGeodesicSolver(V, F, max_flips=0)


def test_source_equals_target_is_a_point():
    V, F = grid(5, 5)
    p = ddg.EdgeFlipGeodesicSolver(V, F).path(7, 7)
    assert p.length == 0.0 and p.points.tolist() == [V[7].tolist()]
    assert p.vertices.tolist() == [7]


@pytest.mark.parametrize("factor", [1e300, 1e-300])
def test_meshes_near_the_float64_limits(factor):
    V, F = _convex(200, seed=4)
    a, b = 3, 150
    ref = ddg.EdgeFlipGeodesicSolver(V, F).path(a, b)
    p = ddg.EdgeFlipGeodesicSolver(V * factor, F).path(a, b)
    assert p.length == pytest.approx(ref.length * factor, rel=1e-12)
    np.testing.assert_allclose(p.points / factor, ref.points, rtol=0, atol=1e-12)
    assert np.isfinite(p.points).all()


def test_errors_name_the_culprit():
    V, F = grid(5, 5)
    s = ddg.EdgeFlipGeodesicSolver(V, F)
    with pytest.raises(ParameterError, match="`source` holds vertex 25, outside"):
        s.path(25, 3)
    with pytest.raises(ParameterError, match="`target` must be one vertex"):
        s.path(0, [1, 2])
    with pytest.raises(ParameterError, match="at least 2 vertices"):
        s.path_through([3])
    # a vertex used by no face
    V2 = np.vstack([V, [[5.0, 5.0, 0.0]]])
    with pytest.raises(ParameterError, match="vertex 25, which no face uses") as e:
        ddg.EdgeFlipGeodesicSolver(V2, F).path(0, 25)
    assert e.value.vertex == 25
    # two pieces
    V3 = np.vstack([V, V + [3.0, 0, 0]])
    F3 = np.vstack([F, F + 25])
    with pytest.raises(ParameterError, match="vertices 0 and 30 lie on different connected"):
        ddg.EdgeFlipGeodesicSolver(V3, F3).path(0, 30)
    # a loop that bounds a disc
    Vs, Fs = icosphere(1.0, 2)
    with pytest.raises(ParameterError, match=r"loop through vertices \[0, 5, 9\] shrinks"):
        ddg.EdgeFlipGeodesicSolver(Vs, Fs).loop([0, 5, 9])
    with pytest.raises(ParameterError, match="at least 2 distinct"):
        s.loop([4, 4])
    with pytest.raises(MeshError):
        ddg.EdgeFlipGeodesicSolver(V, [[0, 1, 99]])
    # a non-manifold vertex (two fans)
    Fn = np.array([[0, 1, 2], [0, 3, 4]])
    Vn = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0.0]])
    with pytest.raises(NonManifoldError):
        ddg.EdgeFlipGeodesicSolver(Vn, Fn)


def test_verify_rows():
    # measured: L2 8.2e-3, 2.0e-3, 5.3e-4 (orders 2.0, 1.9) on icospheres 2-4; flat disk
    # exact to rounding (<= 7e-15)
    s = ddg.convergence_study("geodesic_flipout", surface="sphere", levels=(2, 3, 4))
    assert np.all(s.orders_l2 > 1.8) and np.all(s.orders_linf > 1.8)
    assert s.l2[-1] < 6e-4
    d = ddg.convergence_study("geodesic_flipout", surface="disk", family="jittered",
                              levels=(1, 2, 3))
    assert d.linf.max() < 1e-13


def test_cli_path(tmp_path, capsys):
    V, F = icosphere(1.0, 3)
    ddg.write_mesh(tmp_path / "s.obj", V, F)
    V, F = ddg.read_mesh(tmp_path / "s.obj")
    code = main(["path", str(tmp_path / "s.obj"), "--source", "0", "--target", "200",
                 "--json", "-o", str(tmp_path / "p.csv")])
    out, err = capsys.readouterr()
    assert code == 0, err
    doc = json.loads(out)
    ref = ddg.EdgeFlipGeodesicSolver(V, F).path(0, 200)
    assert doc["length"] == pytest.approx(ref.length, rel=1e-15)
    P = np.loadtxt(tmp_path / "p.csv", delimiter=",")
    np.testing.assert_allclose(P, ref.points, rtol=1e-15, atol=1e-16)
    assert doc["n_points"] == len(P)
    code = main(["path", str(tmp_path / "s.obj"), "--source", "0", "--via", "50",
                 "--target", "200"])
    out, _ = capsys.readouterr()
    assert code == 0 and "path 0 -> 50 -> 200" in out and "length" in out
    code = main(["path", str(tmp_path / "s.obj"), "--source", "0", "--target", "200",
                 "--plot", str(tmp_path / "p.png"), "--quiet"])
    img = ddg.read_png(tmp_path / "p.png")
    assert code == 0 and np.count_nonzero(np.all(img[..., :3] == [217, 26, 26], axis=-1)) > 50
    code = main(["path", str(tmp_path / "s.obj"), "--source", "0", "--target", "9", "--loop"])
    _, err = capsys.readouterr()
    assert code == 1 and "shrinks to a point" in err
    code = main(["path", str(tmp_path / "s.obj"), "--source", "0", "--via", "9999"])
    _, err = capsys.readouterr()
    assert code == 1 and "--via 9999" in err
