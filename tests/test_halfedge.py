"""Tests for ddgkit.mesh.halfedge (SCOPE S2, S3)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.errors import MeshError, NonManifoldError, ParameterError
from ddgkit.mesh.edges import boundary_edges, edge_topology
from ddgkit.mesh.halfedge import (
    Halfedges,
    VertexRings,
    boundary_loops,
    halfedges,
    vertex_face_rings,
    vertex_faces,
    vertex_neighbors,
)
from ddgkit.shapes import cylinder, disk, grid, icosphere, torus

TETRA = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
SQUARE = np.array([[0, 1, 2], [0, 2, 3]])  # (0,0) (1,0) (1,1) (0,1), normal +z


def ring(r: VertexRings, i: int) -> list[int]:
    return r.indices[r.indptr[i] : r.indptr[i + 1]].tolist()


def directed_edges(F) -> set[tuple[int, int]]:
    F = np.asarray(F)
    tails, heads = F.ravel(), np.roll(F, -1, axis=1).ravel()
    return {(int(a), int(b)) for a, b in zip(tails, heads, strict=True)}


def signed_area_xy(P):
    x, y = P[:, 0], P[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def annulus():
    """A 6 x 6 unit grid with a hole: the 8 triangles (each of area 0.02) whose
    centroids lie within 0.2 of the centre in x and y are removed, area 0.16."""
    V, F = grid(6, 6)
    c = V[F].mean(axis=1)
    hole = (np.abs(c[:, 0] - 0.5) < 0.2) & (np.abs(c[:, 1] - 0.5) < 0.2)
    return V, F[~hole]


# -- halfedges: by hand ------------------------------------------------------


def test_single_triangle_by_hand():
    he = halfedges([[4, 5, 6]], n_vertices=7)
    # h = k runs F[k+1] -> F[k+2]: 5->6, 6->4, 4->5
    assert he.vertex.tolist() == [5, 6, 4]
    assert he.head.tolist() == [6, 4, 5]
    assert he.next.tolist() == [1, 2, 0]
    assert he.prev.tolist() == [2, 0, 1]
    assert he.twin.tolist() == [-1, -1, -1]
    assert he.face.tolist() == [0, 0, 0]
    # edges (4,5)=0, (4,6)=1, (5,6)=2; half-edge k is the edge opposite corner k
    assert he.edge.tolist() == [2, 1, 0]
    assert he.n_vertices == 7 and he.n_edges == 3
    assert he.is_boundary.all()


def test_two_triangles_share_one_twin_pair():
    he = halfedges(SQUARE, n_vertices=4)
    # face 0: 1->2, 2->0, 0->1; face 1: 2->3, 3->0, 0->2
    assert he.twin.tolist() == [-1, 5, -1, -1, -1, 1]
    assert he.vertex[1] == 2 and he.head[1] == 0
    assert he.vertex[5] == 0 and he.head[5] == 2
    assert he.edge[1] == he.edge[5] == 1  # edge (0, 2)


def test_tetrahedron_is_closed():
    he = halfedges(TETRA, n_vertices=4)
    assert (he.twin >= 0).all()
    assert np.array_equal(he.twin[he.twin], np.arange(12))


def test_result_is_frozen_and_read_only():
    he = halfedges(TETRA, n_vertices=4)
    assert isinstance(he, Halfedges)
    with pytest.raises(dataclasses.FrozenInstanceError):
        he.twin = he.twin  # type: ignore[misc]
    with pytest.raises(ValueError):
        he.twin[0] = 3
    arrays = (he.twin, he.next, he.prev, he.vertex, he.edge, he.face)
    assert all(a.dtype == np.int64 for a in arrays)
    assert "n_vertices=4" in repr(he)


def test_empty_mesh():
    he = halfedges(np.zeros((0, 3), dtype=int), n_vertices=3)
    assert he.twin.shape == (0,) and he.n_edges == 0
    assert boundary_loops(np.zeros((0, 3), dtype=int), n_vertices=3) == []
    r = vertex_neighbors(np.zeros((0, 3), dtype=int), n_vertices=3)
    assert r.indptr.tolist() == [0, 0, 0, 0] and r.indices.size == 0


# -- halfedges: identities on every fixture mesh ------------------------------------


def test_halfedge_invariants(mesh):
    V, F = mesh
    n, m = len(V), len(F)
    he = halfedges(F, n_vertices=n)
    h = np.arange(3 * m)
    assert np.array_equal(he.next[he.next[he.next]], h)
    assert np.array_equal(he.prev, he.next[he.next])
    assert np.array_equal(he.face, h // 3)
    assert np.array_equal(he.vertex, F[h // 3, (h % 3 + 1) % 3])
    inner = he.twin >= 0
    t = he.twin[inner]
    assert np.array_equal(he.twin[t], h[inner])
    assert np.array_equal(he.vertex[t], he.head[inner])
    assert np.array_equal(he.edge[t], he.edge[inner])
    topo = edge_topology(F, n_vertices=n)
    ends = np.sort(np.stack([he.vertex, he.head], 1), axis=1)
    assert np.array_equal(topo.E[he.edge], ends)
    assert np.array_equal(he.edge.reshape(-1, 3), topo.FE)
    assert (~inner).sum() == boundary_edges(F, n_vertices=n).size


# -- halfedges: errors name the culprit ---------------------------------------


def test_three_faces_on_an_edge_names_the_edge():
    F = [[0, 1, 2], [1, 0, 3], [0, 1, 4]]
    msg = r"edge 0 \[0, 1\] is shared by 3 faces \[0, 1, 2\]"
    with pytest.raises(NonManifoldError, match=msg) as ei:
        halfedges(F, n_vertices=5)
    assert ei.value.edge == 0


def test_inconsistent_orientation_names_the_edge():
    F = [[0, 1, 2], [0, 3, 2], [0, 3, 4]]  # edge (0, 2) is index 1
    msg = r"edge 1 \[0, 2\] .*same direction.*faces 0 and 1"
    with pytest.raises(NonManifoldError, match=msg) as ei:
        halfedges(F, n_vertices=5)
    assert ei.value.edge == 1


def test_repeated_vertex_names_the_face():
    with pytest.raises(NonManifoldError, match=r"face 1 \[2, 3, 2\] uses vertex 2 twice") as ei:
        halfedges([[0, 1, 2], [2, 3, 2]], n_vertices=4)
    assert ei.value.face == 1 and ei.value.vertex == 2


def test_bad_index_and_count_are_rejected():
    with pytest.raises(MeshError, match=r"face 0 .*vertex 3"):
        halfedges([[0, 1, 3]], n_vertices=3)
    with pytest.raises(MeshError, match=r"vertex -1"):
        halfedges([[0, 1, -1]], n_vertices=3)
    with pytest.raises(ParameterError, match="n_vertices"):
        halfedges([[0, 1, 2]], n_vertices=2.0)


def test_bowtie_vertex_is_allowed():
    he = halfedges([[0, 1, 2], [0, 3, 4]], n_vertices=5)
    assert (he.twin == -1).all()


# -- vertex_neighbors ------------------------------------------------------------


def test_neighbors_of_a_square_by_hand():
    r = vertex_neighbors(SQUARE, n_vertices=5)
    # counter-clockwise about +z, boundary vertices from one boundary edge to the other
    assert ring(r, 0) == [1, 2, 3]
    assert ring(r, 1) == [2, 0]
    assert ring(r, 2) == [3, 0, 1]
    assert ring(r, 3) == [0, 2]
    assert ring(r, 4) == []  # unreferenced


def test_neighbors_of_a_tetrahedron_are_cyclic_ccw():
    r = vertex_neighbors(TETRA, n_vertices=4)
    D = directed_edges(TETRA)
    for i in range(4):
        nb = ring(r, i)
        assert sorted(nb) == sorted(set(range(4)) - {i})
        for a, b in zip(nb, nb[1:] + nb[:1], strict=True):
            # (i, a, b) is a face in its own orientation
            assert (i, a) in D and (a, b) in D and (b, i) in D


def test_neighbors_are_ordered_on_every_mesh(mesh):
    V, F = mesh
    n = len(V)
    r = vertex_neighbors(F, n_vertices=n)
    assert isinstance(r, VertexRings) and r.indptr.shape == (n + 1,)
    D = directed_edges(F)
    E = edge_topology(F, n_vertices=n).E
    assert r.indices.size == 2 * len(E)  # every edge seen from both ends, once
    onb = np.zeros(n, dtype=bool)
    onb[E[edge_topology(F, n_vertices=n).edge_face_count == 1].ravel()] = True
    for i in range(0, n, max(1, n // 60)):
        nb = ring(r, i)
        pairs = list(zip(nb, nb[1:] + ([] if onb[i] else nb[:1]), strict=False))
        assert all((i, a) in D and (a, b) in D and (b, i) in D for a, b in pairs)
        assert len(set(nb)) == len(nb)


def test_neighbors_wind_counter_clockwise_in_the_plane():
    V, F = grid(5, 5, jitter=0.2, seed=3)
    r = vertex_neighbors(F, n_vertices=len(V))
    i = 12  # the centre vertex
    nb = ring(r, i)
    ang = np.unwrap(np.arctan2(*(V[nb, :2] - V[i, :2]).T[::-1]))
    assert np.all(np.diff(ang) > 0) and ang[-1] - ang[0] < 2 * np.pi


def test_neighbors_fall_back_to_sorted_when_not_orientable():
    F = [[0, 1, 2], [1, 0, 3], [0, 1, 4]]
    r = vertex_neighbors(F, n_vertices=5)
    assert ring(r, 0) == [1, 2, 3, 4]
    assert ring(r, 3) == [0, 1]


def test_bowtie_neighbors_list_both_fans():
    r = vertex_neighbors([[0, 1, 2], [0, 3, 4]], n_vertices=5)
    assert ring(r, 0) == [1, 2, 3, 4]


# -- vertex_faces / vertex_face_rings ------------------------------------------------------


def test_vertex_faces_by_hand():
    M = vertex_faces(SQUARE, n_vertices=5)
    assert isinstance(M, sp.csr_array) and M.shape == (5, 2) and M.dtype == np.float64
    assert M.toarray().tolist() == [[1, 1], [1, 0], [1, 1], [0, 1], [0, 0]]


def test_vertex_faces_counts_valence(mesh):
    V, F = mesh
    M = vertex_faces(F, n_vertices=len(V))
    assert np.array_equal(M.sum(axis=1), np.bincount(F.ravel(), minlength=len(V)))
    assert np.array_equal(M.sum(axis=0), np.full(len(F), 3.0))


def test_face_rings_sit_between_consecutive_neighbors(mesh):
    V, F = mesh
    n = len(V)
    fr = vertex_face_rings(F, n_vertices=n)
    nr = vertex_neighbors(F, n_vertices=n)
    assert fr.indices.size == 3 * len(F)
    for i in range(0, n, max(1, n // 40)):
        nb, faces = ring(nr, i), ring(fr, i)
        for j, f in enumerate(faces):
            assert set(F[f]) == {i, nb[j], nb[(j + 1) % len(nb)]}


def test_face_rings_need_manifold_edges():
    with pytest.raises(NonManifoldError, match="edge 0"):
        vertex_face_rings([[0, 1, 2], [1, 0, 3], [0, 1, 4]], n_vertices=5)


# -- boundary_loops ---------------------------------------------------------------


def test_boundary_loop_of_a_square_by_hand():
    assert [x.tolist() for x in boundary_loops(SQUARE, n_vertices=4)] == [[0, 1, 2, 3]]


def test_closed_meshes_have_no_boundary_loops():
    V, F = icosphere(subdivisions=1)
    assert boundary_loops(F, n_vertices=len(V)) == []
    V, F = torus(n_major=8, n_minor=4)
    assert boundary_loops(F, n_vertices=len(V)) == []


@pytest.mark.parametrize(
    "make, n_loops",
    [
        (lambda: grid(7, 4), 1),
        (lambda: disk(n_rings=4), 1),
        (lambda: cylinder(n_around=9, n_height=4), 2),
        (annulus, 2),
    ],
)
def test_boundary_loops_follow_the_boundary_edges(make, n_loops):
    V, F = make()
    n = len(V)
    loops = boundary_loops(F, n_vertices=n)
    assert len(loops) == n_loops
    nb = boundary_edges(F, n_vertices=n).size
    assert sum(len(x) for x in loops) == nb
    D = directed_edges(F)
    seen = set()
    for loop in loops:
        assert loop.dtype == np.int64
        assert loop[0] == loop.min()
        for a, b in zip(loop, np.roll(loop, -1), strict=True):
            # each step is a boundary edge traversed as its face traverses it
            assert (int(a), int(b)) in D and (int(b), int(a)) not in D
            seen.add((int(a), int(b)))
    assert len(seen) == nb
    assert [x[0] for x in loops] == sorted(x[0] for x in loops)


def test_outer_boundary_is_counter_clockwise_and_holes_clockwise():
    V, F = annulus()
    loops = boundary_loops(F, n_vertices=len(V))
    areas = sorted(signed_area_xy(V[x]) for x in loops)
    # outer square of area 1 (ccw, mesh on the left), hole of area 8 * 0.02 (cw)
    assert areas == pytest.approx([-0.16, 1.0])


def test_cylinder_loops_are_the_two_rims():
    V, F = cylinder(n_around=8, n_height=3)
    loops = boundary_loops(F, n_vertices=len(V))
    z = sorted(float(V[x, 2].mean()) for x in loops)
    assert z == pytest.approx([0.0, 2.0])
    assert all(len(x) == 8 for x in loops)


def test_boundary_loops_need_consistent_orientation():
    with pytest.raises(NonManifoldError, match="edge 1"):
        boundary_loops([[0, 1, 2], [0, 3, 2]], n_vertices=4)


# -- invariance ------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_relabelling_permutes_rings_and_loops(seed):
    V, F = grid(5, 4, jitter=0.2, seed=1)
    n = len(V)
    rng = np.random.default_rng(seed)
    perm = rng.permutation(n)  # new label of old vertex i is perm[i]
    G = perm[F][rng.permutation(len(F))]
    G = np.roll(G, rng.integers(0, 3), axis=1)  # same orientation, other first corner
    r0, r1 = vertex_neighbors(F, n_vertices=n), vertex_neighbors(G, n_vertices=n)
    for i in range(n):
        a = [int(perm[j]) for j in ring(r0, i)]
        b = ring(r1, int(perm[i]))
        assert len(a) == len(b)
        # same cyclic/linear order; interior rings may start elsewhere
        k = b.index(a[0])
        assert b[k:] + b[:k] == a
    (l0,), (l1,) = boundary_loops(F, n_vertices=n), boundary_loops(G, n_vertices=n)
    mapped = perm[l0].tolist()
    k = mapped.index(int(l1[0]))
    assert mapped[k:] + mapped[:k] == l1.tolist()
