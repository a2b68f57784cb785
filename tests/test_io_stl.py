"""Tests for ddgkit.io.stl (SCOPE S1)."""

import struct

import numpy as np
import pytest

from ddgkit.errors import FileFormatError
from ddgkit.io import read_stl, write_stl
from ddgkit.shapes import icosphere

SQUARE_V = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
SQUARE_F = np.array([[0, 1, 2], [0, 2, 3]])

ASCII = """solid square
  facet normal 0 0 1
    outer loop
      vertex 0 0 0
      vertex 1 0 0
      vertex 1 1 0
    endloop
  endfacet
  facet normal 0 0 1
    outer loop
      vertex 0 0 0
      vertex 1 1 0
      vertex 0 1 0
    endloop
  endfacet
endsolid square
"""


def put(tmp_path, data, name="m.stl"):
    p = tmp_path / name
    p.write_bytes(data.encode("latin-1") if isinstance(data, str) else data)
    return p


def binary(tris, header=b"", count=None):
    out = header.ljust(80, b"\0") + struct.pack("<I", len(tris) if count is None else count)
    for t in tris:
        out += struct.pack("<3f", 0, 0, 1) + struct.pack("<9f", *np.ravel(t)) + b"\0\0"
    return out


# -- by hand ------------------------------------------------------------------------------


def test_ascii_gives_three_vertices_per_facet(tmp_path):
    V, F = read_stl(put(tmp_path, ASCII))
    np.testing.assert_array_equal(V, SQUARE_V[SQUARE_F].reshape(-1, 3))
    np.testing.assert_array_equal(F, [[0, 1, 2], [3, 4, 5]])
    assert V.dtype == np.float64 and F.dtype == np.int64


def test_merge_vertices_recovers_the_shared_corners(tmp_path):
    V, F = read_stl(put(tmp_path, ASCII), merge_vertices=True)
    np.testing.assert_array_equal(V, SQUARE_V)
    np.testing.assert_array_equal(F, SQUARE_F)


def test_merge_is_exact_not_approximate(tmp_path):
    src = ASCII.replace("vertex 1 1 0\n      vertex 0 1 0", "vertex 1 1.0000000000000002 0\n"
                        "      vertex 0 1 0")
    V, _ = read_stl(put(tmp_path, src), merge_vertices=True)
    assert V.shape == (5, 3)


@pytest.mark.parametrize("header", [b"", b"solid but really binary", b"  SOLID x"])
def test_binary_even_with_a_solid_header(tmp_path, header):
    V, F = read_stl(put(tmp_path, binary(SQUARE_V[SQUARE_F], header)), merge_vertices=True)
    np.testing.assert_array_equal(V, SQUARE_V)
    np.testing.assert_array_equal(F, SQUARE_F)


def test_multiple_solids_and_loose_spacing(tmp_path):
    one, two = ASCII.split("  facet normal 0 0 1\n", 2)[1:]
    src = ("SOLID a\n\tfacet normal 0 0 1\n" + one + "endsolid a\n\n"
           "solid b\nfacet normal 0 0 1\n" + two.replace("      vertex", "vertex\t"))
    V, F = read_stl(put(tmp_path, src), merge_vertices=True)
    np.testing.assert_array_equal(V, SQUARE_V)
    np.testing.assert_array_equal(F, SQUARE_F)


def test_empty_solids(tmp_path):
    V, F = read_stl(put(tmp_path, "solid\nendsolid\n"))
    assert V.shape == (0, 3) and F.shape == (0, 3)
    V, F = read_stl(put(tmp_path, binary([])))
    assert V.shape == (0, 3) and F.shape == (0, 3)


# -- round trips -----------------------------------------------------------------------------


def test_ascii_round_trip_is_exact(tmp_path):
    V, F = icosphere(1.0, 1)
    V = V / 7.0
    write_stl(tmp_path / "rt.stl", V, F, binary=False)
    assert (tmp_path / "rt.stl").read_bytes().startswith(b"solid ddgkit\n")
    V2, F2 = read_stl(tmp_path / "rt.stl")
    assert np.array_equal(V2[F2], V[F])
    V3, F3 = read_stl(tmp_path / "rt.stl", merge_vertices=True)
    assert np.array_equal(V3[F3], V[F]) and V3.shape == V.shape


def test_binary_round_trip_is_exact_in_float32(tmp_path):
    V, F = icosphere(1.0, 1)
    V32 = V.astype(np.float32).astype(np.float64)
    write_stl(tmp_path / "rt.stl", V, F)
    data = (tmp_path / "rt.stl").read_bytes()
    assert len(data) == 84 + 50 * len(F) and not data.startswith(b"solid")
    V2, F2 = read_stl(tmp_path / "rt.stl")
    assert np.array_equal(V2[F2], V32[F])
    # the stored normals are the unit face normals, pointing outward here
    rec = np.frombuffer(data[84:], dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    np.testing.assert_allclose(np.linalg.norm(rec["n"], axis=1), 1, rtol=1e-6)
    assert np.all(np.einsum("ij,ij->i", rec["n"], rec["v"].mean(axis=1)) > 0)


def test_zero_area_facets_get_a_zero_normal(tmp_path):
    write_stl(tmp_path / "z.stl", [[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]], binary=False)
    assert "facet normal 0.0 0.0 0.0" in (tmp_path / "z.stl").read_text()


# -- errors ------------------------------------------------------------------------------------


def lines_replaced(line_no, new):
    lines = ASCII.splitlines(keepends=True)
    lines[line_no - 1] = new
    return "".join(lines)


@pytest.mark.parametrize(
    "src, pattern",
    [
        (lines_replaced(1, "solidx\n"), r"m\.stl:1: expected 'solid', found 'solidx'"),
        (lines_replaced(3, "    outer\n").replace("outer\n", "outerloop\n"),
         r"m\.stl:3: expected 'outer', found 'outerloop'"),
        (lines_replaced(6, "    endloop\n"), r"m\.stl:6: expected 'vertex', found 'endloop'"),
        (lines_replaced(8, "  endfacet extra\n  facet\n"), r"m\.stl:10: expected 'outer'"),
        (lines_replaced(5, "      vertex 1 0\n"), r"m\.stl:5: a 'vertex' line needs 3 coord"),
        (lines_replaced(5, "      vertex 1 0 0 0\n"), r"m\.stl:5: a 'vertex' line needs 3"),
        (lines_replaced(12, "      vertex 1 1 zero\n"), r"m\.stl:12: coordinate 'zero' is not"),
        (lines_replaced(13, "      vertex 0 -inf 0\n"), r"m\.stl:13: facet 1 has a non-finite"),
        (lines_replaced(5, "endsolid\n"), r"m\.stl:5: expected 'vertex', found 'endsolid'"),
        (lines_replaced(9, "endsolid\nendsolid\n"), r"m\.stl:10: expected 'solid', found 'ends"),
        ("".join(ASCII.splitlines(keepends=True)[:-1]), r"m\.stl:15: the file ends without 'ends"),
        ("".join(ASCII.splitlines(keepends=True)[:11]), r"m\.stl:11: the file ends without"),
        ("solid\n", r"m\.stl:1: the file ends without 'endsolid'"),
        ("", r"m\.stl: byte 0: the file ends inside the 84-byte"),
    ],
)
def test_ascii_errors_name_the_line(tmp_path, src, pattern):
    with pytest.raises(FileFormatError, match=pattern) as info:
        read_stl(put(tmp_path, src))
    assert info.value.path == str(tmp_path / "m.stl")


def test_truncated_binary_fails_at_every_length(tmp_path):
    full = binary(SQUARE_V[SQUARE_F])
    for cut in range(len(full)):
        with pytest.raises(FileFormatError, match=r"m\.stl: byte \d+: ") as info:
            read_stl(put(tmp_path, full[:cut]))
        err = info.value
        assert err.line is None and err.offset <= cut
        if cut >= 84:
            whole = (cut - 84) // 50
            assert err.offset == 84 + 50 * whole
            assert f"facet {whole} of the 2" in str(err)


def test_binary_count_bomb_is_rejected_before_allocating(tmp_path):
    data = binary(SQUARE_V[SQUARE_F], count=2**32 - 1)
    with pytest.raises(FileFormatError, match=r"facet 2 of the 4294967295 .*214748364834 bytes"):
        read_stl(put(tmp_path, data))


def test_trailing_bytes_and_non_finite_binary(tmp_path):
    with pytest.raises(FileFormatError, match=r"m\.stl: byte 184: 3 unexpected bytes"):
        read_stl(put(tmp_path, binary(SQUARE_V[SQUARE_F]) + b"abc"))
    tris = SQUARE_V[SQUARE_F].copy()
    tris[1, 2, 0] = np.nan
    with pytest.raises(FileFormatError, match=r"m\.stl: byte 170: facet 1 has a non-finite") as e:
        read_stl(put(tmp_path, binary(tris)))
    assert e.value.face == 1 and e.value.offset == 84 + 50 + 12 + 24


def test_binary_writer_refuses_coordinates_beyond_float32(tmp_path):
    from ddgkit.errors import MeshError

    V = [[0, 0, 0], [1e39, 0, 0], [0, 1, 0], [1e300, 0, 0]]  # row 3 is unused
    with pytest.raises(MeshError, match=r"`V` row 1 .*outside the float32 range"):
        write_stl(tmp_path / "big.stl", V, [[0, 1, 2]])
    write_stl(tmp_path / "ok.stl", V, [[0, 2, 0]])
    write_stl(tmp_path / "big.stl", V, [[0, 1, 2]], binary=False)
    V2, _ = read_stl(tmp_path / "big.stl")
    assert V2[1, 0] == 1e39
