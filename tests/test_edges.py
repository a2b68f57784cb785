"""Tests for ddgkit.mesh.edges, the owner of edge numbering (SCOPE S2, S3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.errors import MeshError, ParameterError
from ddgkit.mesh.edges import (
    EdgeTopology,
    boundary_edges,
    boundary_vertex_mask,
    edge_face_adjacency,
    edge_topology,
    edges,
    face_edges,
)
from ddgkit.shapes import cylinder, grid, icosphere, torus

SQUARE = np.array([[0, 1, 2], [0, 2, 3]])
TETRA = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


# -- by hand ----------------------------------------------------------------


def test_square_by_hand():
    t = edge_topology(SQUARE, n_vertices=4)
    assert isinstance(t, EdgeTopology)
    assert t.E.tolist() == [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]
    # face 0 = (0, 1, 2): opposite corner 0 is (1, 2) = 3, corner 1 (2, 0) = 1, corner 2 (0, 1) = 0
    assert t.FE.tolist() == [[3, 1, 0], [4, 2, 1]]
    # 1 -> 2 low to high, 2 -> 0 high to low, 0 -> 1 low to high; 2 -> 3, 3 -> 0, 0 -> 2
    assert t.FE_sign.tolist() == [[1, -1, 1], [1, -1, 1]]
    assert t.edge_face_count.tolist() == [1, 2, 1, 1, 1]
    assert all(a.dtype == np.int64 for a in t)


def test_wrappers_agree_with_edge_topology():
    t = edge_topology(SQUARE, n_vertices=4)
    assert np.array_equal(edges(SQUARE, n_vertices=4), t.E)
    assert np.array_equal(face_edges(SQUARE, n_vertices=4), t.FE)
    assert boundary_edges(SQUARE, n_vertices=4).tolist() == [0, 2, 3, 4]
    assert boundary_vertex_mask(SQUARE, n_vertices=6).tolist() == [True] * 4 + [False] * 2


def test_edge_face_adjacency_by_hand():
    EF = edge_face_adjacency(SQUARE, n_vertices=4)
    # edge (0, 2): face 1 runs 0 -> 2 (low to high), face 0 runs 2 -> 0
    assert EF.tolist() == [[0, -1], [1, 0], [-1, 1], [0, -1], [1, -1]]


def test_tetrahedron_by_hand():
    t = edge_topology(TETRA, n_vertices=4)
    assert t.E.tolist() == [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]]
    assert (t.edge_face_count == 2).all()
    assert boundary_edges(TETRA, n_vertices=4).size == 0
    assert not boundary_vertex_mask(TETRA, n_vertices=4).any()
    EF = edge_face_adjacency(TETRA, n_vertices=4)
    assert (EF >= 0).all() and (EF[:, 0] != EF[:, 1]).all()


def test_empty_faces():
    t = edge_topology(np.zeros((0, 3), dtype=int), n_vertices=3)
    assert t.E.shape == (0, 2) and t.FE.shape == (0, 3) and t.edge_face_count.shape == (0,)
    assert boundary_vertex_mask([], n_vertices=3).tolist() == [False] * 3


def test_non_manifold_edge_keeps_the_first_face_each_way():
    F = [[0, 1, 2], [1, 0, 3], [0, 1, 4]]  # edge (0, 1) in three faces
    t = edge_topology(F, n_vertices=5)
    assert t.edge_face_count[0] == 3
    # faces 0 and 2 traverse 0 -> 1, face 1 traverses 1 -> 0
    assert edge_face_adjacency(F, n_vertices=5)[0].tolist() == [0, 1]


# -- identities on every fixture mesh ---------------------------------------------


def test_numbering_invariants(mesh):
    V, F = mesh
    n = len(V)
    t = edge_topology(F, n_vertices=n)
    E = t.E
    assert (E[:, 0] < E[:, 1]).all()
    assert np.array_equal(E, np.unique(E, axis=0))  # unique and lexicographic
    tail, head = np.roll(F, -1, axis=1), np.roll(F, -2, axis=1)
    assert np.array_equal(E[t.FE, 0], np.minimum(tail, head))
    assert np.array_equal(E[t.FE, 1], np.maximum(tail, head))
    assert np.array_equal(t.FE_sign, np.where(tail < head, 1, -1))
    assert np.array_equal(t.edge_face_count, np.bincount(t.FE.ravel(), minlength=len(E)))
    assert t.edge_face_count.sum() == 3 * len(F)
    EF = edge_face_adjacency(F, n_vertices=n)
    inner = t.edge_face_count == 2
    assert (EF[inner] >= 0).all() and (EF[~inner] >= 0).sum() == (~inner).sum()
    # EF[e, 0] traverses e low to high: its sign at that edge is +1
    f0 = EF[:, 0]
    ok = f0 >= 0
    k = np.argmax(t.FE[f0[ok]] == np.flatnonzero(ok)[:, None], axis=1)
    assert (t.FE_sign[f0[ok], k] == 1).all()


def test_closed_meshes_have_no_boundary():
    for V, F in (icosphere(subdivisions=2), torus(n_major=8, n_minor=4)):
        assert boundary_edges(F, n_vertices=len(V)).size == 0
        assert (edge_topology(F, n_vertices=len(V)).edge_face_count == 2).all()


def test_grid_and_cylinder_boundary_counts():
    V, F = grid(5, 4)
    # 2 (4 + 3) boundary edges around a 5 x 4 vertex grid
    assert boundary_edges(F, n_vertices=len(V)).size == 14
    mask = boundary_vertex_mask(F, n_vertices=len(V))
    assert mask.sum() == 14 and not mask[1 * 4 + 1]
    V, F = cylinder(n_around=7, n_height=3)
    assert boundary_edges(F, n_vertices=len(V)).size == 14
    assert np.array_equal(np.flatnonzero(boundary_vertex_mask(F, n_vertices=len(V))),
                          np.flatnonzero(np.isin(np.arange(21) % 3, [0, 2])))


# -- invariance -----------------------------------------------------------------------


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_numbering_depends_only_on_the_set_of_edges(seed):
    # reordering faces or rotating / reversing corners leaves E unchanged
    V, F = torus(n_major=6, n_minor=4)
    rng = np.random.default_rng(seed)
    G = F[rng.permutation(len(F))]
    G = np.roll(G, rng.integers(0, 3), axis=1)
    rev = rng.random(len(G)) < 0.5
    G[rev] = G[rev][:, ::-1]
    assert np.array_equal(edges(G, n_vertices=len(V)), edges(F, n_vertices=len(V)))
    t = edge_topology(G, n_vertices=len(V))
    assert (t.edge_face_count == 2).all()


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_relabelling_maps_edges(seed):
    V, F = grid(4, 4)
    n = len(V)
    p = np.random.default_rng(seed).permutation(n)
    E0 = np.sort(p[edges(F, n_vertices=n)], axis=1)
    E1 = edges(p[F], n_vertices=n)
    assert np.array_equal(np.unique(E0, axis=0), E1)
    b0 = np.sort(p[edges(F, n_vertices=n)[boundary_edges(F, n_vertices=n)]], axis=1)
    b1 = E1[boundary_edges(p[F], n_vertices=n)]
    assert np.array_equal(np.unique(b0, axis=0), b1)


# -- errors -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "fn",
    [edge_topology, edges, face_edges, edge_face_adjacency, boundary_edges, boundary_vertex_mask],
)
def test_errors_name_the_face_and_vertex(fn):
    with pytest.raises(MeshError, match=r"face 1 refers to vertex 4") as ei:
        fn([[0, 1, 2], [0, 2, 4]], n_vertices=4)
    assert ei.value.face == 1 and ei.value.vertex == 4
    with pytest.raises(MeshError, match=r"vertex -2"):
        fn([[0, 1, -2]], n_vertices=4)
    with pytest.raises(ParameterError, match="n_vertices"):
        fn([[0, 1, 2]], n_vertices=-1)
