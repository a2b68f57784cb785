"""Tests for ddgkit.mesh.topology (SCOPE S4)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.errors import MeshError, NonManifoldError
from ddgkit.mesh.halfedge import boundary_loops
from ddgkit.mesh.topology import (
    ConnectedComponents,
    connected_components,
    euler_characteristic,
    genus,
    n_boundary_loops,
)
from ddgkit.shapes import cylinder, disk, grid, icosphere, torus, uv_sphere

TETRA = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
MOEBIUS = np.array([[i, (i + 1) % 5, (i + 2) % 5] for i in range(5)])


def concat(*meshes):
    Vs, Fs, off = [], [], 0
    for V, F in meshes:
        Vs.append(V)
        Fs.append(F + off)
        off += len(V)
    return np.vstack(Vs), np.vstack(Fs)


# -- by hand ----------------------------------------------------------------


def test_single_triangle():
    # 3 - 3 + 1
    assert euler_characteristic([[0, 1, 2]], n_vertices=3) == 1
    assert genus([[0, 1, 2]], n_vertices=3) == 0
    assert n_boundary_loops([[0, 1, 2]], n_vertices=3) == 1


def test_two_triangles():
    # 4 - 5 + 2
    assert euler_characteristic([[0, 1, 2], [0, 2, 3]], n_vertices=4) == 1


def test_tetrahedron():
    # 4 - 6 + 4
    assert euler_characteristic(TETRA, n_vertices=4) == 2
    assert genus(TETRA, n_vertices=4) == 0
    assert n_boundary_loops(TETRA, n_vertices=4) == 0


def test_unreferenced_vertices_do_not_count():
    # 3 extra rows in V would give chi = 5 if they were counted
    assert euler_characteristic(TETRA, n_vertices=7) == 2
    assert genus(TETRA, n_vertices=7) == 0
    cc = connected_components(TETRA, n_vertices=7)
    assert cc.count == 1 and cc.vertex_labels.tolist() == [0, 0, 0, 0, -1, -1, -1]


def test_empty_mesh():
    assert euler_characteristic(np.zeros((0, 3), dtype=int), n_vertices=2) == 0
    cc = connected_components(np.zeros((0, 3), dtype=int), n_vertices=2)
    assert cc.count == 0 and cc.vertex_labels.tolist() == [-1, -1]
    assert n_boundary_loops(np.zeros((0, 3), dtype=int), n_vertices=2) == 0


def test_moebius_strip():
    # 5 vertices, 10 edges (5 in two faces, 5 on the boundary), 5 faces
    assert euler_characteristic(MOEBIUS, n_vertices=5) == 0
    assert n_boundary_loops(MOEBIUS, n_vertices=5) == 1
    with pytest.raises(NonManifoldError, match=r"not orientable .*edge \d+") as ei:
        genus(MOEBIUS, n_vertices=5)
    assert ei.value.edge is not None


# -- closed forms: the analytic shapes ------------------------------------------------


SHAPES = {
    "icosphere": (lambda: icosphere(subdivisions=2), 2, 0, 0),
    "uv_sphere": (lambda: uv_sphere(n_lat=8, n_lon=12), 2, 0, 0),
    "torus": (lambda: torus(n_major=12, n_minor=6), 0, 1, 0),
    "disk": (lambda: disk(n_rings=4), 1, 0, 1),
    "grid": (lambda: grid(6, 5), 1, 0, 1),
    "jittered_grid": (lambda: grid(9, 9, jitter=0.3, seed=1), 1, 0, 1),
    "cylinder": (lambda: cylinder(n_around=10, n_height=4), 0, 0, 2),
}


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_known_topology_of_each_shape(name):
    make, chi, g, b = SHAPES[name]
    V, F = make()
    n = len(V)
    assert euler_characteristic(F, n_vertices=n) == chi
    assert genus(F, n_vertices=n) == g
    assert n_boundary_loops(F, n_vertices=n) == b
    assert len(boundary_loops(F, n_vertices=n)) == b
    cc = connected_components(F, n_vertices=n)
    assert cc.count == 1 and (cc.face_labels == 0).all() and (cc.vertex_labels == 0).all()


@pytest.mark.parametrize("s", [0, 1, 3])
def test_icosphere_counts(s):
    V, F = icosphere(subdivisions=s)
    assert euler_characteristic(F, n_vertices=len(V)) == 2
    assert (len(V), len(F)) == (10 * 4**s + 2, 20 * 4**s)


def test_identity_relating_chi_genus_boundary_and_pieces(mesh):
    V, F = mesh
    n = len(V)
    c = connected_components(F, n_vertices=n).count
    chi = euler_characteristic(F, n_vertices=n)
    assert chi == 2 * c - 2 * genus(F, n_vertices=n) - n_boundary_loops(F, n_vertices=n)


# -- several pieces ------------------------------------------------------------


def test_components_of_disjoint_pieces():
    V, F = concat(torus(n_major=8, n_minor=4), icosphere(subdivisions=1), grid(3, 3))
    n = len(V)
    cc = connected_components(F, n_vertices=n)
    assert isinstance(cc, ConnectedComponents)
    assert cc.count == 3
    assert np.array_equal(np.bincount(cc.face_labels), [64, 80, 8])
    assert np.array_equal(np.bincount(cc.vertex_labels), [32, 42, 9])
    # faces carry the label of their vertices
    assert (cc.vertex_labels[F] == cc.face_labels[:, None]).all()
    # chi adds up: 0 + 2 + 1; genus adds up: 1 + 0 + 0
    assert euler_characteristic(F, n_vertices=n) == 3
    assert genus(F, n_vertices=n) == 1
    assert n_boundary_loops(F, n_vertices=n) == 1


def test_two_tori_have_genus_two():
    T = torus(n_major=8, n_minor=4)
    V, F = concat(T, (T[0] + 10.0, T[1]))
    assert genus(F, n_vertices=len(V)) == 2
    assert euler_characteristic(F, n_vertices=len(V)) == 0


def test_labels_follow_the_lowest_face():
    cc = connected_components([[3, 4, 5], [0, 1, 2], [5, 6, 3]], n_vertices=8)
    assert cc.count == 2
    assert cc.face_labels.tolist() == [0, 1, 0]
    assert cc.vertex_labels.tolist() == [1, 1, 1, 0, 0, 0, 0, -1]


def test_pieces_touching_at_a_vertex_are_one_component():
    cc = connected_components([[0, 1, 2], [0, 3, 4]], n_vertices=5)
    assert cc.count == 1


# -- errors ------------------------------------------------------------------------


def test_genus_of_a_non_manifold_mesh_names_the_element():
    with pytest.raises(NonManifoldError, match=r"edge 0 \[0, 1\]") as ei:
        genus([[0, 1, 2], [1, 0, 3], [0, 1, 4]], n_vertices=5)
    assert ei.value.edge == 0
    with pytest.raises(NonManifoldError, match=r"vertex 0 .*bowtie") as ei:
        genus([[0, 1, 2], [0, 3, 4]], n_vertices=5)
    assert ei.value.vertex == 0


def test_malformed_faces_are_rejected():
    for fn in (euler_characteristic, genus, connected_components, n_boundary_loops):
        with pytest.raises(MeshError, match=r"face 1 .*vertex 4"):
            fn([[0, 1, 2], [0, 2, 4]], n_vertices=4)


# -- invariance, property-based -------------------------------------------------


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), extra=st.integers(0, 5))
def test_relabelling_leaves_topology_unchanged(seed, extra):
    V, F = concat(torus(n_major=7, n_minor=4), cylinder(n_around=5, n_height=3))
    n = len(V)
    rng = np.random.default_rng(seed)
    perm = rng.permutation(n + extra)[:n]  # unused labels scattered among the used ones
    fperm = rng.permutation(len(F))
    G = np.roll(perm[F], rng.integers(0, 3), axis=1)[fperm]
    N = n + extra
    assert euler_characteristic(G, n_vertices=N) == euler_characteristic(F, n_vertices=n) == 0
    assert genus(G, n_vertices=N) == genus(F, n_vertices=n) == 1
    assert n_boundary_loops(G, n_vertices=N) == 2
    c0, c1 = connected_components(F, n_vertices=n), connected_components(G, n_vertices=N)
    assert c0.count == c1.count == 2
    # same partition of the faces and of the vertices
    same0 = c0.face_labels[fperm][:, None] == c0.face_labels[fperm][None, :]
    same1 = c1.face_labels[:, None] == c1.face_labels[None, :]
    assert np.array_equal(same0, same1)
    assert np.array_equal(c1.vertex_labels[perm] >= 0, np.ones(n, dtype=bool))
    assert (c1.vertex_labels >= 0).sum() == n
    assert c1.face_labels[0] == 0


# -- real meshes ---------------------------------------------------------------


def test_spot_is_a_sphere():
    from ddgkit.datasets import load_spot

    V, F = load_spot()
    n = len(V)
    assert euler_characteristic(F, n_vertices=n) == 2  # 2930 - 8784 + 5856
    assert genus(F, n_vertices=n) == 0
    assert n_boundary_loops(F, n_vertices=n) == 0
    assert connected_components(F, n_vertices=n).count == 1


@pytest.mark.shared_meshes
@pytest.mark.parametrize(
    "name, chi, g, b",
    [("rocker-arm.obj", 0, 1, 0), ("stanford-bunny.obj", -3, 0, 5), ("fandisk.obj", 2, 0, 0)],
)
def test_shared_meshes_topology(shared_meshes_dir, name, chi, g, b):
    from ddgkit.io import read_mesh

    V, F = read_mesh(shared_meshes_dir / name)
    n = len(V)
    assert euler_characteristic(F, n_vertices=n) == chi
    assert genus(F, n_vertices=n) == g
    assert n_boundary_loops(F, n_vertices=n) == b
    assert len(boundary_loops(F, n_vertices=n)) == b
