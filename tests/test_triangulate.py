"""Polygon triangulation that keeps the topology of the polygon mesh (issue 25 item 1).

The fixtures are built so that fanning every polygon from its first corner
(what libigl's and trimesh's readers do) duplicates edges: a "beach ball" of
quad lunes between two poles, whose lunes listed from a pole all get the pole
to pole diagonal, and a pentagon pillow whose pentagon's fan diagonal is an
edge of the triangle on the other side. Read with ``triangulate=True`` they
must keep their Euler characteristic, stay manifold and satisfy Gauss-Bonnet.
"""

from __future__ import annotations

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import MeshError
from ddgkit.io import read_mesh, triangulate_polygons


def fan_by_hand(polygons):
    return np.array([[f[0], f[j], f[j + 1]] for f in polygons for j in range(1, len(f) - 1)])


def beach_ball(n=6, from_pole=3, closed=True):
    """Quads (pole, b_i, pole', b_{i+1}) round the equator; the first ``from_pole`` start at
    the north pole 0, the others at the equator vertex. Open: the last lune left out."""
    t = 2 * np.pi * np.arange(n) / n
    V = np.vstack([[0, 0, 1], [0, 0, -1], np.column_stack([np.cos(t), np.sin(t), 0 * t])])
    Q = []
    for i in range(n if closed else n - 1):
        q = [0, 2 + i, 1, 2 + (i + 1) % n]
        Q.append(q if i < from_pole else q[1:] + q[:1])
    return V, Q


def pentagon_pillow():
    """A flat closed mesh: a regular pentagon on one side, a triangle and a quad on the other,
    the triangle's edge (0, 2) being the pentagon's fan diagonal, and the pentagon's other
    fan diagonal (0, 3) being the quad's."""
    t = np.pi / 2 + 2 * np.pi * np.arange(5) / 5
    V = np.column_stack([np.cos(t), np.sin(t), np.zeros(5)])
    return V, [[0, 1, 2, 3, 4], [2, 1, 0], [0, 4, 3, 2]]


def polygon_chi(V, P):
    edges = {tuple(sorted((p[i], p[(i + 1) % len(p)]))) for p in P for i in range(len(p))}
    return len({v for p in P for v in p}) - len(edges) + len(P)


def write(path, V, P):
    fmt = path.suffix
    if fmt == ".obj":
        text = "".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in V.tolist())
        text += "".join("f " + " ".join(str(i + 1) for i in p) + "\n" for p in P)
    elif fmt == ".off":
        text = f"OFF\n{len(V)} {len(P)} 0\n"
        text += "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in V.tolist())
        text += "".join(f"{len(p)} " + " ".join(map(str, p)) + "\n" for p in P)
    else:
        text = (f"ply\nformat ascii 1.0\nelement vertex {len(V)}\nproperty double x\n"
                f"property double y\nproperty double z\nelement face {len(P)}\n"
                "property list uchar int vertex_indices\nend_header\n")
        text += "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in V.tolist())
        text += "".join(f"{len(p)} " + " ".join(map(str, p)) + "\n" for p in P)
    path.write_text(text)
    return path


FIXTURES = {
    "closed beach ball": (beach_ball(), 2),
    "open beach ball": (beach_ball(n=5, from_pole=4, closed=False), 1),
    "pentagon pillow": (pentagon_pillow(), 2),
}


@pytest.mark.parametrize("name", list(FIXTURES))
def test_fixtures_break_the_fan(name):
    # the fixtures provoke the failure: a fan changes chi and breaks manifoldness
    (V, P), chi = FIXTURES[name]
    assert polygon_chi(V, P) == chi
    F = fan_by_hand(P)
    n = len(V)
    assert ddg.euler_characteristic(F, n_vertices=n) >= chi + 1
    assert not ddg.is_manifold(F, n_vertices=n)
    assert abs(ddg.gauss_bonnet(V, F).defect_error) > 3.1


@pytest.mark.parametrize("ext", [".obj", ".off", ".ply"])
@pytest.mark.parametrize("name", list(FIXTURES))
def test_reading_with_triangulate_keeps_topology(tmp_path, name, ext):
    (V, P), chi = FIXTURES[name]
    V2, F = read_mesh(write(tmp_path / f"m{ext}", V, P), triangulate=True)
    assert F.shape == (sum(len(p) - 2 for p in P), 3)
    assert ddg.euler_characteristic(F, n_vertices=len(V2)) == chi
    ddg.check_manifold(F, n_vertices=len(V2))  # raises if not
    gb = ddg.gauss_bonnet(V2, F)
    assert gb.euler_characteristic == chi
    assert abs(gb.defect_error) < 1e-12
    # every polygon is cut along new diagonals: each edge of F lies in at most two triangles
    E = np.sort(F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, mult = np.unique(E, axis=0, return_counts=True)
    assert mult.max() == 2 if name != "open beach ball" else mult.max() <= 2


def test_beach_ball_triangles_by_hand():
    # two lunes from the pole: the first keeps the fan (pole-to-pole diagonal 0-1),
    # the second may not repeat it and is cut along 3-4 (fan from its second corner)
    P = [[0, 2, 1, 3], [0, 3, 1, 4]]
    F, src = triangulate_polygons(P, return_index=True)
    np.testing.assert_array_equal(F, [[0, 2, 1], [0, 1, 3], [3, 1, 4], [3, 4, 0]])
    np.testing.assert_array_equal(src, [0, 0, 1, 1])


def test_all_from_the_pole_without_positions():
    # every lune from the pole: only the first keeps diagonal 0-1; the result is the
    # octahedron-like double pyramid (chi 2, every vertex star a disk)
    V, P = beach_ball(n=8, from_pole=8)
    F = triangulate_polygons(P)
    assert ddg.euler_characteristic(F, n_vertices=len(V)) == 2
    assert ddg.is_manifold(F, n_vertices=len(V))
    assert abs(ddg.gauss_bonnet(V, F).defect_error) < 1e-12


def test_convex_hexagon_whose_every_fan_repeats_an_edge():
    # hexagon 0..5 with the three "long" diagonals 0-3, 1-4, 2-5 already edges (as
    # triangles elsewhere): every fan uses one of them, the zigzag 0-2, 2-4, 4-0 does not
    t = 2 * np.pi * np.arange(6) / 6
    V = np.column_stack([np.cos(t), np.sin(t), np.zeros(6)])
    V = np.vstack([V, [[0, 0, 1.0]]])
    P = [list(range(6)), [0, 3, 6], [1, 4, 6], [2, 5, 6]]
    F = triangulate_polygons(P, V=V)
    hexagon = F[:4]
    E = {tuple(sorted(e)) for f in hexagon.tolist() for e in zip(f, f[1:] + f[:1], strict=True)}
    assert not E & {(0, 3), (1, 4), (2, 5)}
    assert ddg.face_areas(V, hexagon).sum() == pytest.approx(3 * np.sqrt(3) / 2, rel=1e-12)
    # without positions the same choice is made combinatorially
    F2 = triangulate_polygons(P)
    E2 = {tuple(sorted(e)) for f in F2[:4].tolist() for e in zip(f, f[1:] + f[:1], strict=True)}
    assert not E2 & {(0, 3), (1, 4), (2, 5)}


def check_triangulation(V, polygon, T, normal):
    """T triangulates the polygon: each side once in its direction, each diagonal twice in
    opposite directions, every triangle positively oriented about ``normal``, area kept."""
    k = len(polygon)
    assert T.shape == (k - 2, 3)
    sides = {(polygon[i], polygon[(i + 1) % k]) for i in range(k)}
    directed = [e for f in T.tolist() for e in zip(f, f[1:] + f[:1], strict=True)]
    assert len(set(directed)) == len(directed)
    for a, b in directed:
        assert (a, b) in sides or (b, a) in directed
    assert sides <= set(directed)
    P = V[T]
    N = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    assert np.all(N @ normal > 0)
    return 0.5 * np.linalg.norm(N, axis=1).sum()


def shoelace(xy):
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


def rotation(rng):
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


NONCONVEX = {
    "L": [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]],
    "comb": [[0, 0], [5, 0], [5, 3], [4, 3], [4, 1], [3, 1], [3, 3], [2, 3], [2, 1], [1, 1],
             [1, 3], [0, 3]],
    "arrow": [[0, 0], [2, 1], [4, 0], [2, 4]],
    "star": [[np.cos(a) * r, np.sin(a) * r] for a, r in
             zip(np.pi / 2 + np.pi * np.arange(10) / 5, [1, 0.4] * 5, strict=True)],
}


@pytest.mark.parametrize("name", list(NONCONVEX))
@pytest.mark.parametrize("reverse", [False, True])
def test_ear_clipping_keeps_orientation_and_area(name, reverse, rng):
    xy = np.array(NONCONVEX[name], dtype=float)
    if reverse:
        xy = xy[::-1].copy()
    area = shoelace(xy)  # negative when reversed
    k = len(xy)
    R = rotation(rng)  # in a tilted plane, shifted
    V = np.column_stack([xy, np.zeros(k)]) @ R.T + [3.0, -1.0, 2.0]
    normal = R[:, 2] * np.sign(area)
    if name != "L" and not reverse:  # the fan from corner 0 has a triangle turned over
        fan = fan_by_hand([list(range(k))])
        fan_normals = np.cross(V[fan[:, 1]] - V[fan[:, 0]], V[fan[:, 2]] - V[fan[:, 0]])
        assert np.any(fan_normals @ normal < 0)
    T = triangulate_polygons([list(range(k))], V=V)
    assert check_triangulation(V, list(range(k)), T, normal) == pytest.approx(abs(area),
                                                                             rel=1e-12)


def test_random_star_shaped_polygons(rng):
    # 200 random polygons star-shaped about the origin (rarely convex), on a bumpy surface
    # (non-planar): each is triangulated with its own orientation and area in projection
    polys, Vs, offset = [], [], 0
    for _ in range(200):
        k = int(rng.integers(4, 13))
        t = 2 * np.pi * (np.arange(k) + rng.uniform(0, 0.9, k)) / k  # gaps below pi
        r = rng.uniform(0.2, 1.0, k)
        xy = np.column_stack([r * np.cos(t), r * np.sin(t)])
        Vs.append(np.column_stack([xy, 1e-3 * rng.normal(size=k)]) + [3 * offset, 0, 0])
        polys.append(list(range(offset, offset + k)))
        offset += k
    V = np.vstack(Vs)
    F, src = triangulate_polygons(polys, V=V, return_index=True)
    for p, poly in enumerate(polys):
        T = F[src == p]
        xy = V[poly, :2]
        area = check_triangulation(V * [1, 1, 0], poly, T, np.array([0.0, 0.0, 1.0]))
        assert area == pytest.approx(shoelace(xy), rel=1e-9)


def test_convex_polygons_keep_the_fan_when_nothing_clashes(rng):
    # the common case is exactly the fan (what the readers produced before)
    P = [[0, 1, 2, 3], [3, 2, 4, 5], [5, 4, 6, 7, 8]]
    V = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [1, 2], [0, 2], [1, 3], [0.5, 3.5],
                  [0, 3]], dtype=float)
    V = np.column_stack([V, np.zeros(len(V))])
    np.testing.assert_array_equal(triangulate_polygons(P, V=V), fan_by_hand(P))
    np.testing.assert_array_equal(triangulate_polygons(P), fan_by_hand(P))


def test_many_beach_balls_at_once():
    # 20,000 disjoint beach balls of 6 lunes (120,000 quads), every lune listed from the
    # pole: the vectorised rounds give each ball one pole-to-pole diagonal (the first lune's)
    # and fan the other lunes from their equator corner; chi = 2 per ball
    V, P = beach_ball(n=6, from_pole=6)
    balls = 20_000
    Q = (np.array(P)[None] + 8 * np.arange(balls)[:, None, None]).reshape(-1, 4)
    VV = (V[None] + 3.0 * np.arange(balls)[:, None, None]).reshape(-1, 3)
    F, src = triangulate_polygons(Q, V=VV, return_index=True)
    assert F.shape == (12 * balls, 3)
    assert ddg.euler_characteristic(F, n_vertices=len(VV)) == 2 * balls
    assert ddg.is_manifold(F, n_vertices=len(VV))
    np.testing.assert_array_equal(F[:4], [[0, 2, 1], [0, 1, 3], [3, 1, 4], [3, 4, 0]])


def test_ear_clipper_sees_the_fans_of_the_last_round():
    # a convex quad takes the fan diagonal 0-1 in the first round, in which every
    # candidate wins; the pentagon (reflex at 0) is ear-clipped after it and must not
    # cut along 0-1 too (the first ear it meets), which would put 0-1 in four triangles.
    # The NumPy rounds this replaced skipped the last round's fans in that case.
    V = np.zeros((7, 3))
    V[[0, 4, 1, 5, 6], :2] = [[2, 1], [4, 0], [4, 3], [2, 4], [0, 0]]
    V[2], V[3] = [4.5, 0.5, 1.0], [1.5, 3.5, 1.0]
    F = triangulate_polygons([[0, 2, 1, 3], [0, 4, 1, 5, 6]], V=V)
    np.testing.assert_array_equal(F, [[0, 2, 1], [0, 1, 3], [4, 1, 5], [0, 4, 5], [6, 0, 5]])
    E = np.sort(F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    assert np.count_nonzero((E == [0, 1]).all(axis=1)) == 2
    assert ddg.face_areas(V, F[2:]).sum() == pytest.approx(9.0, rel=1e-12)  # shoelace


def test_shared_diagonals_in_every_round_and_the_hash_table():
    # 40,000 random quads and pentagons on 300 vertices: most first fans clash, so the
    # later rounds and the ear clipper run on keys without a reserved slot (the hash
    # table grows); the result is still k - 2 triangles per polygon, each of its own
    # corners, and no fan diagonal repeats a side or another polygon's diagonal
    # unless that polygon's every fan did
    rng = np.random.default_rng(5)
    P = [rng.choice(300, int(k), replace=False).tolist() for k in rng.integers(4, 6, 40_000)]
    F, src = triangulate_polygons(P, return_index=True)
    counts = np.array([len(p) for p in P])
    assert F.shape == (int(np.sum(counts - 2)), 3)
    assert np.array_equal(np.bincount(src, minlength=len(P)), counts - 2)
    owner = np.repeat(np.arange(len(P)), counts)
    flat = np.concatenate(P)
    member = {(int(p), int(v)) for p, v in zip(owner, flat, strict=True)}
    assert all((int(s), int(v)) in member for s, f in zip(src, F, strict=True) for v in f)


def test_positions_are_checked():
    with pytest.raises(MeshError, match="V"):
        triangulate_polygons([[0, 1, 2, 3]], V=np.zeros((4, 2, 1)))
    with pytest.raises(MeshError, match=r"polygon 0 refers to vertex 4 \(valid: 0 to 3\)"):
        triangulate_polygons([[0, 1, 2, 4]], V=np.zeros((4, 3)))
    with pytest.raises(MeshError, match="non-finite|finite"):
        triangulate_polygons([[0, 1, 2, 3]], V=[[0, 0, 0], [1, 0, 0], [1, np.nan, 0],
                                                [0, 1, 0]])


def test_degenerate_polygons_still_give_k_minus_2_triangles():
    # repeated corners and collinear corners fall to the ear clipper's last classes
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0.0]])
    for P in ([[0, 1, 2, 3, 4]], [[0, 1, 0, 3]], [[0, 1, 2]], [[0, 1, 2, 1, 0]]):
        F = triangulate_polygons(P, V=V)
        assert F.shape == (len(P[0]) - 2, 3)
        assert set(F.ravel()) <= set(P[0])


def convex_oracle(V, polygons):
    """The NumPy formulation of the kernel's convexity test, polygon by polygon."""
    out = []
    for p in polygons:
        if len(set(p)) < len(p):
            out.append(False)
            continue
        P = V[p]
        N = np.cross(P, np.roll(P, -1, axis=0)).sum(axis=0)
        a = P - np.roll(P, 1, axis=0)
        b = np.roll(P, -1, axis=0) - P
        s = np.cross(a, b) @ N / np.linalg.norm(N)
        tol = 1e-12 * np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
        turn = np.arctan2(s, np.einsum("ij,ij->i", a, b)).sum()
        out.append(bool(np.all(s > tol) and turn < 3 * np.pi))
    return np.array(out)


def test_fan_safe_kernel_matches_numpy(rng):
    from ddgkit._kernels.polygons import fan_safe

    polys, Vs, offset = [], [], 0
    for _ in range(300):
        k = int(rng.integers(3, 9))
        t = 2 * np.pi * (np.arange(k) + rng.uniform(0, 0.9, k)) / k
        r = rng.uniform(0.3, 1.0, k) if rng.random() < 0.5 else np.ones(k)
        xy = np.column_stack([r * np.cos(t), r * np.sin(t)])
        Vs.append(np.column_stack([xy, 0.01 * rng.normal(size=k)]) @ rotation(rng).T)
        polys.append(list(range(offset, offset + k)))
        offset += k
    # a pentagram (all corners turn left, winds twice) and a repeated corner
    t = np.pi / 2 + 4 * np.pi * np.arange(5) / 5
    Vs.append(np.column_stack([np.cos(t), np.sin(t), np.zeros(5)]))
    polys += [list(range(offset, offset + 5)), [0, 1, 0, 2]]
    V = np.vstack(Vs)
    counts = np.array([len(p) for p in polys])
    flat = np.concatenate(polys)
    got = fan_safe(flat, counts, V, True)
    want = convex_oracle(V, polys) & (counts > 3)  # a triangle needs no fan
    np.testing.assert_array_equal(got, want)
    assert 50 < want.sum() < 250 and not want[-2] and not want[-1]


def test_positions_bound_the_indices_too():
    with pytest.raises(MeshError, match=r"polygon 0 refers to vertex 3 \(valid: 0 to 2\)"):
        triangulate_polygons([[0, 1, 2, 3]], n_vertices=10, V=np.eye(3))


def test_a_comb_of_a_thousand_corners():
    # 250 teeth: every tooth's corners are reflex or ears; the clipper stays near O(k^2)
    teeth = 250
    pts = [[0, 0], [2 * teeth, 0]]
    for t in range(teeth, 0, -1):
        pts += [[2 * t, 3], [2 * t - 1, 3]]
        if t > 1:
            pts += [[2 * t - 1, 1], [2 * t - 2, 1]]
    xy = np.array(pts, dtype=float)
    k = len(xy)
    V = np.column_stack([xy, np.zeros(k)])
    T = triangulate_polygons([list(range(k))], V=V)
    area = check_triangulation(V, list(range(k)), T, np.array([0.0, 0.0, 1.0]))
    assert area == pytest.approx(shoelace(xy), rel=1e-12)
    assert k == 4 * teeth and T.shape == (k - 2, 3)


@pytest.mark.parametrize("seed", range(6))
def test_edge_rows_hold_every_side_and_the_first_fans(seed):
    # polygons of 3 to 6 corners, some with a repeated corner: row lo holds, sorted,
    # 8 hi + 0 for each side (lo, hi) and 8 hi + 1 for each diagonal of a first fan
    from ddgkit._kernels.polygons import edge_rows

    rng = np.random.default_rng(seed)
    counts = rng.integers(3, 7, size=40)
    n = 30 if seed % 2 else 9  # few vertices: many shared sides and diagonals
    flat = rng.integers(0, n, size=int(counts.sum()))
    ok = (counts > 3) & (rng.random(40) < 0.7)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    want = [[] for _ in range(n)]
    for p, (s, k) in enumerate(zip(starts, counts, strict=True)):
        f = flat[s:s + k]
        for a, b in zip(f, np.roll(f, -1), strict=True):
            if a != b:
                want[min(a, b)].append(8 * max(a, b))
        if ok[p]:
            for j in range(2, k - 1):
                want[min(f[0], f[j])].append(8 * max(f[0], f[j]) + 1)
    off = np.zeros(n + 1, dtype=np.int32)
    nbr = np.full(flat.size + int(np.sum(counts[ok] - 3)), -7, dtype=np.int32)
    used = edge_rows(flat, counts, ok, off, nbr)
    assert used == sum(len(r) for r in want)
    for v in range(n):
        assert nbr[off[v]:off[v + 1]].tolist() == sorted(want[v])
