"""Tests for ddgkit.geodesics.signed_heat (the signed heat method; issue 28, G2)."""

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import ParameterError

# -- meshes and closed forms ------------------------------------------------------------


def _ring(V, lat0):
    """The UV sphere's vertex ring at latitude ``lat0``, eastwards, closed."""
    lat = np.arcsin(np.clip(V[:, 2] / np.linalg.norm(V, axis=1), -1, 1))
    ring = np.flatnonzero(np.abs(lat - lat0) < 1e-9)
    ring = ring[np.argsort(np.arctan2(V[ring, 1], V[ring, 0]))]
    return np.r_[ring, ring[0]], lat


def _sphere_ring(n_lat, target):
    V, F = ddg.uv_sphere(n_lat=n_lat, n_lon=2 * n_lat)
    lat = np.arcsin(np.clip(V[:, 2], -1, 1))
    levels = np.unique(np.round(lat, 9))
    lat0 = float(levels[np.argmin(np.abs(levels - target))])
    ring, lat = _ring(V, lat0)
    return V, F, ring, lat, lat0


def _line(V, y0=0.5):
    """Grid vertices on y = y0, travelling in +x."""
    row = np.flatnonzero(np.isclose(V[:, 1], y0))
    return row[np.argsort(V[row, 0])]


def _polyline_signed_distance(X, P):
    """Exact planar signed distance to the open polyline ``P`` (positive on its left)."""
    A, B = P[:-1], P[1:]
    AB = B - A
    t = np.clip(((X[:, None] - A[None]) * AB[None]).sum(-1) / (AB**2).sum(-1)[None], 0, 1)
    D = np.linalg.norm(X[:, None] - (A[None] + t[..., None] * AB[None]), axis=-1)
    j = D.argmin(axis=1)
    cross = AB[j, 0] * (X[:, 1] - A[j, 1]) - AB[j, 1] * (X[:, 0] - A[j, 0])
    return np.where(cross >= 0, 1.0, -1.0) * D.min(axis=1)


def _disk_ring(n_rings, r_target=0.5):
    V, F = ddg.disk(n_rings=n_rings)
    r = np.linalg.norm(V[:, :2], axis=1)
    levels = np.unique(np.round(r, 9))
    r0 = float(levels[np.argmin(np.abs(levels - r_target))])
    ring = np.flatnonzero(np.abs(r - r0) < 1e-8)
    ring = ring[np.argsort(np.arctan2(V[ring, 1], V[ring, 0]))]  # counter-clockwise
    P = np.r_[V[ring, :2], V[ring[:1], :2]]
    ex = _polyline_signed_distance(V[:, :2], P)
    return V, F, np.r_[ring, ring[0]], ex


# -- sphere: the equator and a small circle ---------------------------------------------------


def test_equator_gives_the_latitude_positive_on_the_left():
    V, F, ring, lat, _ = _sphere_ring(32, 0.0)
    d = ddg.SignedHeatSolver(V, F).distance([ring])
    # eastwards along the equator the north pole is on the left: d = +latitude
    assert np.abs(d - lat).max() < 2.5e-3  # measured 1.73e-3 (pp3d 1.66e-3)
    assert np.abs(d - lat).mean() < 8e-4  # measured 6.2e-4 (pp3d 5.9e-4)
    assert d[np.argmax(V[:, 2])] > 1.56 and d[np.argmin(V[:, 2])] < -1.56


def test_reversing_the_curve_flips_the_sign_exactly():
    V, F, ring, _, _ = _sphere_ring(16, 0.0)
    s = ddg.SignedHeatSolver(V, F)
    np.testing.assert_allclose(s.distance([ring[::-1]]), -s.distance([ring]), rtol=0,
                               atol=1e-12)


def test_equator_converges_at_second_order():
    errors = []
    for n_lat in (16, 32, 64):
        V, F, ring, lat, _ = _sphere_ring(n_lat, 0.0)
        errors.append(np.abs(ddg.signed_heat_distance(V, F, [ring]) - lat).max())
    orders = np.log2(np.divide(errors[:-1], errors[1:]))
    assert np.all(orders > 1.9), (errors, orders)  # measured 1.97, 1.98


def test_small_circle_converges_at_second_order():
    errors = []
    for n_lat in (16, 32, 64):
        V, F, ring, lat, lat0 = _sphere_ring(n_lat, np.pi / 4)
        d = ddg.signed_heat_distance(V, F, [ring])
        errors.append(np.abs(d - (lat - lat0)).mean())
    orders = np.log2(np.divide(errors[:-1], errors[1:]))
    assert np.all(orders > 1.9), (errors, orders)  # 3.0e-3, 7.8e-4, 2.0e-4 (orders 1.94, 1.97)
    assert errors[-1] < 2.2e-4


@pytest.mark.parametrize("constraint", ["zero_set", "none", "multiple"])
def test_level_set_constraints_agree_on_the_equator(constraint):
    V, F, ring, lat, _ = _sphere_ring(32, 0.0)
    d = ddg.SignedHeatSolver(V, F).distance([ring], level_set_constraint=constraint)
    assert np.abs(d[ring]).max() < 1e-3  # zero on the curve (exactly, or on average)
    assert np.abs(d - lat).max() < 2.5e-3


def test_preserve_source_normals_on_the_equator():
    V, F, ring, lat, _ = _sphere_ring(32, 0.0)
    d = ddg.SignedHeatSolver(V, F).distance([ring], preserve_source_normals=True)
    assert np.abs(d - lat).max() < 2.5e-3


def test_two_curves_each_signed_and_a_point():
    V, F, north, lat, l1 = _sphere_ring(32, np.pi / 4)
    _, _, south, _, l2 = _sphere_ring(32, -np.pi / 4)
    s = ddg.SignedHeatSolver(V, F)
    # the band between the two circles: north run westwards, south eastwards -> inside +
    d = s.distance([north[::-1], south])
    band = (lat > l2 + 0.1) & (lat < l1 - 0.1)
    ex = np.minimum(l1 - lat, lat - l2)
    assert np.abs(d[band] - ex[band]).max() < 5e-3
    assert (d[lat > l1 + 0.05] < 0).all() and (d[lat < l2 - 0.05] < 0).all()


# -- flat meshes: exact closed forms -----------------------------------------------------------


@pytest.mark.parametrize("constraint", ["zero_set", "none", "multiple"])
def test_straight_line_on_a_grid_is_exact(constraint):
    V, F = ddg.grid(21, 21)
    d = ddg.SignedHeatSolver(V, F).distance([_line(V)], level_set_constraint=constraint)
    # boundary vertices keep their true angles: no transport error at the corners
    np.testing.assert_allclose(d, V[:, 1] - 0.5, rtol=0, atol=1e-12)


def test_polyline_on_a_jittered_grid():
    V, F = ddg.grid(21, 21, jitter=0.3, seed=1)
    row = np.arange(21) * 21 + 10  # the jittered row ix = 0..20 at iy = 10
    ex = _polyline_signed_distance(V[:, :2], V[row, :2])
    d = ddg.signed_heat_distance(V, F, [row])
    assert np.abs(d - ex).max() < 0.015  # measured 0.0114 (h = 0.05)
    assert np.abs(d - ex).mean() < 0.005  # measured 0.0035


def test_circle_on_a_disk_converges():
    means = []
    for n_rings in (8, 16, 32):
        V, F, ring, ex = _disk_ring(n_rings)
        d = ddg.signed_heat_distance(V, F, [ring])  # counter-clockwise: inside positive
        assert d[np.argmin(np.linalg.norm(V, axis=1))] > 0.48
        means.append(np.abs(d - ex).mean())
    orders = np.log2(np.divide(means[:-1], means[1:]))
    assert np.all(orders > 1.8), (means, orders)  # 2.7e-3, 6.9e-4, 1.9e-4 (orders 1.95, 1.84)


def test_unsigned_line_spanning_the_grid():
    V, F = ddg.grid(21, 21)
    d = ddg.SignedHeatSolver(V, F).distance([_line(V)], signed=False)
    err = np.abs(d - np.abs(V[:, 1] - 0.5))
    # exact but next to the ends, on the boundary, where they act as point sources
    assert err.max() < 0.035 and err.mean() < 0.006  # measured 0.021, 0.0036


def test_unsigned_open_segment_and_a_point_on_a_grid():
    V, F = ddg.grid(41, 41)
    s = ddg.SignedHeatSolver(V, F)
    seg = _line(V)[10:31]  # from (0.25, 0.5) to (0.75, 0.5)
    P = V[seg, :2]
    ex = np.abs(_polyline_signed_distance(V[:, :2], P))
    d = s.distance([seg], signed=False)
    assert d.min() >= -1e-12
    # the ends are point sources (the heat method's direction); worst at the
    # boundary beyond the ends, where its Neumann condition bends the gradient
    assert np.abs(d - ex).mean() < 0.015  # measured 0.0131 (pp3d 0.014)
    assert np.abs(d - ex).max() < 0.1  # measured 0.087 (pp3d 0.034)
    c = 840  # the centre
    r = np.linalg.norm(V - V[c], axis=1)
    dp = s.distance(points=[c])
    assert dp[c] == 0.0
    far = r > 0.1
    assert np.mean(np.abs(dp - r)[far] / r[far]) < 0.03  # measured 0.0255 (pp3d 0.038)


def test_points_on_a_sphere_converge():
    errors = []
    for sub in (2, 3, 4):
        V, F = ddg.icosphere(subdivisions=sub)
        d = ddg.signed_heat_distance(V, F, points=[0])
        ex = np.arccos(np.clip(V @ V[0], -1, 1))
        errors.append(np.abs(d - ex).mean())
    assert errors[0] > errors[1] > errors[2]


def test_signed_and_unsigned_curves_together():
    V, F = ddg.grid(21, 21)
    s = ddg.SignedHeatSolver(V, F)
    line = _line(V)
    other = _line(V, 0.9)
    d = s.distance([line, other], signed=[True, False])
    below = V[:, 1] < 0.45
    np.testing.assert_allclose(d[below], V[below, 1] - 0.5, atol=1e-6)
    assert np.abs(d[other]).max() < 1e-12


# -- holes, pieces, non-manifold input ----------------------------------------------------------


def test_hole_in_the_way_of_a_straight_field():
    V, F = ddg.grid(21, 21)
    C = V[F].mean(axis=1)
    hole = (np.abs(C[:, 0] - 0.5) < 0.2) & (C[:, 1] > 0.6) & (C[:, 1] < 0.7)
    d = ddg.signed_heat_distance(V, F[~hole], [_line(V)])
    used = np.zeros(len(V), dtype=bool)
    used[F[~hole].ravel()] = True
    assert np.isfinite(d[used]).all()
    below = V[:, 1] <= 0.5
    assert np.abs(d[below] - (V[below, 1] - 0.5)).max() < 0.02
    # the diffused normals pass the hole parallel: behind it the method keeps the
    # straight distance y - 0.5 (the geodesic around the hole is up to 0.1 longer)
    shadow = used & (np.abs(V[:, 0] - 0.5) < 0.1) & (V[:, 1] > 0.8)
    assert np.abs(d[shadow] - (V[shadow, 1] - 0.5)).max() < 0.01


def test_pieces_without_a_curve_are_inf():
    V, F = ddg.grid(11, 11)
    n = len(V)
    V2, F2 = np.r_[V, V + [2.0, 0, 0]], np.r_[F, F + n]
    d = ddg.signed_heat_distance(V2, F2, [_line(V)])
    assert np.isinf(d[n:]).all()
    np.testing.assert_allclose(d[:n], V[:, 1] - 0.5, atol=1e-12)


@pytest.mark.parametrize("constraint", ["zero_set", "none", "multiple"])
def test_unused_vertex_and_second_piece(constraint):
    V, F = ddg.grid(11, 11)
    n = len(V)
    V2 = np.r_[V, V + [2.0, 0, 0], [[5.0, 5.0, 0.0]]]  # a second piece, a lone vertex
    F2 = np.r_[F, F + n]
    d = ddg.signed_heat_distance(V2, F2, [_line(V)], level_set_constraint=constraint)
    np.testing.assert_allclose(d[:n], V[:, 1] - 0.5, atol=1e-12)
    assert np.isinf(d[n:]).all()


def test_bowtie_vertex_is_cut_into_its_fans():
    V, F = ddg.grid(11, 11)
    n = len(V)
    # a second sheet sharing only the corner vertex 120 = (1, 1) with the first
    V2 = np.r_[V, V[1:] + [1.0, 1.0, 0.0]]
    idx = np.r_[120, np.arange(n, 2 * n - 1)]  # vertex 0 of the copy is vertex 120
    F2 = np.r_[F, idx[F]]
    d = ddg.signed_heat_distance(V2, F2, [_line(V)])
    np.testing.assert_allclose(d[:n], V[:, 1] - 0.5, atol=1e-12)
    assert np.isinf(d[n:]).all()  # the other sheet meets this one only at a vertex


def test_inconsistent_orientation_is_cut():
    V, F = ddg.grid(11, 11)
    line = _line(V)
    F1 = F.copy()
    F1[100] = F1[100, ::-1]  # one face reversed: cut off, the rest exact
    np.testing.assert_allclose(ddg.signed_heat_distance(V, F1, [line]), V[:, 1] - 0.5,
                               atol=1e-12)
    right = V[F].mean(axis=1)[:, 0] > 0.5
    F2 = F.copy()
    F2[right] = F2[right][:, ::-1]  # the right half reversed: its left is the other side
    d = ddg.signed_heat_distance(V, F2, [line])
    left = V[:, 0] < 0.45
    np.testing.assert_allclose(d[left], V[left, 1] - 0.5, atol=1e-12)
    assert (d[(V[:, 0] > 0.55) & (V[:, 1] > 0.6)] < 0).all()


def test_non_manifold_edge_is_cut():
    V, F = ddg.grid(11, 11)
    n = len(V)
    # a fin: a third triangle on the edge (0, 11) of the grid
    V2 = np.r_[V, [[0.05, 0.0, 0.3]]]
    F2 = np.r_[F, [[0, 11, n]]]
    d = ddg.signed_heat_distance(V2, F2, [_line(V)])
    np.testing.assert_allclose(d[:n], V[:, 1] - 0.5, atol=1e-12)


# -- solver reuse, mesh objects, scale -------------------------------------------------------


def test_solver_reuses_its_factorisation_and_takes_a_mesh():
    V, F, ring, lat, _ = _sphere_ring(16, 0.0)
    s = ddg.SignedHeatSolver(ddg.Mesh(V, F))
    d1 = s.distance([ring])
    vec = s._vec
    d2 = s.distance([ring[::-1]])
    assert s._vec is vec
    np.testing.assert_allclose(d2, -d1, atol=1e-12)
    np.testing.assert_allclose(d1, ddg.signed_heat_distance(V, F, [ring]), atol=1e-12)
    assert s.t == pytest.approx(0.5 * np.mean(ddg.face_edge_lengths(V, F)) ** 2, rel=1e-12)
    assert "SignedHeatSolver" in repr(s)


@pytest.mark.parametrize("scale", [1e300, 2.0**1020, 1e-300])
def test_meshes_near_the_float64_limits(scale):
    V, F = ddg.grid(11, 11)
    d = ddg.signed_heat_distance(V * scale, F, [_line(V)])
    np.testing.assert_allclose(d / scale, V[:, 1] - 0.5, rtol=0, atol=1e-12)


def test_time_scales_with_the_mesh():
    V, F, ring, _, _ = _sphere_ring(16, 0.0)
    a = ddg.signed_heat_distance(V, F, [ring], t=0.01)
    b = ddg.signed_heat_distance(3.0 * V, F, [ring], t=0.09)
    np.testing.assert_allclose(b, 3.0 * a, rtol=0, atol=1e-11)


# -- errors name the culprit -------------------------------------------------------------------


@pytest.fixture(scope="module")
def grid_solver():
    V, F = ddg.grid(11, 11)
    return ddg.SignedHeatSolver(V, F)


@pytest.mark.parametrize("kwargs, match", [
    ({"curves": []}, r"at least one curve or point"),
    ({"curves": [[]]}, r"curves\[0\]` has 0 vertices"),
    ({"curves": [[0, 1], [3]]}, r"curves\[1\]` has 1 vertices"),
    ({"curves": [[0, 1, 500]]}, r"curves\[0\]` holds vertex 500, outside"),
    ({"curves": [[0, -1]]}, r"vertex -1"),
    ({"curves": [[0, 1, 30]]}, r"segment 1 \(1 -> 30\): vertices 1 and 30 are not joined"),
    ({"curves": [[0, 1, 1, 2]]}, r"segment 1 \(1 -> 1\) repeats vertex 1"),
    ({"curves": [[0.5, 1.0]]}, r"must hold vertex indices"),
    ({"points": [999]}, r"`points` holds vertex 999"),
    ({"curves": [[0, 1]], "signed": [True, False]}, r"`signed` has 2 entries for 1"),
    ({"curves": [[0, 1]], "level_set_constraint": "ZeroSet"}, r"level_set_constraint"),
])
def test_bad_queries_raise_naming_the_culprit(grid_solver, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        grid_solver.distance(**kwargs)


def test_a_curve_across_pieces_names_the_segment():
    V, F = ddg.grid(11, 11)
    n = len(V)
    V2, F2 = np.r_[V, V + [2.0, 0, 0]], np.r_[F, F + n]
    with pytest.raises(ParameterError, match=r"segment 1 \(1 -> 122\) crosses pieces") as e:
        ddg.signed_heat_distance(V2, F2, [[0, 1, n + 1]])
    assert e.value.vertex == 1 and e.value.index == 0


def test_a_vertex_no_face_uses_is_named():
    V, F = ddg.grid(5, 5)
    V2 = np.r_[V, [[3.0, 3.0, 0.0]]]
    with pytest.raises(ParameterError, match=r"vertex 25, which no face uses"):
        ddg.signed_heat_distance(V2, F, [[24, 25]])
    with pytest.raises(ParameterError, match=r"`points` holds vertex 25, which no face"):
        ddg.signed_heat_distance(V2, F, points=[25])


def test_bad_time_is_rejected():
    V, F = ddg.grid(5, 5)
    with pytest.raises(ParameterError, match="`t`"):
        ddg.SignedHeatSolver(V, F, t=-1.0)


# -- potpourri3d -------------------------------------------------------------------------------


@pytest.mark.crosscheck
def test_sphere_matches_potpourri3d():
    pp3d = pytest.importorskip("potpourri3d")
    assert hasattr(pp3d, "MeshSignedHeatSolver")
    V, F, ring, lat, lat0 = _sphere_ring(32, np.pi / 4)
    ours = ddg.signed_heat_distance(V, F, [ring])
    theirs = pp3d.MeshSignedHeatSolver(V, F).compute_distance([[(int(v), []) for v in ring]])
    # same sign convention; errors against the closed form within 5 % of each other
    ex = lat - lat0
    e_ours, e_theirs = np.abs(ours - ex).mean(), np.abs(theirs - ex).mean()
    assert e_ours < 1.1 * e_theirs  # measured 7.82e-4 against 7.42e-4
    assert np.abs(ours - theirs).max() < 2e-3


def _geodesic_ball_loop(V, F, source, frac=0.3):
    d = ddg.dijkstra_distance(V, F, source)
    inside = (d[F] < frac * d[np.isfinite(d)].max()).all(axis=1)
    loop = max(ddg.boundary_loops(F[inside], n_vertices=len(V)), key=len)
    in_v = np.zeros(len(V), dtype=bool)
    in_v[F[inside].ravel()] = True
    return np.r_[loop, loop[0]], in_v


@pytest.mark.crosscheck
@pytest.mark.shared_meshes
@pytest.mark.parametrize("name", ["spot.obj", "cheburashka.obj", "homer.obj"])
def test_shared_meshes_against_potpourri3d_and_exact(shared_meshes_dir, name):
    pp3d = pytest.importorskip("potpourri3d")
    geo = pytest.importorskip("pygeodesic.geodesic")
    V, F = ddg.read_mesh(shared_meshes_dir / name)
    h = float(np.mean(ddg.face_edge_lengths(V, F)))
    src = len(V) // 3
    loop, inside = _geodesic_ball_loop(V, F, src)  # the ball is on the loop's left
    exact, _ = geo.PyGeodesicAlgorithmExact(V, F).geodesicDistances(
        loop[:-1].astype(np.int32), None)
    signed_exact = np.where(inside, exact, -exact)
    ours = ddg.signed_heat_distance(V, F, [loop])
    theirs = pp3d.MeshSignedHeatSolver(V, F).compute_distance([[(int(v), []) for v in loop]])
    far = exact > 3 * h
    assert np.mean(np.sign(ours[far]) == np.sign(signed_exact[far])) > 0.98
    rel = lambda d: np.mean(np.abs(d - signed_exact)[far] / exact[far])  # noqa: E731
    # measured (ours, pp3d): spot 0.031, 0.038; cheburashka 0.046, 0.027; homer 0.264, 0.204
    assert rel(ours) < 2.0 * rel(theirs)


# -- command line ------------------------------------------------------------------------------


def test_cli_signed_method(tmp_path, capsys):
    import json

    from ddgkit.cli import main

    V, F = ddg.grid(11, 11)
    path = tmp_path / "g.obj"
    ddg.write_mesh(path, V, F)
    line = ",".join(str(int(v)) for v in _line(V))
    out = tmp_path / "d.npy"
    assert main(["geodesic", str(path), "--method", "signed", "--curve", line, "-o",
                 str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(np.load(out), V[:, 1] - 0.5, atol=1e-12)
    assert doc["method"] == "signed" and doc["curves"] == [[int(v) for v in _line(V)]]
    assert doc["min_distance"] == pytest.approx(-0.5) and doc["max_distance"] == pytest.approx(0.5)
    assert main(["geodesic", str(path), "--method", "signed"]) == 1
    assert "needs a --curve" in capsys.readouterr().err
    assert main(["geodesic", str(path), "--method", "signed", "--curve", "0,30"]) == 1
    assert "segment 0 (0 -> 30)" in capsys.readouterr().err
    assert main(["geodesic", str(path), "--curve", "0,1"]) == 1
    assert "--method signed only" in capsys.readouterr().err
    assert main(["geodesic", str(path), "--method", "signed", "--curve", "0,500"]) == 1
    assert "--curve 500" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["geodesic", str(path), "--method", "signed", "--curve", "0,x"])
