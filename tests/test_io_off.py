"""Tests for ddgkit.io.off (SCOPE S1)."""

import numpy as np
import pytest

from ddgkit.errors import FileFormatError
from ddgkit.io import read_off, write_off
from ddgkit.shapes import icosphere

TRI_V = [[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]


def put(tmp_path, text, name="m.off"):
    p = tmp_path / name
    p.write_bytes(text.encode("latin-1") if isinstance(text, str) else text)
    return p


def check_triangle(V, F):
    np.testing.assert_array_equal(V, TRI_V)
    np.testing.assert_array_equal(F, [[0, 1, 2]])
    assert V.dtype == np.float64 and F.dtype == np.int64


# -- every Geomview variant, by hand ------------------------------------------------


@pytest.mark.parametrize(
    "src",
    [
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",            # counts on the keyword line
        "OFF\n3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",             # edge count omitted
        "# c\nOFF # c\n\n# c\n3 1 0 # c\n0 0 0\n\n1 0 0 #c\n0 1 0\n# c\n3 0 1 2 # c\n\n",
        "COFF\n3 1 0\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n3 0 1 2\n",
        "COFF\n3 1 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2\n",
        "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n",
        "CNOFF\n3 1 0\n0 0 0 0 0 1 .1 .2 .3 1\n1 0 0 0 0 1 .1 .2 .3 1\n"
        "0 1 0 0 0 1 .1 .2 .3 1\n3 0 1 2\n",
        "STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n",
        "STCNOFF\n3 1 0\n0 0 0 0 0 1 1 1 1 0 0\n1 0 0 0 0 1 1 1 1 1 0\n"
        "0 1 0 0 0 1 1 1 1 0 1\n3 0 1 2\n",
        "4OFF\n3 1 0\n0 0 0 2\n4 0 0 4\n0 0.5 0 0.5\n3 0 1 2\n",   # homogeneous: divide by w
        "nOFF\n3\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",         # dimension line
        "nOFF 3\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "nOFF\n2\n3 1 0\n0 0\n1 0\n0 1\n3 0 1 2\n",                # 2-D gets z = 0
        "4nOFF\n2\n3 1 0\n0 0 1\n2 0 2\n0 3 3\n3 0 1 2\n",
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0 0\n",      # face colour
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0.5 0.5 0.5 1.0\n",
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1\n",            # colour-map index
    ],
)
def test_variants(tmp_path, src):
    check_triangle(*read_off(put(tmp_path, src)))


def test_polygons(tmp_path):
    src = "OFF\n5 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n3 0 1 2\n4 0 1 2 3\n5 1 4 2 3 0\n"
    with pytest.raises(FileFormatError, match=r"m\.off:9: face 1 has 4 corners.*triangulate=True"):
        read_off(put(tmp_path, src))
    _, F = read_off(put(tmp_path, src), triangulate=True)
    # as in test_io_obj: the quad avoids the triangle's edge (0, 2), the pentagon (with a
    # straight corner at vertex 1) is ear-clipped
    np.testing.assert_array_equal(
        F, [[0, 1, 2], [1, 2, 3], [1, 3, 0], [4, 2, 3], [1, 4, 3], [0, 1, 3]])


def test_empty_mesh(tmp_path):
    V, F = read_off(put(tmp_path, "OFF\n0 0 0\n"))
    assert V.shape == (0, 3) and F.shape == (0, 3)


def test_round_trip_is_exact(tmp_path):
    V, F = icosphere(1.0, 2)
    V = V * np.e + 1e-300
    write_off(tmp_path / "rt.off", V, F)
    V2, F2 = read_off(tmp_path / "rt.off")
    assert np.array_equal(V, V2) and np.array_equal(F, F2)


def test_merge_vertices(tmp_path):
    src = "OFF\n4 1 0\n0 0 0\n1 0 0\n0 0 0\n0 1 0\n3 2 1 3\n"
    V, F = read_off(put(tmp_path, src), merge_vertices=True)
    check_triangle(V, F)


# -- errors --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "src, pattern",
    [
        ("", r"m\.off:1: empty file"),
        ("# only a comment\n", r"m\.off:1: empty file"),
        ("\nPLY\n3 1 0\n", r"m\.off:2: expected an OFF header.*'PLY'"),
        ("OFF BINARY\n3 1 0\n", r"m\.off:1: binary OFF is not supported"),
        ("OFF\n", r"m\.off:1: the file ends inside the OFF header"),
        ("OFF\n3 x 0\n", r"m\.off:2: face count 'x' is not a non-negative integer"),
        ("OFF\n-3 1 0\n", r"m\.off:2: vertex count '-3' is not a non-negative integer"),
        ("OFF\n3\n", r"m\.off:2: expected the counts 'vertices faces \[edges\]', found 1"),
        ("OFF\n3 1 0 7\n", r"m\.off:2: expected the counts .*found 4"),
        ("nOFF\n4\n3 1 0\n", r"m\.off:3: vertex dimension 4 is not supported"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n", r"m\.off:2: the header declares 3 vertices and 1 faces, "
         "but only 2 lines follow"),
        ("OFF\n1000000000000 1 0\n0 0 0\n", r"m\.off:2: the header declares 1000000000000 vert"),
        ("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", r"m\.off:4: vertex 1 has 2 values"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n", r"m\.off:7: unexpected data"),
        ("OFF\n3 1 0\n0 0 0\n1 0 y\n0 1 0\n3 0 1 2\n", r"m\.off:4: coordinate 'y' is not a num"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 inf 0\n3 0 1 2\n", r"m\.off:5: vertex 2 has a non-finite"),
        ("4OFF\n3 1 0\n0 0 0 1\n1 0 0 0\n0 1 0 1\n3 0 1 2\n", r"m\.off:4: vertex 1 has homog"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", r"m\.off:6: face 0 has 2 corners"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", r"m\.off:6: face 0 declares 3 corners but"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\nx 0 1 2\n", r"m\.off:6: corner count 'x' is not"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2.0\n", r"m\.off:6: vertex index '2\.0' is not"),
        ("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 3\n",
         r"m\.off:7: face 1 refers to vertex 3, but the file has 3 vertices"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", r"m\.off:6: face 0 refers to vertex -1"),
    ],
)
def test_errors_name_the_line(tmp_path, src, pattern):
    with pytest.raises(FileFormatError, match=pattern) as info:
        read_off(put(tmp_path, src))
    assert info.value.path == str(tmp_path / "m.off")
    assert info.value.line == int(pattern.split(":")[1])


def test_out_of_range_fields(tmp_path):
    with pytest.raises(FileFormatError) as info:
        read_off(put(tmp_path, "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 7 2\n"))
    assert (info.value.face, info.value.vertex, info.value.line) == (1, 7, 7)


@pytest.mark.parametrize("count", ["18446744073709551616", "9223372036854775807", "5"])
@pytest.mark.parametrize("triangulate", [False, True])
def test_corner_count_beyond_the_line(tmp_path, count, triangulate):
    p = put(tmp_path, f"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n{count} 0 1 2\n")
    with pytest.raises(FileFormatError, match=rf"{p}:6: face 0 declares .* corners but lists 3"):
        read_off(p, triangulate=triangulate)


# -- the compiled reader (bodies of 1 MiB or more) reads exactly what the NumPy route reads ------

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from ddgkit.io import off as _off  # noqa: E402


def _read_both(p, **kw):
    """(NumPy route, compiled route) results, or the exception each raised."""
    out = []
    mp = pytest.MonkeyPatch()
    try:
        for threshold in (1 << 62, 0):
            mp.setattr(_off, "_COMPILED_MIN_BYTES", threshold)
            try:
                out.append(read_off(p, **kw))
            except FileFormatError as exc:
                out.append(exc)
    finally:
        mp.undo()
    return out


def _same(ref, fast):
    if isinstance(ref, Exception):
        assert isinstance(fast, Exception) and str(fast) == str(ref)
        return
    assert not isinstance(fast, Exception), fast
    (V0, F0), (V1, F1) = ref, fast
    assert V1.dtype == np.float64 and F1.dtype == np.int64 and V1.flags.c_contiguous
    assert np.array_equal(V0, V1) and np.array_equal(np.signbit(V0), np.signbit(V1))
    assert np.array_equal(F0, F1)


_TRI = "0 0 0\n1 0 0\n0 1 0\n"


@pytest.mark.parametrize("triangulate", [False, True])
@pytest.mark.parametrize(
    "src",
    [
        "OFF\n3 1 0\n" + _TRI + "3 0 1 2\n",
        "OFF\r\n3 1 0\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n",
        "OFF\r3 1 0\r0 0 0\r1 0 0\r0 1 0\r3 0 1 2",  # CR only, no final newline
        "COFF 3 1\n# c\n\n0 0 0 1 1 1 1\n\t1 0 0 1 1 1 1 # x\n0 1 0 1 1 1 1\n\n3 0 1 2 255 0 0\n",
        "4OFF\n3 1 0\n0 0 0 2\n2 0 0 2\n0 3 0 3\n3 0 1 2\n",
        "4OFF\n3 1 0\n0 0 0 1\n1 0 0 0\n0 1 0 1\n3 0 1 2\n",  # w = 0
        "nOFF\n2\n3 1 0\n0 0\n1 0\n0 1\n3 0 1 2\n",
        "OFF\n4 2 0\n" + _TRI + "1 1 0\n4 0 1 3 2\n3 0 1 2\n",  # a quad
        "OFF\n3 1 0\n" + _TRI + "3 0 1 2\n3 0 1 2\n",  # an extra face
        "OFF\n3 2 0\n" + _TRI + "3 0 1 2\n",  # a face missing
        "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n",
        "OFF\n3 1 0\n0 0 0\n1 0 1e400\n0 1 0\n3 0 1 2\n",
        "OFF\n3 1 0\n0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n",
        "OFF\n3 1 0\n0 0 0\n1 0 1e-400\n0 1 93.87400100000001\n3 0 1 2\n",
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0x\n3 0 1 2\n",
        "OFF\n3 1 0\n" + _TRI + "3 0 1 3\n",
        "OFF\n3 1 0\n" + _TRI + "3 0 -1 2\n",
        "OFF\n3 1 0\n" + _TRI + "3 0 1 2.0\n",
        "OFF\n3 1 0\n" + _TRI + "2 0 1\n",
        "OFF\n3 1 0\n" + _TRI + "+3 0 1 +2\n",
        "OFF\n3 1 0\n" + _TRI + "3 0 1 2 # c \x00\n",  # a NUL in a comment
    ],
)
def test_compiled_reader_structure_and_errors(tmp_path, src, triangulate):
    p = put(tmp_path, src)
    ref, fast = _read_both(p, triangulate=triangulate)
    _same(ref, fast)


_token = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False).map(lambda x: repr(x)),
    st.floats(-1e6, 1e6).map(lambda x: f"{x:.6f}"),
    st.floats(-1e6, 1e6).map(lambda x: f"{x:.9e}"),
    st.integers(-(10**20), 10**20).map(str),
    st.sampled_from(["0", "-0", "1.", ".5", "1e22", "1e23", "4.9e-324", "9007199254740993",
                     "123456789012345678901234", "0e999999", "x", "1.5.2"]),
)


@settings(max_examples=150, deadline=None)
@given(
    coords=st.lists(st.tuples(_token, _token, _token), min_size=3, max_size=10),
    faces=st.lists(st.lists(st.integers(-2, 11), min_size=2, max_size=5), max_size=6),
    extra=st.integers(-1, 1),
    crlf=st.booleans(),
)
def test_compiled_reader_random_files(tmp_path_factory, coords, faces, extra, crlf):
    nl = "\r\n" if crlf else "\n"
    lines = ["OFF", f"{len(coords)} {max(0, len(faces) + extra)} 0"]
    lines += [" ".join(c) for c in coords]
    lines += [f"{len(f)} " + " ".join(map(str, f)) for f in faces]
    p = put(tmp_path_factory.mktemp("off"), nl.join(lines) + nl)
    for triangulate in (False, True):
        _same(*_read_both(p, triangulate=triangulate))


def test_compiled_reader_takes_the_common_files_itself(tmp_path):
    """Status 0 (read by the kernel) for plain and polygon files; 1 otherwise."""
    from ddgkit._kernels.off import parse

    V, F = icosphere(1.0, 2)
    write_off(tmp_path / "s.off", V * np.pi, F)
    data = (tmp_path / "s.off").read_bytes()
    body = data.index(b"\n", 4) + 1
    status, X, flat, counts = parse(data, body, V.shape[0], F.shape[0], 3, False)
    assert status == 0 and np.array_equal(X, read_off(tmp_path / "s.off")[0])
    assert np.array_equal(flat.reshape(-1, 3), F) and np.all(counts == 3)
    quad = b"0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n"
    assert parse(quad, 0, 4, 1, 3, True)[0] == 0
    assert parse(quad, 0, 4, 1, 3, False)[0] == 1
    assert parse(b"0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", 0, 3, 1, 3, False)[0] == 1
