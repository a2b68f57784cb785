"""The signed heat method with curves and points given as barycentric surface points."""

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import ParameterError

# -- curves through faces: level sets of a linear function, cut from the mesh ------------------


def _level_curve(V, F, s, key, closed):
    """The zero set of the vertex function ``s`` as edge points ``(face, (b0, b1, b2))``.

    One point on every edge where ``s`` changes sign, ordered by ``key`` (a function
    of the point's position); the first point repeats at the end if ``closed``.
    """
    assert np.abs(s).min() > 1e-9  # (a vertex on the curve would repeat a point)
    E = np.r_[F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]
    face = np.tile(np.arange(len(F)), 3)
    E, first = np.unique(np.sort(E, axis=1), axis=0, return_index=True)
    face = face[first]
    cross = (s[E[:, 0]] > 0) != (s[E[:, 1]] > 0)
    E, face = E[cross], face[cross]
    t = s[E[:, 0]] / (s[E[:, 0]] - s[E[:, 1]])
    X = (1 - t)[:, None] * V[E[:, 0]] + t[:, None] * V[E[:, 1]]
    out = []
    for j in np.argsort(key(X)):
        b = np.zeros(3)
        b[F[face[j]] == E[j, 0]] = 1 - t[j]
        b[F[face[j]] == E[j, 1]] = t[j]
        out.append((int(face[j]), b.tolist()))
    return out + out[:1] if closed else out


def _circle(V, F, axis, c):
    """The curve ``axis . x = c`` on a sphere mesh, counter-clockwise about ``axis``."""
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    u = np.cross(axis, [1.0, 0, 0] if abs(axis[0]) < 0.9 else [0, 1.0, 0])
    u /= np.linalg.norm(u)
    w = np.cross(axis, u)
    curve = _level_curve(V, F, V @ axis - c, lambda X: np.arctan2(X @ w, X @ u), True)
    exact = np.arcsin(np.clip(V @ axis / np.linalg.norm(V, axis=1), -1, 1)) - np.arcsin(c)
    return curve, exact


def _ring(V, target):
    """The UV sphere's vertex ring nearest latitude ``target``, eastwards, closed."""
    lat = np.arcsin(np.clip(V[:, 2] / np.linalg.norm(V, axis=1), -1, 1))
    levels = np.unique(np.round(lat, 9))
    lat0 = levels[np.argmin(np.abs(levels - target))]
    ring = np.flatnonzero(np.abs(lat - lat0) < 1e-9)
    ring = ring[np.argsort(np.arctan2(V[ring, 1], V[ring, 0]))]
    return np.r_[ring, ring[0]], lat - lat0


def _to_edge_points(F, curve):
    """``curve`` with each point on a side as potpourri3d's ``(edge, [t])``.

    potpourri3d wants both ends of a segment in one face; an edge point (in
    geometry-central's numbering: edges in order of first appearance over the
    faces' sides, ``t`` from the first side's tail) lies in both its faces.
    """
    number, tail = {}, []
    for f in F:
        for k in range(3):
            a, b = int(f[k]), int(f[(k + 1) % 3])
            if (min(a, b), max(a, b)) not in number:
                number[min(a, b), max(a, b)] = len(tail)
                tail.append(a)
    out = []
    for f, b in curve:
        nz = np.flatnonzero(np.asarray(b) > 0)
        a, c = int(F[f][nz[0]]), int(F[f][nz[1]])
        e = number[min(a, c), max(a, c)]
        out.append((e, [float(b[nz[1]] if tail[e] == a else b[nz[0]])]))
    return out


# -- signed distance -----------------------------------------------------------------------------


@pytest.mark.parametrize("constraint", ["zero_set", "none"])
def test_straight_line_through_faces_of_a_grid_is_exact(constraint):
    V, F = ddg.grid(11, 11)
    curve = _level_curve(V, F, V[:, 1] - 0.534 - 0.1 * V[:, 0], lambda X: X[:, 0], False)
    assert all(max(b) < 1 for _, b in curve)  # every point inside a side
    d = ddg.SignedHeatSolver(V, F).distance([curve], level_set_constraint=constraint)
    exact = (V[:, 1] - 0.534 - 0.1 * V[:, 0]) / np.hypot(1.0, 0.1)
    np.testing.assert_allclose(d, exact, rtol=0, atol=1e-9)


def test_circle_at_height_through_faces_matches_the_vertex_ring():
    errs = []
    for n_lat in (16, 32, 64):
        V, F = ddg.uv_sphere(n_lat=n_lat, n_lon=2 * n_lat)
        S = ddg.SignedHeatSolver(V, F)
        curve, exact = _circle(V, F, [0, 0, 1], 0.3)
        assert sum(max(b) < 1 for _, b in curve) == len(curve)
        err = np.abs(S.distance([curve]) - exact)
        ring, ring_exact = _ring(V, np.arcsin(0.3))
        ring_err = np.abs(S.distance([ring]) - ring_exact)
        # comparable to the vertex chain on the same mesh (measured: max 0.0080 / 0.0075,
        # 0.0018 / 0.0019, 0.00049 / 0.00047)
        assert err.max() < 1.2 * ring_err.max() and err.mean() < 1.2 * ring_err.mean()
        errs.append(err.max())
    # second order under refinement (measured ratios 4.4, 3.7)
    assert errs[0] / errs[1] > 3.3 and errs[1] / errs[2] > 3.3


def test_tilted_great_circle_on_an_icosphere_converges():
    means, maxes = [], []
    for sub in (3, 4, 5):
        V, F = ddg.icosphere(subdivisions=sub)
        curve, exact = _circle(V, F, [0.3, 0.2, 1.0], 0.0)
        err = np.abs(ddg.SignedHeatSolver(V, F).distance([curve]) - exact)
        means.append(err.mean())
        maxes.append(err.max())
    # measured: mean 5.0e-4, 2.6e-4, 2.5e-4 (pp3d 4.6e-4, 3.5e-4, 3.4e-4); max 0.0070,
    # 0.0101, 0.0039 (pp3d 0.0070, 0.0107, 0.0033): the worst vertex is at the curve's
    # poles, where the field converges
    assert means[2] < 3e-4 and means[1] < 0.6 * means[0]
    assert maxes[2] < 0.005


def test_reversing_a_surface_curve_flips_the_sign_exactly():
    V, F = ddg.icosphere(subdivisions=3)
    curve, _ = _circle(V, F, [0.3, 0.2, 1.0], 0.2)
    S = ddg.SignedHeatSolver(V, F)
    np.testing.assert_allclose(S.distance([curve[::-1]]), -S.distance([curve]),
                               rtol=0, atol=1e-9)


def test_surface_points_at_vertices_give_the_vertex_chain_exactly():
    V, F = ddg.uv_sphere(n_lat=16, n_lon=32)
    ring, _ = _ring(V, 0.4)
    S = ddg.SignedHeatSolver(V, F)
    # each vertex as (v, []) and as (face, (1, 0, 0)) in a face of it (alternating)
    first_face = np.full(len(V), -1)
    first_face[F[::-1].ravel()] = np.repeat(np.arange(len(F))[::-1], 3)
    as_pairs = []
    for j, v in enumerate(ring):
        if j % 2:
            as_pairs.append((int(v), []))
        else:
            f = int(first_face[v])
            as_pairs.append((f, (F[f] == v).astype(float).tolist()))
    for signed in (True, False):
        for constraint in ("zero_set", "none"):
            a = S.distance([ring], signed=signed, level_set_constraint=constraint, points=[3])
            b = S.distance([as_pairs], signed=signed, level_set_constraint=constraint,
                           points=[(3, [])])
            np.testing.assert_array_equal(a, b)


def test_a_curve_along_edges_through_their_midpoints_is_the_vertex_chain():
    # the midpoint of every second edge inserted: the surface-point path puts the same
    # normals on the same vertices (a half edge's shares are 3/4 and 1/4 of its length)
    V, F = ddg.uv_sphere(n_lat=16, n_lon=32)
    ring, _ = _ring(V, 0.4)
    side = {(int(F[f, k]), int(F[f, (k + 1) % 3])): (f, k) for f in range(len(F)) for k in range(3)}
    curve = []
    for j, (a, b) in enumerate(zip(ring[:-1], ring[1:], strict=True)):
        curve.append(int(a))
        if j % 2 == 0:
            f, k = side[int(a), int(b)]
            w = np.zeros(3)
            w[[k, (k + 1) % 3]] = 0.5
            curve.append((f, w.tolist()))
    curve.append(int(ring[-1]))
    S = ddg.SignedHeatSolver(V, F)
    for constraint in ("zero_set", "none"):
        np.testing.assert_allclose(S.distance([curve], level_set_constraint=constraint),
                                   S.distance([ring], level_set_constraint=constraint),
                                   rtol=0, atol=1e-12)
    # unsigned: other sources (the faces either side), close (measured 2.8e-4)
    unsigned = S.distance([curve], signed=False) - S.distance([ring], signed=False)
    assert np.abs(unsigned).max() < 1e-3


def test_a_mix_of_vertices_and_face_points():
    # the line y = 0.5 on a grid: its vertices, with every other vertex replaced by the
    # point of the side it lies on, and a point inside a face between two of them
    V, F = ddg.grid(11, 11)
    row = np.flatnonzero(np.isclose(V[:, 1], 0.5))
    row = row[np.argsort(V[row, 0])]
    S = ddg.SignedHeatSolver(V, F)
    f = int(np.flatnonzero((F == row[1]).any(axis=1) & (F == row[2]).any(axis=1))[0])
    b = np.zeros(3)
    b[F[f] == row[1]] = 0.5
    b[F[f] == row[2]] = 0.5
    curve = [int(row[0]), int(row[1]), (f, b.tolist())] + [int(v) for v in row[2:]]
    d = S.distance([curve])
    np.testing.assert_allclose(d, V[:, 1] - 0.5, rtol=0, atol=1e-9)


def test_two_circles_through_faces_bound_a_band():
    V, F = ddg.icosphere(subdivisions=4)
    north, en = _circle(V, F, [0, 0, 1], 0.52)
    south, es = _circle(V, F, [0, 0, 1], -0.43)
    d = ddg.SignedHeatSolver(V, F).distance([north[::-1], south])  # inside the band +
    lat = np.arcsin(np.clip(V[:, 2], -1, 1))
    band = (lat > np.arcsin(-0.43) + 0.1) & (lat < np.arcsin(0.52) - 0.1)
    # measured 0.0198, at the line where the two fields meet (0.0092 at subdivisions=5;
    # potpourri3d fails to factorise with these two curves)
    assert np.abs(d[band] - np.minimum(-en, es)[band]).max() < 0.025
    assert (d[en > 0.05] < 0).all() and (d[es < -0.05] < 0).all()


def test_open_signed_curve_through_faces_is_exact_beside_it():
    V, F = ddg.grid(11, 11)
    s = V[:, 1] - 0.534 - 0.1 * V[:, 0]
    curve = _level_curve(V, F, s, lambda X: X[:, 0], False)
    part = [(f, b) for f, b in curve if 0.25 < np.dot(b, V[F[f], 0]) < 0.75]
    d = ddg.SignedHeatSolver(V, F).distance([part])
    near = (V[:, 0] > 0.3) & (V[:, 0] < 0.7) & (np.abs(s) < 0.15)
    np.testing.assert_allclose(d[near], s[near] / np.hypot(1.0, 0.1), rtol=0, atol=1e-9)


def test_signed_and_unsigned_curves_through_faces_together():
    V, F = ddg.grid(21, 21)
    s1 = V[:, 1] - 0.512 - 0.1 * V[:, 0]
    s2 = V[:, 1] - 0.871 - 0.03 * V[:, 0]
    line = _level_curve(V, F, s1, lambda X: X[:, 0], False)
    other = _level_curve(V, F, s2, lambda X: X[:, 0], False)
    d = ddg.SignedHeatSolver(V, F).distance([line, other], signed=[True, False])
    below = V[:, 1] < 0.45
    # not exact (as with vertex chains) but 6.4e-4 off (1.3 % of an edge): phi = 0 only at
    # the curve's points leaves the pieces of phi either side of it coupled
    np.testing.assert_allclose(d[below], s1[below] / np.hypot(1.0, 0.1), rtol=0, atol=1.5e-3)
    alone = ddg.SignedHeatSolver(V, F).distance([line])
    np.testing.assert_allclose(alone[below], s1[below] / np.hypot(1.0, 0.1), rtol=0, atol=1e-9)
    # the corners of the unsigned curve's faces: pinned to their distance to it (to the
    # segments in their faces: beside the curve's two ends, 2e-5 more than to the line)
    corners = np.unique(F[[f for f, _ in other]])
    np.testing.assert_allclose(d[corners], np.abs(s2[corners]) / np.hypot(1.0, 0.03),
                               rtol=0, atol=3e-5)


def test_surface_curve_on_a_mesh_cut_at_a_bowtie_vertex():
    V, F = ddg.grid(11, 11)
    n, m = len(V), len(F)
    V2 = np.r_[V, V[1:] + [1.0, 1.0, 0.0]]  # a second sheet meeting the first at vertex 120
    F2 = np.r_[F, np.r_[120, np.arange(n, 2 * n - 1)][F]]
    s = V[:, 1] - 0.534 - 0.1 * V[:, 0]
    curve = _level_curve(V, F, s, lambda X: X[:, 0], False)
    d = ddg.signed_heat_distance(V2, F2, [[(f + m, b) for f, b in curve]])  # on sheet 2
    np.testing.assert_allclose(d[n:], s[1:] / np.hypot(1.0, 0.1), rtol=0, atol=1e-9)
    assert np.isinf(d[:120]).all()
    assert d[120] == pytest.approx(s[0] / np.hypot(1.0, 0.1), abs=1e-9)


# -- unsigned distance -----------------------------------------------------------------------------


def test_unsigned_circle_through_faces_matches_the_vertex_ring():
    errs = []
    for n_lat in (16, 32, 64):
        V, F = ddg.uv_sphere(n_lat=n_lat, n_lon=2 * n_lat)
        S = ddg.SignedHeatSolver(V, F)
        curve, exact = _circle(V, F, [0, 0, 1], 0.3)
        err = np.abs(S.distance([curve], signed=False) - np.abs(exact))
        ring, ring_exact = _ring(V, np.arcsin(0.3))
        ring_err = np.abs(S.distance([ring], signed=False) - np.abs(ring_exact))
        # measured max (surface, ring): 0.0080 / 0.0082, 0.0023 / 0.0020, 0.00058 / 0.00053
        assert err.max() < 1.25 * ring_err.max() and err.mean() < 1.25 * ring_err.mean()
        errs.append(err.max())
        # "none": the Poisson problem on the whole mesh (crossed faces taking the mean
        # gradient of the distance to the segment's line), then shifted; an offset of
        # about 0.002 is left (measured max 0.015, 0.0025, 0.0022)
        none = S.distance([curve], signed=False, level_set_constraint="none")
        assert np.abs(none - np.abs(exact)).max() < (0.02 if n_lat == 16 else 0.003)
    assert errs[0] / errs[1] > 3.0 and errs[1] / errs[2] > 3.0


def test_unsigned_tilted_circle_on_an_icosphere():
    means = []
    for sub in (3, 4, 5):
        V, F = ddg.icosphere(subdivisions=sub)
        curve, exact = _circle(V, F, [0.3, 0.2, 1.0], 0.0)
        d = ddg.SignedHeatSolver(V, F).distance([curve], signed=False)
        means.append(np.abs(d - np.abs(exact)).mean())
    assert means[2] < 8e-4 and means[2] < 0.5 * means[0]  # measured 1.4e-3, 1.2e-3, 5.3e-4


def test_open_unsigned_curve_through_faces_on_a_grid():
    V, F = ddg.grid(21, 21)
    s = V[:, 1] - 0.432 - 0.2 * V[:, 0]
    curve = _level_curve(V, F, s, lambda X: X[:, 0], False)
    inside = [(f, b) for f, b in curve if 0.25 < np.dot(b, V[F[f], 0]) < 0.75]
    d = ddg.SignedHeatSolver(V, F).distance([inside], signed=False)
    P = np.array([np.asarray(b) @ V[F[f], :2] for f, b in inside])
    A, B = P[:-1], P[1:]
    AB = B - A
    X = V[:, :2]
    t = np.clip(((X[:, None] - A[None]) * AB[None]).sum(-1) / (AB ** 2).sum(-1)[None], 0, 1)
    exact = np.linalg.norm(X[:, None] - (A[None] + t[..., None] * AB[None]), axis=-1).min(1)
    err = np.abs(d - exact)
    # measured mean 0.0087, max 0.036 (the vertex chain y = 0.5, 0.25 <= x <= 0.75 on
    # the same grid: 0.0127, 0.085)
    assert err.mean() < 0.011 and err.max() < 0.05


def test_unsigned_distance_to_a_point_inside_a_face():
    errs = []
    for sub in (3, 4, 5):
        V, F = ddg.icosphere(subdivisions=sub)
        f, b = 7, np.array([0.2, 0.3, 0.5])
        x = b @ V[F[f]]
        exact = np.arccos(np.clip(V @ (x / np.linalg.norm(x)), -1, 1))
        d = ddg.SignedHeatSolver(V, F).distance(points=[(f, b.tolist())])
        errs.append(np.abs(d - exact).mean())
        # the corners of its face: their distance within the face, exactly
        np.testing.assert_allclose(d[F[f]], np.linalg.norm(V[F[f]] - x, axis=1), atol=1e-12)
    # measured 0.0055, 0.0037, 0.0051 (a vertex point: 0.022, 0.014, 0.011)
    assert max(errs) < 0.007


def test_a_point_at_a_vertex_given_in_a_face_is_the_vertex():
    V, F = ddg.icosphere(subdivisions=2)
    S = ddg.SignedHeatSolver(V, F)
    v = int(F[5, 1])
    np.testing.assert_array_equal(S.distance(points=[(5, [0.0, 1.0, 0.0])]),
                                  S.distance(points=[v]))


# -- the backwards side of a boundary edge ---------------------------------------------------------


def test_a_curve_against_a_boundary_edge_has_the_sign_of_its_direction():
    # the bottom row of a grid, run westwards: each segment is a boundary edge whose only
    # face runs it eastwards (before the fix the normals pointed the wrong way: d = +y)
    V, F = ddg.grid(11, 11)
    row = np.flatnonzero(np.isclose(V[:, 1], 0.0))
    row = row[np.argsort(V[row, 0])]
    S = ddg.SignedHeatSolver(V, F)
    np.testing.assert_allclose(S.distance([row]), V[:, 1], rtol=0, atol=1e-12)
    np.testing.assert_allclose(S.distance([row[::-1]]), -V[:, 1], rtol=0, atol=1e-12)


# -- potpourri3d -----------------------------------------------------------------------------------


@pytest.mark.parametrize("mesh", ["uv32", "ico4"])
def test_surface_curve_matches_potpourri3d(mesh):
    pp3d = pytest.importorskip("potpourri3d")
    V, F = (ddg.uv_sphere(n_lat=32, n_lon=64) if mesh == "uv32"
            else ddg.icosphere(subdivisions=4))
    curve, exact = _circle(V, F, [0, 0, 1], 0.3)
    ours = ddg.SignedHeatSolver(V, F).distance([curve])
    theirs = pp3d.MeshSignedHeatSolver(V, F).compute_distance([_to_edge_points(F, curve)])
    # measured |ours - pp3d| max: uv32 9.5e-5, ico4 1.6e-3; errors: uv32 0.0018 (pp3d
    # 0.0017), ico4 0.0092 (pp3d 0.0090)
    assert np.abs(ours - theirs).max() < 3e-3
    assert np.abs(ours - exact).max() < 1.2 * np.abs(theirs - exact).max()


# -- bad input -------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def grid_solver():
    V, F = ddg.grid(11, 11)  # face 0 is (0, 11, 12), face 1 (1, 12, 13)
    return ddg.SignedHeatSolver(V, F)


_P = (0, [0.3, 0.3, 0.4])


@pytest.mark.parametrize("kwargs, match", [
    ({"curves": [[_P, (999, [0.3, 0.3, 0.4])]]},
     r"`curves\[0\]` point 1 is in face 999, outside \[0, 200\)"),
    ({"curves": [[_P, _P], [_P, (-1, [0.3, 0.3, 0.4])]]},
     r"`curves\[1\]` point 1 is in face -1"),
    ({"curves": [[_P, (1, [-0.3, 0.9, 0.4])]]},
     r"`curves\[0\]` point 1: barycentric coordinates \[-0.3, 0.9, 0.4\] in face 1 must be >= 0"),
    ({"curves": [[_P, (1, [0.3, 0.3, 0.3])]]}, r"`curves\[0\]` point 1: .* sum to 1"),
    ({"curves": [[_P, (1, [np.nan, 0.3, 0.3])]]}, r"`curves\[0\]` point 1: .* not finite"),
    ({"curves": [[_P, (1, [0.1, 0.3, 0.3, 0.3])]]}, r"point 1: 4 barycentric coordinates"),
    ({"curves": [[_P, (1, [0.5])]]}, r"point 1: edge points \(edge, t\) are not taken"),
    ({"curves": [[_P, (1.5, [0.3, 0.3, 0.4])]]}, r"point 1: the element index 1.5"),
    ({"curves": [[_P, "a"]]}, r"`curves\[0\]` point 1 must be a vertex index or a pair"),
    ({"curves": [[_P, (500, [])]]}, r"`curves\[0\]` point 1 is vertex 500"),
    ({"curves": [[_P, (150, [0.3, 0.3, 0.4])]]},
     r"`curves\[0\]` segment 0 \(point 0 -> point 1\): the points share no face"),
    ({"curves": [[_P, (0, [0.2, 0.4, 0.4]), (1, [0.3, 0.3, 0.4])]]},
     r"`curves\[0\]` segment 1 \(point 1 -> point 2\): the points share no face"),
    ({"curves": [[_P, _P]]}, r"`curves\[0\]` segment 0 \(point 0 -> point 1\) has zero length"),
    ({"curves": [[_P]]}, r"`curves\[0\]` has 1 points"),
    ({"curves": [[_P, (0, [0.2, 0.4, 0.4])]], "level_set_constraint": "multiple"},
     r"`curves\[0\]` passes through faces; level_set_constraint='multiple'"),
    ({"points": [(999, [0.3, 0.3, 0.4])]}, r"`points` point 0 is in face 999"),
    ({"points": [3, (0, [0.5, 0.6, 0.4])]}, r"`points` point 1: barycentric coordinates"),
])
def test_bad_surface_points_raise_naming_the_curve_and_point(grid_solver, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        grid_solver.distance(**kwargs)


def test_one_point_given_in_both_faces_of_its_side_is_a_zero_length_segment(grid_solver):
    V, F = ddg.grid(11, 11)
    a, b = int(F[0, 1]), int(F[0, 2])
    both = (F == a).any(axis=1) & (F == b).any(axis=1)
    g = int(np.flatnonzero(both & (np.arange(len(F)) != 0))[0])
    wg = np.where(F[g] == a, 0.25, 0.0) + np.where(F[g] == b, 0.75, 0.0)
    curve = [_P, (0, [0.0, 0.25, 0.75]), (g, wg.tolist())]
    with pytest.raises(ParameterError, match=r"segment 1 \(point 1 -> point 2\) has zero length"):
        grid_solver.distance([curve])


def test_the_error_carries_the_curve_and_face(grid_solver):
    with pytest.raises(ParameterError) as info:
        grid_solver.distance([[_P, _P], [_P, (999, [0.3, 0.3, 0.4])]])
    assert info.value.parameter == "curves"


@pytest.mark.parametrize("constraint", ["zero_set", "none"])
def test_unsigned_vertex_loop_around_one_vertex_is_positive_inside(constraint):
    # regression: the diffused field pointed outwards in the loop's faces, which gave
    # -0.112 at the enclosed vertex; now those faces take the direction away from the
    # curve, and the vertex gets its distance to the ring (the altitude of its faces)
    V, F = ddg.icosphere(1.0, 3)
    fs = F[(F == 0).any(axis=1)]
    nxt = {}
    for f in fs:
        k = int(np.flatnonzero(f == 0)[0])
        nxt[int(f[(k + 1) % 3])] = int(f[(k + 2) % 3])
    ring = [next(iter(nxt))]
    while len(ring) < len(nxt):
        ring.append(nxt[ring[-1]])
    d = ddg.SignedHeatSolver(V, F).distance([[*ring, ring[0]]], signed=False,
                                            level_set_constraint=constraint)
    assert d.min() > -1e-12
    # the in-face altitudes from vertex 0 to its ring's sides
    a, b = V[ring], V[np.roll(ring, -1)]
    e = (b - a) / np.linalg.norm(b - a, axis=1)[:, None]
    w = V[0] - a
    alt = np.linalg.norm(w - np.einsum("ij,ij->i", w, e)[:, None] * e, axis=1)
    # every altitude is 0.1120145; the faces' Y is exact there, so d[0] equals it to rounding
    assert abs(d[0] - alt.mean()) < 1e-9 * alt.mean()
