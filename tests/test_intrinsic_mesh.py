"""The intrinsic layer (edge topology + edge lengths) against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import MeshError, ParameterError
from ddgkit.geometry.intrinsic import IntrinsicMesh, intrinsic_mesh

SQUARE_V = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
SQUARE_F = np.array([[0, 1, 2], [0, 2, 3]])


def _tetrahedron(edge: float = 1.0):
    z = np.sqrt(2.0) / 4
    V = edge * np.array([[0.5, 0, -z], [-0.5, 0, -z], [0, 0.5, z], [0, -0.5, z]])
    F = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    return V, F


def test_unit_square():
    im = intrinsic_mesh(SQUARE_V, SQUARE_F)
    assert isinstance(im, IntrinsicMesh)
    assert im.E.tolist() == [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]
    np.testing.assert_allclose(im.edge_lengths, [1, np.sqrt(2), 1, 1, 1], rtol=1e-15)
    # column k is the side opposite corner k: face 0 = (0, 1, 2) has sides 12, 20, 01
    np.testing.assert_allclose(im.face_edge_lengths[0], [1, np.sqrt(2), 1], rtol=1e-15)
    assert (im.n_vertices, im.n_edges, im.n_faces) == (4, 5, 2)
    assert im.euler_characteristic == 1  # a disc
    assert im.topology.edge_face_count.tolist() == [1, 2, 1, 1, 1]


@pytest.mark.parametrize("edge", [1.0, 3.0, 1e-200, 1e200])
def test_regular_tetrahedron(edge):
    im = intrinsic_mesh(*_tetrahedron(edge))
    np.testing.assert_allclose(im.edge_lengths, np.full(6, edge), rtol=1e-14)
    assert im.euler_characteristic == 4 - 6 + 4 == 2
    assert (im.topology.edge_face_count == 2).all()


def test_counts_give_the_euler_characteristic_of_closed_forms():
    for (V, F), chi in ((ddg.icosphere(subdivisions=2), 2), (ddg.torus(2.0, 0.7, 16, 8), 0)):
        im = intrinsic_mesh(V, F)
        assert im.euler_characteristic == chi == ddg.euler_characteristic(F, n_vertices=len(V))
        assert im.n_vertices - im.n_edges + im.n_faces == chi


def test_unused_vertex_is_not_counted():
    V = np.vstack([SQUARE_V, [[5.0, 5.0, 5.0]]])
    im = intrinsic_mesh(V, SQUARE_F)
    assert im.n_vertices == 5 and im.euler_characteristic == 1


def test_lengths_equal_the_functions_bitwise():
    V, F = ddg.torus(2.0, 0.7, 24, 12)
    V = V * 1e-150  # the power-of-two frame, as in metric
    im = intrinsic_mesh(V, F)
    np.testing.assert_array_equal(im.edge_lengths, ddg.edge_lengths(V, F))
    np.testing.assert_array_equal(im.face_edge_lengths, ddg.face_edge_lengths(V, F))
    t = ddg.edge_topology(F, n_vertices=len(V))
    for a, b in zip(im.topology, t, strict=True):
        np.testing.assert_array_equal(a, b)


def test_lengths_feed_the_intrinsic_functions():
    V, F = ddg.icosphere(subdivisions=2)
    im = intrinsic_mesh(V, F)
    W = ddg.cotan_laplacian_intrinsic(im.face_edge_lengths, im.F, n_vertices=im.n_vertices)
    assert abs(W - ddg.cotan_laplacian(V, F)).max() < 1e-12


def test_given_topology_is_reused_and_checked():
    V, F = _tetrahedron()
    t = ddg.edge_topology(F, n_vertices=4)
    im = intrinsic_mesh(2.0 * V, F, topology=t)
    assert im.topology is t
    np.testing.assert_allclose(im.edge_lengths, 2.0, rtol=1e-14)
    other = ddg.edge_topology(SQUARE_F, n_vertices=4)
    with pytest.raises(ParameterError, match="topology"):
        intrinsic_mesh(V, F, topology=other)


def test_malformed_input_raises():
    with pytest.raises(MeshError):
        intrinsic_mesh(SQUARE_V, [[0, 1, 4]])


def test_empty_mesh():
    im = intrinsic_mesh(np.zeros((3, 3)), np.zeros((0, 3), dtype=int))
    assert im.n_edges == 0 and im.edge_lengths.shape == (0,)
    assert im.face_edge_lengths.shape == (0, 3)


def test_mesh_view_caches_it_and_with_vertices_keeps_the_topology():
    m = ddg.Mesh(*_tetrahedron())
    im = m.intrinsic
    assert m.intrinsic is im and im.topology is m.edge_topology
    assert m.edge_lengths is im.edge_lengths
    with pytest.raises(ValueError):
        im.edge_lengths[0] = 2.0
    m2 = m.with_vertices(3.0 * m.V)
    assert m2.F is m.F
    assert m2.edge_topology is m.edge_topology
    assert m2.intrinsic.topology is im.topology
    np.testing.assert_allclose(m2.intrinsic.edge_lengths, 3.0, rtol=1e-14)
    np.testing.assert_allclose(im.edge_lengths, 1.0, rtol=1e-14)  # the first one unchanged
