"""Tests for ddgkit.geometry.embedding: immersion and embedding (SCOPE S5)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.errors import DegenerateError, MeshError, ParameterError
from ddgkit.geometry.embedding import (
    check_immersion,
    is_embedded,
    is_immersed,
    self_intersections,
)
from ddgkit.mesh.checks import check_manifold, is_manifold, is_orientable, is_oriented
from ddgkit.shapes import cylinder, disk, grid, icosphere, torus, uv_sphere


def concat(*meshes):
    Vs, Fs, off = [], [], 0
    for V, F in meshes:
        Vs.append(V)
        Fs.append(F + off)
        off += len(V)
    return np.vstack(Vs), np.vstack(Fs)


def random_rotation(rng):
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


def double_cover_fan():
    """A fan of 12 sixty-degree faces about vertex 0 that winds round twice.

    Combinatorially a disk (one fan, manifold), but face (0, 1, 2) and face
    (0, 7, 8) cover the same sector: the star of vertex 0 is not embedded.
    """
    k = np.arange(12)
    r = np.where(k < 6, 1.0, 2.0)
    a = np.pi / 3 * k
    V = np.vstack([[0.0, 0, 0], np.stack([r * np.cos(a), r * np.sin(a), 0 * a], 1)])
    F = np.stack([np.zeros(12, int), 1 + k, 1 + (k + 1) % 12], 1)
    return V, F


def folded_grid():
    """A strip folded back over itself so that the returning half pierces the first."""
    V, F = grid(9, 3, size=(2.0, 0.5))
    V = V.copy()
    x = V[:, 0].copy()
    back = x > 1.0
    V[back, 0] = 2.0 - x[back]  # the second half comes back over the first
    V[back, 2] = 0.3 * (x[back] - 1.0) - 0.1  # rising through z = 0 at x = 1.33
    return V, F


# -- immersion ----------------------------------------------------------------


def test_every_shape_is_immersed(mesh):
    V, F = mesh
    check_immersion(V, F)
    assert is_immersed(V, F)


def test_zero_area_face_is_named():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]])
    with pytest.raises(DegenerateError, match=r"face 1 \[0, 1, 3\] has zero area") as ei:
        check_immersion(V, [[0, 1, 2], [0, 1, 3]])
    assert ei.value.face == 1
    assert not is_immersed(V, [[0, 1, 2], [0, 1, 3]])


def test_coincident_vertices_make_a_zero_area_face():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [1, 0, 0]])
    with pytest.raises(DegenerateError, match="face 0"):
        check_immersion(V, [[0, 1, 2]])


def test_faces_folded_onto_each_other_name_the_edge():
    # (0, 1, 2) and (0, 1, 3) lie on the same side of edge (0, 1) in one plane
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.3, 1, 0], [0.6, 0.5, 0]])
    msg = r"faces 0 and 1 fold onto each other across edge 0 \[0, 1\]"
    with pytest.raises(DegenerateError, match=msg) as ei:
        check_immersion(V, [[0, 1, 2], [1, 0, 3]])
    assert ei.value.edge == 0 and ei.value.face == 0


def test_duplicate_face_is_not_immersed():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert not is_immersed(V, [[0, 1, 2], [0, 2, 1]])


@pytest.mark.parametrize("angle", [1e-3, 0.5, np.pi / 2, 3.0])
def test_sharp_but_real_creases_are_immersed(angle):
    # two unit triangles hinged on the x axis with interior dihedral angle `angle`
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, np.cos(angle), np.sin(angle)]])
    assert is_immersed(V, [[0, 1, 2], [1, 0, 3]])


def test_folded_star_in_a_plane_names_the_vertex():
    V, F = double_cover_fan()
    assert is_manifold(F, n_vertices=len(V))
    with pytest.raises(DegenerateError, match=r"star of vertex 0 is not embedded") as ei:
        check_immersion(V, F)
    assert ei.value.vertex == 0
    # every face contains vertex 0, so no pair is vertex-disjoint ...
    assert self_intersections(V, F).shape == (0, 2)
    # ... but the surface is not embedded
    assert not is_embedded(V, F)


def test_star_pierced_across_planes_names_the_vertex():
    # face (0, 3, 4) contains the ray (1, 1, 0), which runs through face (0, 1, 2)
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, -1], [1, 1, 1]])
    with pytest.raises(DegenerateError, match="star of vertex 0") as ei:
        check_immersion(V, [[0, 1, 2], [0, 3, 4]])
    assert ei.value.vertex == 0
    # mirrored to the other side, the faces meet only at vertex 0
    W = V.copy()
    W[3:, :2] *= -1
    assert is_immersed(W, [[0, 1, 2], [0, 3, 4]])


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_immersion_is_unchanged_by_rigid_motion_and_scaling(seed, scale):
    rng = np.random.default_rng(seed)
    Q, t = random_rotation(rng), rng.normal(size=3)
    V, F = double_cover_fan()
    assert not is_immersed(scale * V @ Q.T + t, F)
    V, F = disk(n_rings=3, jitter=0.2, seed=seed % 1000)
    assert is_immersed(scale * V @ Q.T + t, F)


def test_angle_tol_is_validated():
    V, F = icosphere(subdivisions=0)
    with pytest.raises(ParameterError, match="angle_tol"):
        check_immersion(V, F, angle_tol=-1.0)


# -- self-intersections and embedding ---------------------------------------------


@pytest.mark.parametrize(
    "make",
    [
        lambda: icosphere(subdivisions=3),
        lambda: uv_sphere(n_lat=10, n_lon=20),
        lambda: torus(major=1.0, minor=0.3, n_major=32, n_minor=12),
        lambda: cylinder(),
        lambda: grid(9, 9, jitter=0.3, seed=1),
    ],
    ids=["icosphere", "uv_sphere", "torus", "cylinder", "grid"],
)
def test_shapes_are_embedded(make):
    V, F = make()
    S = self_intersections(V, F)
    assert S.shape == (0, 2) and S.dtype == np.int64
    assert is_embedded(V, F)


def test_interpenetrating_spheres_intersect():
    A = icosphere(subdivisions=2)
    V, F = concat(A, (A[0] + [0.7, 0.2, 0.1], A[1]))
    S = self_intersections(V, F)
    m = len(A[1])
    assert len(S) > 20
    assert (S[:, 0] < m).all() and (S[:, 1] >= m).all()  # always one face from each
    assert np.array_equal(S, S[np.lexsort((S[:, 1], S[:, 0]))])
    assert not is_embedded(V, F)
    # moved apart, they do not
    V2, F2 = concat(A, (A[0] + [2.5, 0, 0], A[1]))
    assert self_intersections(V2, F2).shape == (0, 2) and is_embedded(V2, F2)


def test_folded_grid_intersects():
    V, F = folded_grid()
    assert is_immersed(V, F)
    S = self_intersections(V, F)
    assert len(S) > 0
    assert not is_embedded(V, F)
    # the intersecting faces lie on opposite halves of the fold
    c = grid(9, 3, size=(2.0, 0.5))[0][F].mean(axis=1)[:, 0]
    assert ((c[S[:, 0]] < 1) != (c[S[:, 1]] < 1)).all()


def test_chain_links_by_hand():
    V = np.array([[0.0, 0, 0], [2, 0, 0], [1, 2, 0], [1, 1, -1], [1, 1, 1], [1, 3, 0]])
    assert self_intersections(V, [[0, 1, 2], [3, 4, 5]]).tolist() == [[0, 1]]


def test_separated_and_touching_triangles_by_hand():
    T = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    # a parallel copy above: no contact
    V = np.vstack([T, T + [0, 0, 0.1]])
    assert self_intersections(V, [[0, 1, 2], [3, 4, 5]]).shape == (0, 2)
    # a vertical triangle whose lowest vertex touches the interior of T: contact counts
    U = np.array([[0.25, 0.25, 0.0], [0.25, 0.25, 1.0], [0.5, 0.0, 1.0]])
    V = np.vstack([T, U])
    assert self_intersections(V, [[0, 1, 2], [3, 4, 5]]).tolist() == [[0, 1]]
    # lifted by a little, it does not
    assert self_intersections(np.vstack([T, U + [0, 0, 1e-6]]), [[0, 1, 2], [3, 4, 5]]).size == 0


def test_coplanar_triangles_by_hand():
    T = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    F = [[0, 1, 2], [3, 4, 5]]
    # overlapping in the plane (edges cross)
    assert self_intersections(np.vstack([T, T + [0.3, 0.3, 0]]), F).tolist() == [[0, 1]]
    # one inside the other (no edges cross)
    assert self_intersections(np.vstack([T, 0.2 * T + [0.1, 0.1, 0]]), F).tolist() == [[0, 1]]
    # side by side in the plane, apart
    assert self_intersections(np.vstack([T, T + [1.2, 0, 0]]), F).size == 0


def test_adjacent_faces_are_never_reported():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.3, 1, 0], [0.6, 0.5, 0]])
    assert self_intersections(V, [[0, 1, 2], [1, 0, 3]]).size == 0  # folded, but adjacent
    assert not is_embedded(V, [[0, 1, 2], [1, 0, 3]])


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_intersections_are_unchanged_by_rigid_motion_and_scaling(seed, scale):
    rng = np.random.default_rng(seed)
    Q, t = random_rotation(rng), rng.normal(size=3) * scale
    V, F = folded_grid()
    S0 = self_intersections(V, F)
    S1 = self_intersections(scale * V @ Q.T + t, F)
    assert np.array_equal(S0, S1)


def _segment_hits_triangle(p, q, T):
    # slow reference: does segment pq meet the closed triangle T (general position)?
    a, b, c = T
    n = np.cross(b - a, c - a)
    dp, dq = np.dot(p - a, n), np.dot(q - a, n)
    if dp * dq > 0 or dp == dq:
        return False
    x = p + (q - p) * dp / (dp - dq)
    w = [np.dot(np.cross(v1 - v0, x - v0), n) for v0, v1 in ((a, b), (b, c), (c, a))]
    return all(s >= 0 for s in w) or all(s <= 0 for s in w)


def _reference_pairs(V, F):
    out = []
    for f, g in itertools.combinations(range(len(F)), 2):
        if set(F[f]) & set(F[g]):
            continue
        P, Q = V[F[f]], V[F[g]]
        hit = any(_segment_hits_triangle(P[i], P[(i + 1) % 3], Q) for i in range(3)) or any(
            _segment_hits_triangle(Q[i], Q[(i + 1) % 3], P) for i in range(3)
        )
        if hit:
            out.append([f, g])
    return out


@pytest.mark.parametrize("seed", range(6))
def test_random_triangle_soup_matches_a_slow_reference(seed):
    rng = np.random.default_rng(seed)
    m = 60
    centres = rng.uniform(0, 1, size=(m, 1, 3))
    V = (centres + rng.normal(scale=0.12, size=(m, 3, 3))).reshape(-1, 3)
    F = np.arange(3 * m).reshape(m, 3)
    expected = _reference_pairs(V, F)
    assert len(expected) > 5  # the soup is dense enough to test something
    assert self_intersections(V, F).tolist() == expected


def test_face_order_only_relabels_the_pairs():
    V, F = folded_grid()
    rng = np.random.default_rng(3)
    p = rng.permutation(len(F))
    S = self_intersections(V, F)
    T = self_intersections(V, F[p])
    back = np.sort(p[T], axis=1)
    assert np.array_equal(back[np.lexsort((back[:, 1], back[:, 0]))], S)


def test_self_intersections_validate_input():
    with pytest.raises(MeshError, match=r"face 0 .*vertex 3"):
        self_intersections(np.eye(3), [[0, 1, 3]])
    with pytest.raises(MeshError, match=r"row 1 is not finite"):
        is_embedded([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]], [[0, 1, 2]])


# -- real meshes ---------------------------------------------------------------


def test_spot_passes_every_check():
    from ddgkit.datasets import load_spot

    V, F = load_spot()
    n = len(V)
    check_manifold(F, n_vertices=n)
    assert is_oriented(F, n_vertices=n) and is_orientable(F, n_vertices=n)
    check_immersion(V, F)
    assert self_intersections(V, F).shape == (0, 2)
    assert is_embedded(V, F)


@pytest.mark.shared_meshes
def test_shared_scan_is_a_clean_embedded_manifold(shared_meshes_dir):
    from ddgkit.io import read_mesh

    V, F = read_mesh(shared_meshes_dir / "rocker-arm.obj")
    assert is_manifold(F, n_vertices=len(V)) and is_oriented(F, n_vertices=len(V))
    assert is_embedded(V, F)
