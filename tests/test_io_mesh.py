"""Tests for ddgkit.io.generic, ddgkit.io.polygons and ddgkit.datasets (SCOPE S1)."""

import numpy as np
import pytest
from conftest import SHARED_COUNTS
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.datasets import load_spot, spot_path
from ddgkit.errors import FileFormatError, MeshError, ParameterError
from ddgkit.io import (
    read_mesh,
    read_obj,
    read_off,
    read_ply,
    read_stl,
    triangulate_polygons,
    write_mesh,
)
from ddgkit.shapes import torus

TRI_V = [[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]

#: the same triangle in each text format, with a comment where one is allowed
TEXT = {
    "obj": "# a comment\nv 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 3\n",
    "off": "OFF\n# a comment\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n\n3 0 1 2\n",
    "ply": "ply\nformat ascii 1.0\ncomment a comment\nelement vertex 3\nproperty float x\n"
           "property float y\nproperty float z\nelement face 1\n"
           "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "stl": "solid a comment\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
           "vertex 0 1 0\nendloop\nendfacet\nendsolid\n",
}
READERS = {"obj": read_obj, "off": read_off, "ply": read_ply, "stl": read_stl}


def encode(text, variant):
    data = text.encode("ascii")
    if variant == "bom":
        return b"\xef\xbb\xbf" + data
    if variant == "crlf":
        return data.replace(b"\n", b"\r\n")
    if variant == "cr":
        return data.replace(b"\n", b"\r")
    if variant == "tabs":
        return data.replace(b" ", b"\t \t")
    if variant == "latin1":
        return data.replace(b"a comment", "a comment \xe9t\xe9 \xff".encode("latin-1"))
    if variant == "no-final-newline":
        return data.rstrip(b"\n")
    return data


VARIANTS = ["plain", "bom", "crlf", "cr", "tabs", "latin1", "no-final-newline"]


# -- robustness: encodings and line ends, every text format ---------------------------


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("fmt", sorted(TEXT))
def test_text_variants_read_the_same(tmp_path, fmt, variant):
    p = tmp_path / f"m.{fmt}"
    p.write_bytes(encode(TEXT[fmt], variant))
    V, F = read_mesh(p, merge_vertices=True)
    np.testing.assert_array_equal(V, TRI_V)
    np.testing.assert_array_equal(F, [[0, 1, 2]])


BROKEN = {  # the same files with line 4 broken
    "obj": TEXT["obj"].replace("v 0 1 0", "v 0 1 q"),
    "off": TEXT["off"].replace("3 1 0\n0 0 0", "3 1 0\n0 q 0"),
    "stl": TEXT["stl"].replace("vertex 0 0 0", "vertex 0 0 q"),
    "ply": TEXT["ply"].replace("comment a comment\n", "").replace("1 0 0\n", "1 0 q\n")
    .replace("format ascii 1.0\n", ""),
}


@pytest.mark.parametrize("variant", ["plain", "bom", "crlf", "cr", "tabs"])
@pytest.mark.parametrize("fmt", sorted(BROKEN))
def test_line_numbers_survive_line_end_variants(tmp_path, fmt, variant):
    p = tmp_path / f"m.{fmt}"
    p.write_bytes(encode(BROKEN[fmt], variant))
    if fmt == "ply":  # line 2 (format) was dropped so the error is at line 2 here
        with pytest.raises(FileFormatError, match=r"m\.ply:2: the header has no 'format'"):
            read_mesh(p)
        return
    with pytest.raises(FileFormatError, match=rf"m\.{fmt}:4: coordinate 'q' is not a number"):
        read_mesh(p)


def test_ply_body_line_numbers_with_crlf(tmp_path):
    p = tmp_path / "m.ply"
    p.write_bytes(encode(TEXT["ply"].replace("1 0 0\n", "1 0 q\n"), "crlf"))
    with pytest.raises(FileFormatError, match=r"m\.ply:12: 'vertex' value 'q' is not a number"):
        read_mesh(p)


# -- dispatch ----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["a.OBJ", "a.Off", "a.PLY", "a.stl", "a.StL"])
def test_extension_is_case_insensitive(tmp_path, name):
    V, F = torus(2.0, 0.5, 8, 4)
    write_mesh(tmp_path / name, V, F)
    V2, F2 = read_mesh(tmp_path / name, merge_vertices=name.lower().endswith("stl"))
    if name.lower().endswith("stl"):
        np.testing.assert_array_equal(V2[F2], V.astype(np.float32).astype(float)[F])
    else:
        assert np.array_equal(V2, V) and np.array_equal(F2, F)


def test_defaults_binary_for_ply_and_stl_ascii_for_obj_and_off(tmp_path):
    write_mesh(tmp_path / "a.ply", TRI_V, [[0, 1, 2]])
    assert b"format binary_little_endian" in (tmp_path / "a.ply").read_bytes()[:40]
    write_mesh(tmp_path / "b.ply", TRI_V, [[0, 1, 2]], binary=False)
    assert b"format ascii" in (tmp_path / "b.ply").read_bytes()[:40]
    write_mesh(tmp_path / "a.stl", TRI_V, [[0, 1, 2]])
    assert (tmp_path / "a.stl").stat().st_size == 84 + 50
    write_mesh(tmp_path / "b.stl", TRI_V, [[0, 1, 2]], binary=False)
    assert (tmp_path / "b.stl").read_bytes().startswith(b"solid")
    for ext in ("obj", "off"):
        write_mesh(tmp_path / f"a.{ext}", TRI_V, [[0, 1, 2]], binary=False)
        with pytest.raises(ParameterError, match=f"writes {ext.upper()} as ASCII only"):
            write_mesh(tmp_path / f"a.{ext}", TRI_V, [[0, 1, 2]], binary=True)


def test_format_override(tmp_path):
    write_mesh(tmp_path / "mesh.dat", TRI_V, [[0, 1, 2]], format="off")
    assert (tmp_path / "mesh.dat").read_text().startswith("OFF")
    V, F = read_mesh(tmp_path / "mesh.dat", format="OFF")
    np.testing.assert_array_equal(V, TRI_V)
    with pytest.raises(ParameterError, match="`format` must be one of"):
        read_mesh(tmp_path / "mesh.dat", format="vtk")


def test_unknown_extension(tmp_path):
    with pytest.raises(FileFormatError, match=r"mesh\.vtk: unknown mesh file extension '\.vtk'"):
        read_mesh(tmp_path / "mesh.vtk")
    with pytest.raises(FileFormatError, match=r"unknown mesh file extension '\(none\)'"):
        write_mesh(tmp_path / "mesh", TRI_V, [[0, 1, 2]])


def test_bad_arguments(tmp_path):
    p = tmp_path / "a.obj"
    p.write_text(TEXT["obj"])
    with pytest.raises(ParameterError, match="`triangulate` must be True or False"):
        read_mesh(p, triangulate="yes")
    with pytest.raises(ParameterError, match="`merge_vertices` must be True or False"):
        read_obj(p, merge_vertices=1)
    with pytest.raises(ParameterError, match="`path` must be a str or os.PathLike"):
        read_mesh(3)
    with pytest.raises(FileNotFoundError):
        read_mesh(tmp_path / "missing.obj")
    with pytest.raises(MeshError, match=r"`F` must have shape \(m, 3\)"):
        write_mesh(tmp_path / "q.obj", TRI_V, [[0, 1, 2, 0]])


def test_triangulate_and_merge_through_read_mesh(tmp_path):
    p = tmp_path / "quad.off"
    p.write_text("OFF\n5 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n1 0 0\n4 0 4 2 3\n")
    with pytest.raises(FileFormatError, match=r"quad\.off:8: face 0 has 4 corners"):
        read_mesh(p)
    V, F = read_mesh(p, triangulate=True, merge_vertices=True)
    np.testing.assert_array_equal(V, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    np.testing.assert_array_equal(F, [[0, 1, 2], [0, 2, 3]])


# -- hypothesis: random meshes survive every format ----------------------------------------


finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


@st.composite
def meshes(draw):
    n = draw(st.integers(3, 12))
    V = np.array(draw(st.lists(st.tuples(finite, finite, finite), min_size=n, max_size=n)))
    m = draw(st.integers(0, 10))
    F = np.array(draw(st.lists(st.tuples(*[st.integers(0, n - 1)] * 3), min_size=m,
                               max_size=m)), dtype=np.int64).reshape(-1, 3)
    return V, F


@settings(max_examples=40, deadline=None)
@given(mesh=meshes())
def test_random_meshes_round_trip_through_every_format(tmp_path_factory, mesh):
    V, F = mesh
    d = tmp_path_factory.mktemp("rt")
    for name, binary in [("a.obj", None), ("a.off", None), ("a.ply", True), ("b.ply", False)]:
        write_mesh(d / name, V, F, binary=binary)
        V2, F2 = read_mesh(d / name)
        assert V2.dtype == np.float64 and F2.dtype == np.int64
        assert np.array_equal(V2, V) and np.array_equal(F2, F), name
    write_mesh(d / "a.stl", V, F, binary=False)  # ASCII STL is lossless too
    V2, F2 = read_mesh(d / "a.stl")
    assert np.array_equal(V2[F2], V[F]) and F2.shape == F.shape
    # binary STL stores float32: compare with coordinates that fit in it
    V32 = np.clip(V, -1e38, 1e38).astype(np.float32).astype(np.float64)
    write_mesh(d / "b.stl", V32, F)
    V2, F2 = read_mesh(d / "b.stl", merge_vertices=True)
    assert np.array_equal(V2[F2], V32[F])


# -- triangulate_polygons ---------------------------------------------------------------------


def test_triangulate_polygons_by_hand():
    np.testing.assert_array_equal(triangulate_polygons([[0, 1, 2, 3], [3, 2, 4, 5]]),
                                  [[0, 1, 2], [0, 2, 3], [3, 2, 4], [3, 4, 5]])
    F, src = triangulate_polygons([[0, 1, 2], [0, 2, 3, 4, 5], [5, 6, 7, 8]], return_index=True)
    assert F.dtype == np.int64 and src.dtype == np.int64
    np.testing.assert_array_equal(F, [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5], [5, 6, 7],
                                      [5, 7, 8]])
    np.testing.assert_array_equal(src, [0, 1, 1, 1, 2, 2])
    assert triangulate_polygons([]).shape == (0, 3)
    np.testing.assert_array_equal(triangulate_polygons(np.array([[0.0, 1, 2]])), [[0, 1, 2]])


def test_triangulate_polygons_keeps_area_and_orientation(rng):
    # a convex polygon's fan has its area and orientation: all normals +z
    k = 9
    t = np.sort(rng.uniform(0, 2 * np.pi, k))
    V = np.column_stack([np.cos(t), np.sin(t), np.zeros(k)])
    F = triangulate_polygons([list(range(k))])
    P = V[F]
    N = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    assert np.all(N[:, 2] > 0)
    shoelace = 0.5 * np.sum(V[:, 0] * np.roll(V[:, 1], -1) - np.roll(V[:, 0], -1) * V[:, 1])
    assert N[:, 2].sum() / 2 == pytest.approx(shoelace, rel=1e-12)


@pytest.mark.parametrize(
    "polygons, kwargs, pattern",
    [
        ([[0, 1, 2], [0, 1]], {}, r"polygon 1 has 2 corners"),
        ([[0, 1, 2], [0, -1, 2]], {}, r"polygon 1 refers to vertex -1"),
        ([[0, 1, 2], [0, 1, 2, 7]], {"n_vertices": 5}, r"polygon 1 refers to vertex 7 \(valid"),
        ([[0, 1, 2.5]], {}, r"polygon 0 holds 2\.5"),
        ([["a", "b", "c"]], {}, r"must hold integer indices"),
        ([[[0, 1, 2]], [1, 2, 3]], {}, r"polygon 0 must be a flat list"),
    ],
)
def test_triangulate_polygons_errors(polygons, kwargs, pattern):
    with pytest.raises(MeshError, match=pattern):
        triangulate_polygons(polygons, **kwargs)


def test_triangulate_polygons_flag_is_checked():
    with pytest.raises(ParameterError, match="`return_index`"):
        triangulate_polygons([[0, 1, 2]], return_index="no")


# -- shipped and shared meshes --------------------------------------------------------------


def test_load_spot():
    V, F = load_spot()
    assert spot_path().is_file() and spot_path().name == "spot.obj"
    assert V.shape == (2930, 3) and F.shape == (5856, 3)
    assert V.dtype == np.float64 and F.dtype == np.int64
    # closed genus 0: chi = n - e + m = 2, with every edge in two faces
    e = np.unique(np.sort(F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
    assert V.shape[0] - e.shape[0] + F.shape[0] == 2
    V[0] = 99.0  # a fresh copy each call
    assert load_spot()[0][0, 0] != 99.0


@pytest.mark.shared_meshes
@pytest.mark.parametrize("name", sorted(SHARED_COUNTS))
def test_shared_meshes_have_the_documented_counts(shared_meshes_dir, name):
    V, F = read_mesh(shared_meshes_dir / name)
    assert (V.shape[0], F.shape[0]) == SHARED_COUNTS[name]
    assert np.isfinite(V).all() and F.min() >= 0 and F.max() < V.shape[0]


@pytest.mark.shared_meshes
def test_shipped_spot_matches_the_shared_one(shared_meshes_dir):
    V, F = read_mesh(shared_meshes_dir / "spot.obj")
    V2, F2 = load_spot()
    assert np.array_equal(V, V2) and np.array_equal(F, F2)


def test_bytes_paths_and_long_tokens_in_messages(tmp_path):
    p = tmp_path / "long.obj"
    p.write_text("v 0 0 " + "9" * 30 + "x" * 30 + "\n")
    with pytest.raises(FileFormatError, match=r"long\.obj:1: coordinate '9{30}x{10}\.\.\.'"):
        read_mesh(bytes(p))


def test_triangulate_polygons_rejects_deeper_arrays():
    with pytest.raises(MeshError, match=r"must be \(p, k\) or a list of index lists"):
        triangulate_polygons(np.zeros((2, 3, 3), dtype=int))


@pytest.mark.parametrize("fmt", ["obj", "off"])
def test_binary_data_in_a_text_format_is_an_error(tmp_path, fmt):
    p = tmp_path / f"m.{fmt}"
    text = TEXT[fmt].replace("1 0 0", "1 \x00 0", 1)  # on line 3 of every text fixture
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "\x00" in s)
    p.write_bytes(text.encode("ascii"))
    with pytest.raises(FileFormatError, match=rf"m\.{fmt}:{line}: NUL byte at byte \d+"):
        read_mesh(p)
    p.write_bytes(TEXT[fmt].encode("utf-16"))
    with pytest.raises(FileFormatError, match=r"not a text file"):
        read_mesh(p)


def test_nul_bytes_in_stl(tmp_path):
    # near the start a NUL byte means binary (here: a truncated binary file);
    # further on, in a file that began as ASCII, it names the line
    p = tmp_path / "m.stl"
    p.write_bytes(TEXT["stl"].replace("vertex 1 0 0", "vertex 1 \x00 0").encode())
    with pytest.raises(FileFormatError, match=r"m\.stl: byte 84: the file ends inside facet 0"):
        read_mesh(p)
    text = TEXT["stl"].replace("solid a comment", "solid " + "x" * 5000)
    p.write_bytes(text.replace("vertex 1 0 0", "vertex 1 \x00 0").encode())
    with pytest.raises(FileFormatError, match=r"m\.stl:5: NUL byte at byte 5059"):
        read_mesh(p)


@pytest.mark.parametrize("collide", [False, True])
def test_merge_coincident_matches_the_exact_row_sort(monkeypatch, collide):
    """Rows grouped by a hash of their bits give what np.unique's row sort gives
    (first-occurrence order, -0.0 equal to 0.0), also when every hash collides."""
    import ddgkit.io._common as common

    if collide:
        monkeypatch.setattr(common, "_HASH", np.zeros(3, dtype=np.uint64))
    rng = np.random.default_rng(2)
    for _ in range(50):
        n = int(rng.integers(1, 80))
        V = rng.integers(-2, 3, size=(n, 3)).astype(float)
        V[V == 0] = np.where(rng.random(int((V == 0).sum())) < 0.5, 0.0, -0.0)
        F = rng.integers(0, n, size=(int(rng.integers(0, 30)), 3))
        _, first, inverse = np.unique(V, axis=0, return_index=True, return_inverse=True)
        order = np.argsort(first, kind="stable")
        rank = np.empty_like(order)
        rank[order] = np.arange(order.size)
        V2, F2 = common.merge_coincident(V, F)
        np.testing.assert_array_equal(V2, V[first[order]])
        np.testing.assert_array_equal(F2, rank[inverse.reshape(-1)][F])
        assert F2.dtype == np.int64
        # every merged row is one of the input's, in order of first appearance
        assert (np.diff([int(np.flatnonzero((V == v).all(axis=1))[0]) for v in V2]) > 0).all()
