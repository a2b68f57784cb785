"""Tests for ddgkit.io.obj (SCOPE S1)."""

import numpy as np
import pytest

from ddgkit.errors import FileFormatError, MeshError
from ddgkit.io import read_obj, write_obj
from ddgkit.shapes import icosphere, torus

TRI_V = [[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]


def put(tmp_path, text, name="m.obj"):
    p = tmp_path / name
    p.write_bytes(text.encode("latin-1") if isinstance(text, str) else text)
    return p


# -- by hand ---------------------------------------------------------------------


def test_single_triangle(tmp_path):
    V, F = read_obj(put(tmp_path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"))
    assert V.dtype == np.float64 and F.dtype == np.int64
    assert V.flags.c_contiguous and F.flags.c_contiguous
    np.testing.assert_array_equal(V, TRI_V)
    np.testing.assert_array_equal(F, [[0, 1, 2]])


@pytest.mark.parametrize("corner", ["{i}", "{i}/{i}", "{i}//{i}", "{i}/{i}/{i}", "{i}/7/9"])
def test_face_corner_forms(tmp_path, corner):
    face = " ".join(corner.format(i=i) for i in (3, 1, 2))
    V, F = read_obj(put(tmp_path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf " + face))
    np.testing.assert_array_equal(F, [[2, 0, 1]])


def test_mixed_corner_forms_in_one_file(tmp_path):
    src = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1/1/1 2//2 3\nf 2/5 4/6/1 3//9\n"
    _, F = read_obj(put(tmp_path, src))
    np.testing.assert_array_equal(F, [[0, 1, 2], [1, 3, 2]])


def test_negative_indices_count_back_from_the_latest_vertex(tmp_path):
    # -1 is the last vertex defined *before* the face, not the last in the file
    src = ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
           "v 5 0 0\nv 0 5 0\nf -5/1 -2//1 -1/1/1\n")
    V, F = read_obj(put(tmp_path, src))
    assert V.shape == (5, 3)
    np.testing.assert_array_equal(F, [[0, 1, 2], [0, 3, 4]])


def test_other_statements_are_ignored(tmp_path):
    src = """# header comment
mtllib cube.mtl
o thing
g group1 group2
s 1
usemtl red
v 0 0 0
vt 0.5 0.5
vn 0 0 1
vp 0.1 0.2
v 1 0 0 # trailing comment
v 0 1 0
l 1 2
p 1
f 1 2 3   # comment after a face
"""
    V, F = read_obj(put(tmp_path, src))
    np.testing.assert_array_equal(V, TRI_V)
    np.testing.assert_array_equal(F, [[0, 1, 2]])


def test_w_and_colour_columns_are_ignored(tmp_path):
    src = "v 0 0 0 1\nv 1 0 0 0.2 0.3 0.4\nv 0 1 0 0.5 0.5 0.5 1.0\nf 1 2 3\n"
    V, _ = read_obj(put(tmp_path, src))
    np.testing.assert_array_equal(V, TRI_V)


def test_line_continuation(tmp_path):
    src = "v 0 \\\n 0 0\nv 1 0 0\nv 0 1 0\nf 1 \\\n2 \\\n 3\nv 1 1\n"
    with pytest.raises(FileFormatError, match=r"m\.obj:8: .*3 coordinates, found 2"):
        # the error after two continuations still names the physical line
        read_obj(put(tmp_path, src))
    V, F = read_obj(put(tmp_path, src.replace("v 1 1\n", "v 1 1 1\n")))
    np.testing.assert_array_equal(V[:3], TRI_V)
    np.testing.assert_array_equal(F, [[0, 1, 2]])


def test_indented_lines_and_blank_lines(tmp_path):
    src = "\n\n   v 0 0 0\n" + " " * 40 + "v 1 0 0\n\t v 0 1 0\n\n\n  f 1 2 3\n\n"
    V, F = read_obj(put(tmp_path, src))
    np.testing.assert_array_equal(V, TRI_V)
    np.testing.assert_array_equal(F, [[0, 1, 2]])


def test_number_formats(tmp_path):
    src = "v 1e3 -2.5E-1 +.5\nv 5. -0 1E+2\nv 0.1 0.30000000000000004 5e-324\nf 1 2 3"
    V, _ = read_obj(put(tmp_path, src))
    assert V.tolist() == [[1000.0, -0.25, 0.5], [5.0, -0.0, 100.0],
                          [0.1, 0.30000000000000004, 5e-324]]


def test_files_without_records_and_point_only_files(tmp_path):
    # OBJ has no header: a file without a single 'v' or 'f' line is not a mesh (issue 23)
    with pytest.raises(FileFormatError, match=r"m\.obj:1: empty file: no vertex \('v'\) or "
                       r"face \('f'\) lines, only blank lines or comments"):
        read_obj(put(tmp_path, "# nothing\n"))
    with pytest.raises(FileFormatError, match=r"m\.obj:2: no vertex .*'hello'.*not an OBJ"):
        read_obj(put(tmp_path, "\nhello world\nvt 0 0\n"))
    with pytest.raises(FileFormatError, match=r"m\.obj:1: empty file"):
        read_obj(put(tmp_path, " \n\n"))
    V, F = read_obj(put(tmp_path, "v 1 2 3\n"))
    assert V.shape == (1, 3) and F.shape == (0, 3)


def test_polygons_need_triangulate(tmp_path):
    src = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 3 4\nf 2 5 3 4 1\n"
    p = put(tmp_path, src)
    with pytest.raises(FileFormatError, match=r"m\.obj:7: face 1 has 4 corners.*triangulate=True"):
        read_obj(p)
    _, F = read_obj(p, triangulate=True)
    # the quad's fan diagonal (vertices 1, 3 in the file) is an edge of the triangle, so it
    # takes (2, 4); the pentagon has a straight corner at vertex 2 and is ear-clipped (no
    # split of it avoids both the triangle's edge and the quad's diagonal without a
    # zero-area triangle)
    np.testing.assert_array_equal(
        F, [[0, 1, 2], [1, 2, 3], [1, 3, 0], [4, 2, 3], [1, 4, 3], [0, 1, 3]])


def test_merge_vertices(tmp_path):
    src = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 4 6 5\n"
    V, F = read_obj(put(tmp_path, src), merge_vertices=True)
    np.testing.assert_array_equal(V, [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])
    np.testing.assert_array_equal(F, [[0, 1, 2], [1, 3, 2]])


# -- round trip ---------------------------------------------------------------------


@pytest.mark.parametrize("shape", ["icosphere", "torus"])
def test_round_trip_is_exact(tmp_path, shape):
    V, F = icosphere(1.0, 2) if shape == "icosphere" else torus(2.0, 0.7, 12, 6)
    V = V * np.pi  # digits that need all 17 significant places
    write_obj(tmp_path / "rt.obj", V, F)
    V2, F2 = read_obj(tmp_path / "rt.obj")
    assert np.array_equal(V, V2) and np.array_equal(F, F2)


def test_writer_validates(tmp_path):
    with pytest.raises(MeshError, match="face 0 refers to vertex 3"):
        write_obj(tmp_path / "x.obj", TRI_V, [[0, 1, 3]])
    with pytest.raises(MeshError, match="row 1 is not finite"):
        write_obj(tmp_path / "x.obj", [[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]], [[0, 1, 2]])


# -- errors name the line --------------------------------------------------------------


@pytest.mark.parametrize(
    "body, pattern",
    [
        ("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3", r"m\.obj:2: a 'v' line needs 3 coordinates, found 2"),
        ("v 0 0 0\nv 1 0 0\nv 0 x 0\nf 1 2 3", r"m\.obj:3: coordinate 'x' is not a number"),
        ("v 0 0 0\nv 1 0 0\nv 0 1,5 0\nf 1 2 3", r"m\.obj:3: coordinate '1,5' is not a number"),
        ("v 0 0 0\nv 1 0 0\nv 0 - 0\nf 1 2 3", r"m\.obj:3: coordinate '-' is not a number"),
        ("v 0 0 0\nv 1 0 0\nv 0 0 -\nf 1 2 3", r"m\.obj:3: coordinate '-' is not a number"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0 \nf 1 2 3x", r"m\.obj:4: vertex index '3x' is not an integer"),
        ("v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3", r"m\.obj:3: vertex 2 has a non-finite"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 1e999\nf 1 2 3", r"m\.obj:3: vertex 2 has a non-finite"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0", r"m\.obj:4: face 0 refers to vertex 0.*start at 1"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 3\nf 1 2 4",
         r"m\.obj:6: face 1 refers to vertex 4, but the file has 3 vertices"),
        ("v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0",
         r"m\.obj:3: face 0 refers to vertex -3, but only 2 vertices are defined before it"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2", r"m\.obj:4: face 0 has 2 corners"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf\n", r"m\.obj:4: face 0 has 0 corners"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf /1 2 3", r"m\.obj:4: face corner '/1' has no vertex"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 1.5", r"m\.obj:4: vertex index '1.5' is not an int"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \xe9", r"m\.obj:4: vertex index '\xe9' is not an int"),
    ],
)
def test_errors_name_the_line(tmp_path, body, pattern):
    with pytest.raises(FileFormatError, match=pattern) as info:
        read_obj(put(tmp_path, body))
    err = info.value
    assert err.path == str(tmp_path / "m.obj")
    assert err.line == int(pattern.split(":")[1])
    assert str(err).startswith(f"{err.path}:{err.line}: ")


def test_face_and_vertex_fields(tmp_path):
    with pytest.raises(FileFormatError) as info:
        read_obj(put(tmp_path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 3 2 9\n"))
    assert (info.value.face, info.value.vertex, info.value.line) == (1, 9, 5)


# -- the compiled reader (large files) reads exactly what the NumPy route reads ---------------

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from ddgkit.io import obj as _obj  # noqa: E402


def _read_both(monkeypatch, tmp_path, text: bytes, **kw):
    """(NumPy route, compiled route) results, or the exception each raised."""
    p = tmp_path / "m.obj"
    p.write_bytes(text)
    out = []
    for threshold in (1 << 62, 0):
        monkeypatch.setattr(_obj, "_COMPILED_MIN_BYTES", threshold)
        try:
            out.append(read_obj(p, **kw))
        except FileFormatError as exc:
            out.append(exc)
    return out


def _same(ref, fast):
    if isinstance(ref, Exception):
        assert isinstance(fast, Exception) and str(fast) == str(ref)
        return
    assert not isinstance(fast, Exception), fast
    (V0, F0), (V1, F1) = ref, fast
    assert V0.shape == V1.shape and F0.shape == F1.shape
    assert V1.dtype == np.float64 and F1.dtype == np.int64 and V1.flags.c_contiguous
    assert np.array_equal(V0, V1) and np.array_equal(np.signbit(V0), np.signbit(V1))
    assert np.array_equal(F0, F1)


_COORDS = [
    b"0", b"-0", b"+1.5", b"1.", b".5", b"-.25", b"007", b"1e5", b"1E-05", b"2.5e+3",
    b"93.87400100000001", b"0.1", b"-1234567.891", b"1e22", b"1e23", b"1e-22", b"4.9e-324",
    b"1.7976931348623157e308", b"123456789012345678901234", b"0.000000000000000000000001",
    b"9007199254740993", b"9007199254740992", b"0e999999", b"3.14159265358979323846",
]


@pytest.mark.parametrize("c", _COORDS)
def test_compiled_reader_coordinates(monkeypatch, tmp_path, c):
    text = b"v " + c + b" 1 2\nv 0 0 0\nv 1 0 0\nf 1 2 3\n"
    ref, fast = _read_both(monkeypatch, tmp_path, text)
    _same(ref, fast)


@pytest.mark.parametrize(
    "text",
    [
        b"\xef\xbb\xbfv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n",  # BOM, CRLF
        b"v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3",  # CR only, no final newline
        b"# c\n  v\t0 0 0 # tail\nv 1 0 0 1 0.5 0.2\nvt 0 0\nvn 0 0 1\nv 0 1 0\n"
        b"g x\ns off\nf 1/1/1 2//2 -1/3\n",  # comments, tabs, extras, corner forms
        b"v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n",  # a face before its vertex: error
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 1\n",  # a polygon without triangulate
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n",  # index 0
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n",  # too far back
        b"v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n",  # a short v line
        b"v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n",  # not a number
        b"v 0 0 0\nv 1 0 1e400\nv 0 1 0\nf 1 2 3\n",  # overflows: non-finite
        b"v 0 0 inf\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        b"v 0 0 0\nv 1 0 0 \\\n 5\nv 0 1 0\nf 1 2 3\n",  # a continuation line
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf /1 2 3\n",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf +1 2 3\nv 1 1 1\nf -1 -2 -3\n",
        b"V 0 0 0\nv 0 0 0\nv 1 0 0\nv 0 1 0\nF 1 2 3\nf 1 2 3\n",  # keywords are exact
        b"v 0 0 0\x00\n",
    ],
)
def test_compiled_reader_structure_and_errors(monkeypatch, tmp_path, text):
    ref, fast = _read_both(monkeypatch, tmp_path, text)
    _same(ref, fast)


def test_compiled_reader_polygons_fall_back(monkeypatch, tmp_path):
    text = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"
    ref, fast = _read_both(monkeypatch, tmp_path, text, triangulate=True)
    _same(ref, fast)
    assert fast[1].tolist() == [[0, 1, 2], [0, 2, 3]]


_token = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False).map(lambda x: repr(x).encode()),
    st.floats(-1e6, 1e6).map(lambda x: f"{x:.6f}".encode()),
    st.floats(-1e6, 1e6).map(lambda x: f"{x:.9e}".encode()),
    st.integers(-(10**20), 10**20).map(lambda i: str(i).encode()),
    st.sampled_from(_COORDS),
)


@settings(max_examples=150, deadline=None)
@given(
    coords=st.lists(st.tuples(_token, _token, _token), min_size=3, max_size=12),
    faces=st.lists(st.tuples(st.integers(-3, 14), st.integers(-3, 14), st.integers(-3, 14)),
                   max_size=8),
    crlf=st.booleans(),
    form=st.sampled_from([b"%d", b"%d/1", b"%d//2", b"%d/3/4"]),
)
def test_compiled_reader_random_files(tmp_path_factory, coords, faces, crlf, form):
    nl = b"\r\n" if crlf else b"\n"
    lines = [b"v " + b" ".join(c) for c in coords]
    lines += [b"f " + b" ".join(form % i for i in f) for f in faces]
    text = nl.join(lines) + nl
    tmp = tmp_path_factory.mktemp("obj")
    mp = pytest.MonkeyPatch()
    try:
        ref, fast = _read_both(mp, tmp, text)
    finally:
        mp.undo()
    _same(ref, fast)


def test_compiled_reader_on_the_shipped_spot(monkeypatch, tmp_path):
    import ddgkit as ddg

    V, F = ddg.load_spot()
    write_obj(tmp_path / "spot.obj", V, F)
    ref, fast = _read_both(monkeypatch, tmp_path, (tmp_path / "spot.obj").read_bytes())
    _same(ref, fast)
    np.testing.assert_array_equal(fast[0], V)


def test_compiled_reader_takes_the_common_files_itself():
    """Status 0 (read by the kernel) for plain files, long mantissas included; 1 otherwise."""
    from ddgkit._kernels.obj import parse

    ok = b"v 93.87400100000001 1e-30 -0\nv 1 0 0\nv 0 1 0\nf 1/1 2/2 -1/3\n"
    status, V, F = parse(ok)
    assert status == 0 and F.tolist() == [[0, 1, 2]]
    assert V[0, 0] == 93.87400100000001 and V[0, 1] == 1e-30 and np.signbit(V[0, 2])
    for bad in (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3 1\n", b"v 0 0 nan\n", b"v 1 2 3 \\\n"):
        assert parse(bad)[0] == 1


def test_compiled_reader_many_long_mantissas(monkeypatch, tmp_path):
    """More hard tokens than the first buffer holds (it doubles): all parsed by NumPy's rule."""
    rng = np.random.default_rng(0)
    V = rng.standard_normal((400, 3)) * 1e3  # repr: 16-17 significant digits
    F = np.array([[0, 1, 2], [2, 1, 3]])
    write_obj(tmp_path / "long.obj", V, F)
    ref, fast = _read_both(monkeypatch, tmp_path, (tmp_path / "long.obj").read_bytes())
    _same(ref, fast)
    np.testing.assert_array_equal(fast[0], V)
