"""Tests for ddgkit.io.ply (SCOPE S1)."""

import struct

import numpy as np
import pytest

from ddgkit.errors import FileFormatError, MeshError
from ddgkit.io import read_ply, triangulate_polygons, write_ply
from ddgkit.shapes import icosphere

TRI_V = [[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]
SQUARE_V = [[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]

#: PLY type name -> struct code
CODES = {"char": "b", "uchar": "B", "short": "h", "ushort": "H", "int": "i", "uint": "I",
         "float": "f", "double": "d", "int8": "b", "uint8": "B", "int16": "h", "uint16": "H",
         "int32": "i", "uint32": "I", "float32": "f", "float64": "d"}
ORDER = {"binary_little_endian": "<", "binary_big_endian": ">"}


def header(fmt, *lines):
    return (f"ply\nformat {fmt} 1.0\n" + "".join(x + "\n" for x in lines)
            + "end_header\n").encode("ascii")


def pack(fmt, types, values):
    """Binary body of rows: types and values are flat lists in file order."""
    return struct.pack(ORDER[fmt] + "".join(CODES[t] for t in types), *values)


def put(tmp_path, data, name="m.ply"):
    p = tmp_path / name
    p.write_bytes(data)
    return p


def triangle_file(fmt, ctype="uchar", itype="int", name="vertex_indices"):
    head = header(fmt, "comment made by hand", "obj_info nothing", "element vertex 3",
                  "property float x", "property float y", "property float z",
                  "element face 1", f"property list {ctype} {itype} {name}")
    if fmt == "ascii":
        return head + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
    body = pack(fmt, ["float"] * 9, np.ravel(TRI_V).tolist())
    return head + body + pack(fmt, [ctype] + [itype] * 3, [3, 0, 1, 2])


def check_triangle(V, F):
    np.testing.assert_array_equal(V, TRI_V)
    np.testing.assert_array_equal(F, [[0, 1, 2]])
    assert V.dtype == np.float64 and F.dtype == np.int64


FORMATS = ["ascii", "binary_little_endian", "binary_big_endian"]


# -- by hand -----------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("ctype", ["uchar", "uint8", "char", "ushort", "int", "uint32"])
def test_count_types(tmp_path, fmt, ctype):
    check_triangle(*read_ply(put(tmp_path, triangle_file(fmt, ctype=ctype))))


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("itype", ["int", "uint", "short", "ushort", "uchar", "char",
                                   "int32", "uint32", "int16", "uint8", "float", "double"])
def test_index_types(tmp_path, fmt, itype):
    check_triangle(*read_ply(put(tmp_path, triangle_file(fmt, itype=itype))))


@pytest.mark.parametrize("fmt", FORMATS)
def test_vertex_index_spelling(tmp_path, fmt):
    check_triangle(*read_ply(put(tmp_path, triangle_file(fmt, name="vertex_index"))))


def test_big_endian_uchar_counts_int_indices(tmp_path):
    # written out byte by byte: a big-endian int 2 is 00 00 00 02
    head = header("binary_big_endian", "element vertex 3", "property double x",
                  "property double y", "property double z", "element face 1",
                  "property list uchar int vertex_indices")
    body = b"".join(struct.pack(">ddd", *v) for v in TRI_V)
    body += b"\x03" + b"\x00\x00\x00\x02" + b"\x00\x00\x00\x00" + b"\x00\x00\x00\x01"
    V, F = read_ply(put(tmp_path, head + body))
    np.testing.assert_array_equal(V, TRI_V)
    np.testing.assert_array_equal(F, [[2, 0, 1]])


@pytest.mark.parametrize("fmt", FORMATS)
def test_any_vertex_layout(tmp_path, fmt):
    # x, y, z are found by name among properties of mixed types, including a list
    head = header(fmt, "element vertex 3", "property uchar red", "property double z",
                  "property list uchar float weights", "property short id",
                  "property float y", "property float x", "property int16 flag",
                  "element face 1", "property uchar flags",
                  "property list uchar uint vertex_indices", "property float quality")
    rows = [(9, 0.0, [0.5], 1, 0.0, 0.0, 7), (8, 0.0, [], 2, 0.0, 1.0, 7),
            (7, 0.0, [1, 2, 3], 3, 1.0, 0.0, 7)]
    if fmt == "ascii":
        body = "".join(f"{r} {z} {len(w)} {' '.join(map(str, w))} {i} {y} {x} {f}\n"
                       for r, z, w, i, y, x, f in rows) + "5 3 0 1 2 0.25\n"
        data = head + body.encode()
    else:
        body = b"".join(
            pack(fmt, ["uchar", "double", "uchar"] + ["float"] * len(w)
                 + ["short", "float", "float", "int16"], [r, z, len(w), *w, i, y, x, f])
            for r, z, w, i, y, x, f in rows)
        body += pack(fmt, ["uchar", "uchar", "uint", "uint", "uint", "float"],
                     [5, 3, 0, 1, 2, 0.25])
        data = head + body
    check_triangle(*read_ply(put(tmp_path, data)))


@pytest.mark.parametrize("fmt", FORMATS)
def test_other_elements_are_skipped(tmp_path, fmt):
    head = header(fmt, "element material 2", "property list uchar float coeffs",
                  "property uchar id", "element vertex 3", "property float x",
                  "property float y", "property float z", "element edge 2",
                  "property int vertex1", "property int vertex2", "element face 1",
                  "property list uchar int vertex_indices", "element extra 1",
                  "property list ushort double payload", "property list int char name")
    if fmt == "ascii":
        body = (b"2 0.5 0.25 1\n0 2\n0 0 0\n1 0 0\n0 1 0\n0 1\n1 2\n3 0 1 2\n"
                b"3 1.5 2.5 3.5 2 65 66\n")
    else:
        body = (pack(fmt, ["uchar", "float", "float", "uchar"], [2, 0.5, 0.25, 1])
                + pack(fmt, ["uchar", "uchar"], [0, 2])
                + pack(fmt, ["float"] * 9, np.ravel(TRI_V).tolist())
                + pack(fmt, ["int"] * 4, [0, 1, 1, 2])
                + pack(fmt, ["uchar", "int", "int", "int"], [3, 0, 1, 2])
                + pack(fmt, ["ushort", "double", "double", "double", "int", "char", "char"],
                       [3, 1.5, 2.5, 3.5, 2, 65, 66]))
    check_triangle(*read_ply(put(tmp_path, head + body)))


def test_header_quirks(tmp_path):
    # CRLF header over a binary body, a comment that mentions end_header,
    # and a BOM; a body byte 0x0A right after the header must stay data
    data = triangle_file("binary_little_endian").replace(b"comment made by hand",
                                                         b"comment end_header is below")
    data = data.replace(b"\n", b"\r\n", data.count(b"\n", 0, data.index(b"end_header") + 11))
    check_triangle(*read_ply(put(tmp_path, data)))
    head = header("binary_little_endian", "element vertex 3", "property uchar red",
                  "property float x", "property float y", "property float z")
    body = b"".join(b"\x0a" + struct.pack("<fff", *v) for v in TRI_V)
    V, F = read_ply(put(tmp_path, b"\xef\xbb\xbf" + head + body))
    np.testing.assert_array_equal(V, TRI_V)
    assert F.shape == (0, 3)


# -- polygons, mixed rows and strips -------------------------------------------------------


def polygon_file(fmt, faces, ctype="uchar", itype="int"):
    k = 1 + max(max(f) for f in faces)
    V = np.column_stack([np.arange(k), np.arange(k) ** 2 % 7, np.zeros(k)]).astype(float)
    head = header(fmt, f"element vertex {k}", "property double x", "property double y",
                  "property double z", f"element face {len(faces)}",
                  f"property list {ctype} {itype} vertex_indices")
    if fmt == "ascii":
        body = "".join(f"{a} {b} {c}\n" for a, b, c in V.tolist())
        body += "".join(f"{len(f)} {' '.join(map(str, f))}\n" for f in faces)
        return V, head + body.encode()
    body = pack(fmt, ["double"] * V.size, V.ravel().tolist())
    body += b"".join(pack(fmt, [ctype] + [itype] * len(f), [len(f), *f]) for f in faces)
    return V, head + body


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("pattern", ["sorted", "interleaved"])
def test_mixed_triangles_and_polygons(tmp_path, fmt, pattern, rng):
    # "interleaved" changes the row size hundreds of times, so the binary reader
    # leaves its block-guessing path for its row-by-row path
    sizes = [3] * 300 + [4] * 200 + [5] * 50
    if pattern == "interleaved":
        sizes = rng.permutation(sizes).tolist()
    faces = [rng.choice(40, size=k, replace=False).tolist() for k in sizes]
    V, data = polygon_file(fmt, faces)
    p = put(tmp_path, data)
    with pytest.raises(FileFormatError, match="triangulate=True") as info:
        read_ply(p)
    assert info.value.face == next(i for i, f in enumerate(faces) if len(f) != 3)
    V2, F2 = read_ply(p, triangulate=True)
    np.testing.assert_array_equal(V2, V)
    # the reader hands the polygons it parsed, with the positions, to the triangulation
    np.testing.assert_array_equal(F2, triangulate_polygons(faces, V=V))


def strip_file(fmt, strips, itype="int"):
    # vertices of a 2 x 5 grid: top row t_i = (i, 1), bottom row b_i = (i, 0)
    V = [[i, 1.0, 0.0] for i in range(5)] + [[i, 0.0, 0.0] for i in range(5)]
    head = header(fmt, "element vertex 10", "property float x", "property float y",
                  "property float z", f"element tristrips {len(strips)}",
                  f"property list int {itype} vertex_indices")
    if fmt == "ascii":
        body = "".join(f"{a} {b} {c}\n" for a, b, c in V)
        body += "".join(f"{len(s)} {' '.join(map(str, s))}\n" for s in strips)
        return head + body.encode()
    body = pack(fmt, ["float"] * 30, np.ravel(V).tolist())
    body += b"".join(pack(fmt, ["int"] + [itype] * len(s), [len(s), *s]) for s in strips)
    return head + body


@pytest.mark.parametrize("fmt", FORMATS)
def test_triangle_strips(tmp_path, fmt):
    # t0 b0 t1 b1 ... alternates orientation; decoded correctly every triangle
    # faces +z. "-1" restarts a strip; a row is a strip of its own.
    strip = [0, 5, 1, 6, 2, 7, -1, 2, 7, 3, 8]
    V, F = read_ply(put(tmp_path, strip_file(fmt, [strip, [3, 8, 4, 9]])))
    np.testing.assert_array_equal(
        F, [[0, 5, 1], [1, 5, 6], [1, 6, 2], [2, 6, 7], [2, 7, 3], [3, 7, 8], [3, 8, 4],
            [4, 8, 9]])
    P = V[F]
    normals = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    assert np.all(normals[:, 2] > 0)


@pytest.mark.parametrize("fmt", ["binary_little_endian", "binary_big_endian"])
def test_triangle_strips_unsigned_restart_and_degenerates(tmp_path, fmt):
    # 0xFFFFFFFF is -1 written as uint; repeating 6 makes three zero-area
    # "stitch" triangles, which are dropped, and keeps the orientation
    strip = [0, 5, 1, 6, 6, 6, 2, 7, 0xFFFFFFFF, 3, 8, 4]
    _, F = read_ply(put(tmp_path, strip_file(fmt, [strip], itype="uint")))
    np.testing.assert_array_equal(F, [[0, 5, 1], [1, 5, 6], [2, 6, 7], [3, 8, 4]])


def test_faces_and_strips_together(tmp_path):
    data = strip_file("ascii", [[0, 5, 1]]).replace(
        b"element tristrips", b"element face 1\nproperty list uchar int vertex_indices\n"
        b"element tristrips").replace(b"3 0 5 1\n", b"3 6 2 7\n3 0 5 1\n")
    _, F = read_ply(put(tmp_path, data))
    np.testing.assert_array_equal(F, [[6, 2, 7], [0, 5, 1]])


# -- round trips ----------------------------------------------------------------------------


@pytest.mark.parametrize("binary", [True, False])
def test_round_trip_is_exact(tmp_path, binary):
    V, F = icosphere(1.0, 2)
    V = V / 3.0
    write_ply(tmp_path / "rt.ply", V, F, binary=binary)
    head = (tmp_path / "rt.ply").read_bytes()[:40]
    assert head.startswith(b"ply\nformat " + (b"binary_little_endian" if binary else b"ascii"))
    V2, F2 = read_ply(tmp_path / "rt.ply")
    assert np.array_equal(V, V2) and np.array_equal(F, F2)


def test_writer_validates(tmp_path):
    with pytest.raises(MeshError, match="face 0 refers to vertex 5"):
        write_ply(tmp_path / "x.ply", TRI_V, [[0, 1, 5]])


# -- errors ---------------------------------------------------------------------------------


def ascii_with(*lines, body="0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"):
    return header("ascii", *lines) + body.encode("latin-1")


STD = ("element vertex 3", "property float x", "property float y", "property float z",
       "element face 1", "property list uchar int vertex_indices")


@pytest.mark.parametrize(
    "data, pattern",
    [
        (b"plyx\n", r"m\.ply:1: not a PLY file"),
        (b"OFF\n3 1 0\n", r"m\.ply:1: not a PLY file"),
        (b"ply\nformat ascii 1.0\nelement vertex 0\n", r"m\.ply:4: the header has no 'end_h"),
        (b"ply\nformat text 1.0\nend_header\n", r"m\.ply:2: unknown PLY format"),
        (b"ply\nend_header\n", r"m\.ply:2: the header has no 'format' line"),
        (ascii_with("element vertex three"), r"m\.ply:3: expected 'element <name> <count>'"),
        (ascii_with("property float x"), r"m\.ply:3: a property comes before any element"),
        (ascii_with("element vertex 3", "property real x"), r"m\.ply:4: unknown property type"),
        (ascii_with("element vertex 3", "property list float int x"),
         r"m\.ply:4: list length type 'float' is not an integer type"),
        (ascii_with("element vertex 3", "property list uchar int"), r"m\.ply:4: expected 'prop"),
        (ascii_with("element vertex 3", "colour red"), r"m\.ply:4: unknown header keyword"),
        (ascii_with("element vertex 3", "property float x", "property float y"),
         r"m\.ply:3: the 'vertex' element has no scalar property 'z'"),
        (ascii_with("element point 3"), r"m\.ply:4: the header declares no 'vertex' element"),
        (ascii_with(*STD[:4], "element face 1", "property list uchar int corners"),
         r"m\.ply:7: the 'face' element has no list property 'vertex_indices'"),
        (ascii_with(*STD[:4], "element face 1", "property int vertex_indices"),
         r"m\.ply:7: the 'face' element has no list"),
        (ascii_with("element vertex 4000000000000", *STD[1:]),
         r"m\.ply:9: the header declares 4000000000000 'vertex' rows"),
        (ascii_with(*STD, body="0 0 0\n1 0\n0 1 0\n3 0 1 2\n"),
         r"m\.ply:11: 'vertex' row 1 has 2 values; property 'z' is missing"),
        (ascii_with(*STD, body="0 0 0\n1 0 0 5\n0 1 0\n3 0 1 2\n"),
         r"m\.ply:11: 'vertex' row 1 has 4 values; the header declares 3"),
        (ascii_with(*STD, body="0 0 0\n1 0 0\n0 1 0\n3 0 1 2 3\n"),
         r"m\.ply:13: 'face' row 0 has 5 values; the header declares 4"),
        (ascii_with(*STD, body="0 0 0\n1 0 0\n0 1 0\n3 0 1\n"),
         r"m\.ply:13: 'face' row 0 has 3 values; the header declares 4"),
        (ascii_with(*STD, body="0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n"),
         r"m\.ply:13: list length -3\.0 of 'vertex_indices' is not a non-negative integer"),
        (ascii_with(*STD, body="0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n\n3 0 1 2\n"),
         r"m\.ply:15: unexpected data after the last element"),
        (ascii_with(*STD, body="0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n"),
         r"m\.ply:11: 'vertex' value 'x' is not a number"),
        (ascii_with(*STD, body="0 0 0\n1 0 0\n0 1 nan\n3 0 1 2\n"),
         r"m\.ply:12: vertex 2 has a non-finite coordinate"),
        (ascii_with(*STD, body="0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
         r"m\.ply:13: face 0 refers to vertex 3, but the file has 3 vertices"),
        (ascii_with(*STD, body="0 0 0\n1 0 0\n0 1 0\n3 0 1 1.5\n"),
         r"m\.ply:13: vertex index 1\.5 is not a whole number"),
        (ascii_with(*STD, body="0 0 0\n1 0 0\n0 1 0\n2 0 1\n"), r"m\.ply:13: face 0 has 2 corn"),
        (ascii_with(*STD, body="0 0 0\n1 0 0\n0 1 0\n4 0 1 2 1\n"),
         r"m\.ply:13: face 0 has 4 corners.*triangulate=True"),
    ],
)
def test_errors_name_the_line(tmp_path, data, pattern):
    with pytest.raises(FileFormatError, match=pattern) as info:
        read_ply(put(tmp_path, data))
    assert info.value.line == int(pattern.split(":")[1])
    assert info.value.path == str(tmp_path / "m.ply")


def binary_std(fmt="binary_little_endian", faces=((3, 0, 1, 2),), verts=TRI_V, ctype="uchar",
               nv=None, nf=None):
    head = header(fmt, f"element vertex {len(verts) if nv is None else nv}", *STD[1:4],
                  f"element face {len(faces) if nf is None else nf}",
                  f"property list {ctype} int vertex_indices")
    body = pack(fmt, ["float"] * (3 * len(verts)), np.ravel(verts).tolist())
    body += b"".join(pack(fmt, [ctype] + ["int"] * (len(f) - 1), list(f)) for f in faces)
    return head, body


@pytest.mark.parametrize(
    "kwargs, extra, pattern, where",
    [
        (dict(nv=10**12), b"", r"the header declares 1000000000000 'vertex' rows .*need at", 0),
        (dict(nf=2**31), b"", r"the header declares 2147483648 'face' rows", 0),
        (dict(faces=((3, 0, 1, 3),)), b"", r"face 0 refers to vertex 3", 36),
        (dict(faces=((3, 0, 1, 2),), verts=[[0, 0, 0], [1, np.inf, 0], [0, 1, 0]]), b"",
         r"vertex 1 has a non-finite coordinate", 12),
        (dict(faces=((-2, 0, 1),), ctype="char"), b"",
         r"'face' row 0: list 'vertex_indices' has negative length -2", 36),
        (dict(), b"\x00\x01", r"2 unexpected bytes after the last element", 49),
        (dict(faces=((3, 0, 1, 2), (200, 0, 1, 2))), b"", r"the file ends inside 'face' row 1", 49),
    ],
)
def test_binary_errors_name_the_byte(tmp_path, kwargs, extra, pattern, where):
    head, body = binary_std(**kwargs)
    with pytest.raises(FileFormatError, match=r"m\.ply: byte \d+: " + pattern) as info:
        read_ply(put(tmp_path, head + body + extra))
    assert info.value.offset == len(head) + where
    assert info.value.line is None


def test_trailing_whitespace_after_binary_body_is_accepted(tmp_path):
    head, body = binary_std()
    check_triangle(*read_ply(put(tmp_path, head + body + b"\n")))


@pytest.mark.parametrize("fmt", ["binary_little_endian", "binary_big_endian"])
def test_truncated_binary_files_fail_cleanly(tmp_path, fmt):
    faces = [(3, 0, 1, 2), (4, 0, 1, 2, 3), (3, 1, 2, 3)]
    head, body = binary_std(fmt, faces=faces, verts=SQUARE_V)
    full = head + body
    assert read_ply(put(tmp_path, full), triangulate=True)[1].shape == (4, 3)
    for cut in range(len(head), len(full)):
        with pytest.raises(FileFormatError, match=r"m\.ply: byte \d+: ") as info:
            read_ply(put(tmp_path, full[:cut]), triangulate=True)
        assert len(head) <= info.value.offset <= cut
    for cut in (0, 5, len(head) // 2, len(head) - 3):
        with pytest.raises(FileFormatError, match=r"m\.ply:\d+: "):
            read_ply(put(tmp_path, full[:cut]))


def test_merge_vertices_and_header_edge_cases(tmp_path):
    data = triangle_file("ascii").replace(b"element vertex 3", b"element vertex 4").replace(
        b"0 1 0\n3 0 1 2", b"0 1 0\n1 0 0\n3 0 3 2")
    V, F = read_ply(put(tmp_path, data), merge_vertices=True)
    check_triangle(V, F)
    # spaces after end_header, and a file that ends right after it
    head = header("ascii", "element vertex 0", *STD[1:4]).replace(b"end_header\n", b"end_header")
    V, F = read_ply(put(tmp_path, head))
    assert V.shape == (0, 3) and F.shape == (0, 3)
    data = triangle_file("binary_little_endian").replace(b"end_header\n", b"end_header  \n")
    check_triangle(*read_ply(put(tmp_path, data)))


def test_strip_and_float_index_errors(tmp_path):
    with pytest.raises(FileFormatError, match=r"m\.ply:21: triangle strip 1 refers to vertex 10"):
        read_ply(put(tmp_path, strip_file("ascii", [[0, 5, 1], [1, 10, 2]])))
    head, body = binary_std()
    data = head.replace(b"uchar int", b"uchar float") + body[:-12] + struct.pack(
        "<3f", 0, 1.5, 2)
    with pytest.raises(FileFormatError, match=r"m\.ply: byte \d+: vertex index 1\.5 is not a wh"):
        read_ply(put(tmp_path, data))


def test_odd_bytes_in_header_comments_keep_line_numbers(tmp_path):
    data = triangle_file("ascii").replace(b"comment made by hand",
                                          b"comment caf\xe9 \x85 \x0c \x1c done")
    check_triangle(*read_ply(put(tmp_path, data)))
    with pytest.raises(FileFormatError, match=r"m\.ply:14: 'vertex' value 'q' is not"):
        read_ply(put(tmp_path, data.replace(b"0 1 0\n3", b"0 1 q\n3")))


def test_duplicate_property_name_is_refused(tmp_path):
    data = header("ascii", "element vertex 3", "property float x", "property float y",
                  "property float x", "element face 1",
                  "property list uchar int vertex_indices") + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
    p = put(tmp_path, data)
    with pytest.raises(FileFormatError, match=rf"{p}:6: .*'vertex'.*'x' twice") as info:
        read_ply(p)
    assert info.value.line == 6


def test_header_with_too_many_declarations_is_refused(tmp_path):
    from ddgkit.io.ply import MAX_HEADER_DECLARATIONS

    lines = ["element vertex 3", "property float x", "property float y", "property float z"]
    lines += ["element e 0"] * MAX_HEADER_DECLARATIONS
    p = put(tmp_path, header("ascii", *lines) + b"0 0 0\n1 0 0\n0 1 0\n")
    with pytest.raises(FileFormatError, match=r"more than 10000") as info:
        read_ply(p)
    assert info.value.line == MAX_HEADER_DECLARATIONS + 2
    # comments do not count
    lines = ["comment x"] * 20_000 + lines[:4] + ["element face 0",
                                                  "property list uchar int vertex_indices"]
    V, F = read_ply(put(tmp_path, header("ascii", *lines) + b"0 0 0\n1 0 0\n0 1 0\n", "c.ply"))
    assert V.shape == (3, 3) and F.shape == (0, 3)


@pytest.mark.parametrize("count", ["18446744073709551616", "9223372036854775807", "5"])
@pytest.mark.parametrize("triangulate", [False, True])
def test_list_length_longer_than_the_row(tmp_path, count, triangulate):
    data = header("ascii", "element vertex 3", "property float x", "property float y",
                  "property float z", "element face 1",
                  "property list uint int vertex_indices")
    p = put(tmp_path, data + f"0 0 0\n1 0 0\n0 1 0\n{count} 0 1 2\n".encode())
    with pytest.raises(FileFormatError, match=rf"{p}:13: list length .* exceeds the 3 values"):
        read_ply(p, triangulate=triangulate)


@pytest.mark.parametrize("order", ["<", ">"])
@pytest.mark.parametrize("count_type", [("uchar", "u1"), ("char", "i1"), ("ushort", "u2"),
                                        ("int", "i4")])
def test_binary_rows_of_mixed_shapes(tmp_path, order, count_type):
    """Triangles and quads alternating row by row (every row a new layout), with a
    scalar after the list: located by the compiled row walk, gathered a block at a time."""
    name, code = count_type
    rng = np.random.default_rng(3)
    n, m = 50, 3001
    V = rng.standard_normal((n, 3))
    k = np.where(np.arange(m) % 2 == 0, 3, 4)
    idx = [rng.choice(n, size=c, replace=False) for c in k]
    body = V.astype(order + "f8").tobytes()
    for c, ix in zip(k, idx, strict=True):
        body += (np.array([c], order + code).tobytes() + ix.astype(order + "i4").tobytes()
                 + np.array([7], order + "u2").tobytes())
    fmt = "binary_little_endian" if order == "<" else "binary_big_endian"
    head = (f"ply\nformat {fmt} 1.0\nelement vertex {n}\nproperty double x\n"
            f"property double y\nproperty double z\nelement face {m}\n"
            f"property list {name} int vertex_indices\nproperty ushort flags\nend_header\n")
    p = tmp_path / "mixed.ply"
    p.write_bytes(head.encode() + body)
    V2, F2 = read_ply(p, triangulate=True)
    np.testing.assert_array_equal(V2, V)
    # the same polygons as ASCII: the same triangles (whatever the triangulation)
    ascii_head = head.replace(fmt, "ascii")
    rows = "".join(f"{r!r} {s!r} {t!r}\n" for r, s, t in V.tolist())
    rows += "".join(f"{len(ix)} {' '.join(map(str, ix))} 7\n" for ix in idx)
    (tmp_path / "mixed_ascii.ply").write_text(ascii_head + rows)
    V3, F3 = read_ply(tmp_path / "mixed_ascii.ply", triangulate=True)
    np.testing.assert_array_equal(V3, V)
    np.testing.assert_array_equal(F2, F3)
    assert F2.shape == (int((k - 2).sum()), 3)
    with pytest.raises(FileFormatError, match=r"face 1 has 4 corners"):
        read_ply(p)
    p.write_bytes(head.encode() + body[:-5])
    with pytest.raises(FileFormatError, match=rf"the file ends inside 'face' row {m - 1} of {m}"):
        read_ply(p, triangulate=True)


@pytest.mark.parametrize("odd_row", [0, 1, 1999, None])
def test_binary_uniform_rows_are_read_without_the_row_walk(tmp_path, odd_row):
    """Faces of one shape are located from row 0's size alone (every count checked on
    one strided view); one row of another shape anywhere sends the reader back to the
    row walk, with the same triangles as the ASCII file."""
    rng = np.random.default_rng(5)
    n, m = 40, 2000
    V = rng.standard_normal((n, 3))
    idx = [rng.choice(n, size=4 if r == odd_row else 3, replace=False) for r in range(m)]
    body = V.astype("<f4").tobytes()
    for ix in idx:
        body += (np.array([len(ix)], "u1").tobytes() + ix.astype("<i4").tobytes()
                 + np.array([9], "<u2").tobytes())
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face {m}\n"
            "property list uchar int vertex_indices\nproperty ushort flags\nend_header\n")
    p = tmp_path / "u.ply"
    p.write_bytes(head.encode() + body)
    V2, F2 = read_ply(p, triangulate=True)
    np.testing.assert_array_equal(V2, V.astype(np.float32))
    rows = "".join(f"{len(ix)} {' '.join(map(str, ix))} 9\n" for ix in idx)
    verts = "".join(f"{r!r} {s!r} {t!r}\n" for r, s, t in V.astype(np.float32).tolist())
    (tmp_path / "u_ascii.ply").write_text(head.replace("binary_little_endian", "ascii")
                                          + verts + rows)
    V3, F3 = read_ply(tmp_path / "u_ascii.ply", triangulate=True)
    np.testing.assert_array_equal(F2, F3)
    assert F2.dtype == np.int64 and F2.flags.c_contiguous
    if odd_row is None:
        np.testing.assert_array_equal(F2, np.array(idx))
    # a body one byte short is a truncated file, whatever the rows' shapes
    p.write_bytes(head.encode() + body[:-1])
    with pytest.raises(FileFormatError, match="the file ends inside 'face' row 1999"):
        read_ply(p, triangulate=True)


@pytest.mark.parametrize("bad", [None, -3, 41])
@pytest.mark.parametrize("itype", [("int", "i4"), ("ushort", "u2"), ("uint", "u4")])
def test_binary_uniform_faces_over_several_blocks(tmp_path, bad, itype):
    """Faces of one shape are copied, bounded and widened a block of rows at a time
    (about 2^19 bytes each): an index out of range in a later block, negative or too
    large, is found and named like one in the first."""
    name, code = itype
    rng = np.random.default_rng(8)
    n, m, r = 40, 100_003, 99_000
    V = rng.standard_normal((n, 3)).astype("<f4")
    F = rng.integers(0, n, (m, 3))
    if bad is not None:
        F[r, 1] = bad
    rows = np.zeros(m, [("k", "u1"), ("i", "<" + code, (3,))])
    rows["k"] = 3
    rows["i"] = F.astype(np.int64).astype("<" + code) if code[0] == "u" else F
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face {m}\n"
            f"property list uchar {name} vertex_indices\nend_header\n").encode()
    p = put(tmp_path, head + V.tobytes() + rows.tobytes())
    if bad is None:
        V2, F2 = read_ply(p)
        np.testing.assert_array_equal(V2, V)
        np.testing.assert_array_equal(F2, F)
        assert F2.dtype == np.int64 and F2.flags.c_contiguous
        return
    shown = bad if bad >= 0 or code[0] == "i" else int(np.array(bad).astype("<" + code))
    if code == "u4" and bad == -3:  # 2^32 - 3 is no restart: an index too large
        shown = 2**32 - 3
    with pytest.raises(FileFormatError, match=rf"face {r} refers to vertex {shown}, but the "
                       rf"file has {n} vertices") as info:
        read_ply(p)
    assert info.value.offset == len(head) + 12 * n + rows.dtype.itemsize * r


@pytest.mark.parametrize("element", ["face", "tristrips"])
def test_binary_rows_of_empty_lists(tmp_path, element):
    """Rows of one shape whose lists are all empty: faces are refused by name, strips
    give no triangles."""
    head = header("binary_little_endian", "element vertex 3", "property float x",
                  "property float y", "property float z", f"element {element} 2",
                  "property list uchar int vertex_indices")
    p = put(tmp_path, head + pack("binary_little_endian", ["float"] * 9,
                                  np.ravel(TRI_V).tolist()) + b"\x00\x00")
    if element == "face":
        with pytest.raises(FileFormatError, match="face 0 has 0 corners"):
            read_ply(p)
    else:
        V, F = read_ply(p)
        assert F.shape == (0, 3) and F.dtype == np.int64
