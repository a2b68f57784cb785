"""Polygon meshes kept as polygons (SCOPE P4): topology, validation, files."""

from __future__ import annotations

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import FileFormatError, MeshError, NonManifoldError, ParameterError


def test_quad_cube_topology():
    P = ddg.quad_cube(3)
    assert (P.n_vertices, P.n_edges, P.n_faces) == (56, 108, 54)
    assert P.euler_characteristic() == 2
    assert P.genus() == 0
    assert P.n_boundary_loops() == 0
    assert P.is_manifold() and P.is_oriented() and P.is_orientable()


def test_quad_torus_topology():
    P = ddg.quad_torus(n_major=12, n_minor=6)
    assert (P.n_vertices, P.n_edges, P.n_faces) == (72, 144, 72)
    assert P.euler_characteristic() == 0
    assert P.genus() == 1
    assert P.n_boundary_loops() == 0


def test_open_quad_grid_one_boundary_loop():
    P = ddg.quad_grid(5, 3)
    # 24 vertices, 5*4 + 6*3 = 38 edges, 15 quads
    assert (P.n_vertices, P.n_edges, P.n_faces) == (24, 38, 15)
    assert P.euler_characteristic() == 1
    assert P.n_boundary_loops() == 1
    assert P.genus() == 0
    assert int((P.edge_face_count == 1).sum()) == 16  # the perimeter


def test_chi_uses_polygon_edges_not_triangle_edges():
    # one pentagon: 5 vertices, 5 edges, 1 face -> chi 1 (a fan would add 2 diagonals, 2 faces)
    P = ddg.polygon_mesh(np.random.default_rng(0).normal(size=(5, 3)), [[0, 1, 2, 3, 4]])
    assert (P.n_edges, P.euler_characteristic(), P.n_boundary_loops()) == (5, 1, 1)


def test_cylinder_two_boundary_loops_and_annulus_genus():
    Pt = ddg.quad_torus(n_major=8, n_minor=4)
    keep = np.flatnonzero(np.arange(Pt.n_faces) % 4 != 0)  # cut a ring of quads around the tube
    quads = Pt.indices.reshape(-1, 4)[keep]
    P = ddg.polygon_mesh(Pt.V, quads)
    assert P.n_boundary_loops() == 2
    assert P.euler_characteristic() == 0
    assert P.genus() == 0


def test_nonmanifold_edge_and_vertex():
    V = np.random.default_rng(1).normal(size=(8, 3))
    P = ddg.polygon_mesh(V, [[0, 1, 2, 3], [1, 0, 4, 5], [0, 1, 6, 7]])
    assert not P.is_manifold()
    with pytest.raises(NonManifoldError) as e:
        P.check_manifold()
    assert e.value.edge is not None and P.edges[e.value.edge].tolist() == [0, 1]
    # two quads touching at vertex 0 only: a bowtie
    Q = ddg.polygon_mesh(V, [[0, 1, 2, 3], [0, 4, 5, 6]])
    with pytest.raises(NonManifoldError) as e:
        Q.check_manifold()
    assert e.value.vertex == 0
    with pytest.raises(NonManifoldError):
        Q.genus()


def test_orientation_checks():
    V = np.random.default_rng(2).normal(size=(6, 3))
    good = ddg.polygon_mesh(V, [[0, 1, 2, 3], [1, 4, 5, 2]])
    bad = ddg.polygon_mesh(V, [[0, 1, 2, 3], [2, 5, 4, 1]][:1] + [[1, 2, 5, 4]])
    assert good.is_oriented()
    assert not bad.is_oriented() and bad.is_orientable()
    # a Moebius strip of 5 quads
    n = 5
    Vm = np.random.default_rng(3).normal(size=(2 * n, 3))
    quads = [[i, i + 1, n + i + 1, n + i] for i in range(n - 1)] + [[n - 1, n, 0, 2 * n - 1]]
    M = ddg.polygon_mesh(Vm, quads)
    assert M.is_manifold() and not M.is_orientable()
    assert M.n_boundary_loops() == 1
    with pytest.raises(NonManifoldError, match="orientable"):
        M.genus()


@pytest.mark.parametrize("faces, msg, face", [
    ([[0, 1, 2, 3], [1, 2]], "face 1 has 2 corners", 1),
    ([[0, 1, 2, 3], [1, 2, 1, 4]], "face 1 repeats vertex 1", 1),
    ([[0, 1, 2, 3], [0, 1, 9]], "face 1 refers to vertex 9", 1),
    ([[0, 1, -1]], "face 0 refers to vertex -1", 0),
])
def test_validation_names_the_face(faces, msg, face):
    V = np.zeros((5, 3))
    with pytest.raises(MeshError, match=msg) as e:
        ddg.polygon_mesh(V, faces)
    assert e.value.face == face


def test_bad_offsets():
    V = np.zeros((4, 3))
    with pytest.raises(MeshError, match="offsets"):
        ddg.PolygonMesh(V, [0, 4, 3], [0, 1, 2, 3])
    with pytest.raises(MeshError, match="offsets"):
        ddg.PolygonMesh(V, [0, 3], [0, 1, 2, 3])


def _mixed():
    rng = np.random.default_rng(4)
    return ddg.polygon_mesh(rng.normal(size=(9, 3)),
                            [[0, 1, 2, 3], [1, 4, 2], [2, 4, 5, 6, 3], [6, 5, 7, 8, 0, 3]])


@pytest.mark.parametrize("ext, binary", [("obj", None), ("off", None), ("ply", None),
                                         ("ply", False), ("PLY", True)])
def test_round_trip(tmp_path, ext, binary):
    P = _mixed()
    path = tmp_path / f"m.{ext}"
    ddg.write_mesh(path, P, binary=binary)
    Q = ddg.read_mesh(path, polygons=True)
    assert np.array_equal(Q.V, P.V)  # lossless
    assert np.array_equal(Q.offsets, P.offsets)
    assert np.array_equal(Q.indices, P.indices)
    # the same file read as triangles keeps chi
    V, F = ddg.read_mesh(path, triangulate=True)
    assert F.shape[0] == int((P.counts - 2).sum())
    assert ddg.euler_characteristic(F, n_vertices=len(V)) == P.euler_characteristic()


def test_round_trip_large_quad_mesh(tmp_path):
    # text files over 1 MiB: the compiled readers are offered them first
    P = ddg.quad_sphere(1.0, 60)
    for ext in ("obj", "off", "ply"):
        ddg.write_mesh(tmp_path / f"s.{ext}", P)
        if ext != "ply":
            assert (tmp_path / f"s.{ext}").stat().st_size > 1 << 20
        Q = ddg.read_mesh(tmp_path / f"s.{ext}", polygons=True)
        assert np.array_equal(Q.indices, P.indices) and np.array_equal(Q.V, P.V)
        assert Q.euler_characteristic() == 2


def test_read_errors_name_the_face(tmp_path):
    p = tmp_path / "bad.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 1 2 4 2\n")
    with pytest.raises(FileFormatError, match="face 1 repeats vertex 1") as e:
        ddg.read_mesh(p, polygons=True)
    assert e.value.face == 1
    p = tmp_path / "bad.off"
    p.write_text("OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n4 0 1 2 7\n")
    with pytest.raises(FileFormatError, match="vertex 7"):
        ddg.read_mesh(p, polygons=True)
    p = tmp_path / "two.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                 "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                 "end_header\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n")
    with pytest.raises(FileFormatError, match="face 0 has 2 corners"):
        ddg.read_mesh(p, polygons=True)


def test_read_polygons_parameters(tmp_path):
    p = tmp_path / "q.obj"
    ddg.write_mesh(p, ddg.quad_grid(2, 2))
    with pytest.raises(ParameterError):
        ddg.read_mesh(p, polygons=True, triangulate=True)
    with pytest.raises(ParameterError):
        ddg.write_mesh(tmp_path / "q.stl", ddg.quad_grid(2, 2))
    with pytest.raises(ParameterError):
        ddg.write_mesh(tmp_path / "q.obj", ddg.quad_grid(2, 2), binary=True)
    # a triangle mesh reads as a PolygonMesh of triangles, STL included
    V, F = ddg.icosphere(1.0, 1)
    ddg.write_mesh(tmp_path / "t.stl", V, F)
    T = ddg.read_mesh(tmp_path / "t.stl", polygons=True)
    assert T.n_faces == F.shape[0] and bool(np.all(T.counts == 3))
    # a large triangle file read as polygons through the compiled readers
    Vb, Fb = ddg.icosphere(1.0, 6)
    for ext in ("obj", "off"):
        ddg.write_mesh(tmp_path / f"big.{ext}", Vb, Fb)
        B = ddg.read_mesh(tmp_path / f"big.{ext}", polygons=True)
        assert np.array_equal(B.indices, Fb.ravel()) and np.array_equal(B.V, Vb)
    # the triangle writer still takes mesh objects in place of V, F
    ddg.write_mesh(tmp_path / "t.obj", ddg.Mesh(V, F))
    assert ddg.read_mesh(tmp_path / "t.obj")[1].shape == F.shape
