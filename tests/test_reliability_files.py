"""Every reader on malformed files (issue 8, item 5).

Readers: ``read_mesh`` and the per-format ``read_off``, ``read_obj``,
``read_ply``, ``read_stl``, plus ``read_curve``. A malformed file must raise a
:class:`~ddgkit.errors.FileFormatError` (``read_curve``: a
:class:`~ddgkit.errors.CurveError`, see docs/errors.md) whose message starts
with ``path:line:`` or names ``byte N``, with ``.path`` and ``.line`` or
``.offset`` set. It must fail fast: a header that declares 10^12 vertices is
rejected before anything is allocated (checked with tracemalloc and a guard
timer, not a timing assertion). Legitimate variants (BOM, CRLF, CR, tabs,
Latin-1 comments) read the same mesh as the plain file. A missing file or a
directory raises the standard :class:`OSError` subclass, which the CLI maps to
exit code 1.
"""

from __future__ import annotations

import gzip
import re
import struct

import _fuzz_helpers as H
import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import CurveError, DDGError, FileFormatError

V_SMALL, F_SMALL = ddg.icosphere(1.0, 0)  # 12 vertices, 20 faces

#: format label -> (suffix, writer)
FORMATS = {
    "off": (".off", lambda p, V, F: ddg.write_off(p, V, F)),
    "obj": (".obj", lambda p, V, F: ddg.write_obj(p, V, F)),
    "ply_ascii": (".ply", lambda p, V, F: ddg.write_ply(p, V, F, binary=False)),
    "ply_binary": (".ply", lambda p, V, F: ddg.write_ply(p, V, F, binary=True)),
    "stl_ascii": (".stl", lambda p, V, F: ddg.write_stl(p, V, F, binary=False)),
    "stl_binary": (".stl", lambda p, V, F: ddg.write_stl(p, V, F, binary=True)),
}
READER = {"off": ddg.read_off, "obj": ddg.read_obj, "ply": ddg.read_ply, "stl": ddg.read_stl}
TEXT_FORMATS = ("off", "obj", "ply_ascii", "stl_ascii")
#: formats whose header declares the counts, so any truncation is detectable
COUNTED = ("off", "ply_ascii", "ply_binary", "stl_binary")

#: a read must not allocate more than this (the valid files are < 2 kB)
MAX_BYTES = 8 * 2**20


@pytest.fixture(scope="module")
def samples(tmp_path_factory):
    """label -> bytes of a valid small file of each format."""
    d = tmp_path_factory.mktemp("samples")
    out = {}
    for label, (suffix, write) in FORMATS.items():
        p = d / f"{label}{suffix}"
        write(p, V_SMALL, F_SMALL)
        out[label] = p.read_bytes()
    return out


def _read(label: str, path, **kw):
    """Read with the per-format reader (STL with merged vertices, to compare meshes)."""
    fmt = label.split("_")[0]
    if fmt == "stl":
        kw.setdefault("merge_vertices", True)
    return READER[fmt](path, **kw)


def _assert_format_error(o: H.Outcome, path, *, context: str = "") -> None:
    assert o.status == "ddg", f"{context}: {H.describe(o)}"
    e = o.exc
    assert isinstance(e, FileFormatError | CurveError), f"{context}: {type(e).__name__}: {e}"
    msg = str(e)
    assert msg.startswith(f"{path}:"), f"{context}: message does not start with the path: {msg}"
    assert re.match(rf"{re.escape(str(path))}:(\d+:| byte \d+:)", msg), f"{context}: {msg}"
    assert e.path == str(path)
    assert (e.line is not None) or (e.offset is not None), f"{context}: no .line/.offset"
    if e.line is not None:
        assert f":{e.line}:" in msg
    assert not o.printed


def _guarded_read(label, path, **kw):
    return H.guarded(lambda: _read(label, path, **kw), seconds=10, max_bytes=MAX_BYTES)


def _valid_result(value) -> bool:
    V, F = value
    return (V.ndim == 2 and V.shape[1] == 3 and np.isfinite(V).all() and F.ndim == 2
            and F.shape[1] == 3 and (F.size == 0 or (F.min() >= 0 and F.max() < len(V))))


# -- round trip sanity ---------------------------------------------------------------


@pytest.mark.parametrize("label", FORMATS)
def test_samples_read_back(label, samples, tmp_path):
    p = tmp_path / f"x{FORMATS[label][0]}"
    p.write_bytes(samples[label])
    V, F = _read(label, p)
    np.testing.assert_allclose(V[F], V_SMALL[F_SMALL], atol=1e-6)


# -- truncation ----------------------------------------------------------------------


@pytest.mark.parametrize("label", FORMATS)
def test_truncated_files(label, samples, tmp_path):
    data = samples[label]
    p = tmp_path / f"t{FORMATS[label][0]}"
    # every offset in the header region, then ~80 spread over the body
    offsets = sorted(set(range(0, min(len(data), 120))) |
                     set(np.linspace(0, len(data) - 1, 80).astype(int).tolist()))
    for cut in offsets:
        chunk = data[:cut]
        p.write_bytes(chunk)
        o = _guarded_read(label, p)
        context = f"{label} cut at byte {cut} of {len(data)}"
        if o.status == "ok":
            # only formats without declared counts may be cut at a line boundary
            assert label not in COUNTED or chunk.strip() == data.strip(), context
            assert _valid_result(o.value), context
        else:
            _assert_format_error(o, p, context=context)


# -- junk and wrong encodings ------------------------------------------------------------


@pytest.mark.parametrize("suffix", [".off", ".obj", ".ply", ".stl"])
@pytest.mark.parametrize("seed", range(5))
def test_junk_bytes(suffix, seed, tmp_path):
    rng = np.random.default_rng(seed)
    p = tmp_path / f"junk{suffix}"
    p.write_bytes(rng.integers(0, 256, size=int(rng.integers(1, 3000)), dtype=np.uint8).tobytes())
    o = H.guarded(lambda: ddg.read_mesh(p), seconds=10, max_bytes=MAX_BYTES)
    _assert_format_error(o, p, context=f"junk seed {seed}")


@pytest.mark.parametrize("label", TEXT_FORMATS)
def test_gzipped_file_with_a_mesh_name(label, samples, tmp_path):
    p = tmp_path / f"z{FORMATS[label][0]}"
    p.write_bytes(gzip.compress(samples[label]))
    _assert_format_error(_guarded_read(label, p), p, context="gzip")


@pytest.mark.parametrize("label", TEXT_FORMATS)
def test_utf16_file(label, samples, tmp_path):
    p = tmp_path / f"u{FORMATS[label][0]}"
    p.write_bytes(samples[label].decode("ascii").encode("utf-16"))
    _assert_format_error(_guarded_read(label, p), p, context="utf-16")


# -- legitimate variants read the same mesh --------------------------------------------


def _variants(data: bytes) -> dict[str, bytes]:
    return {
        "bom": b"\xef\xbb\xbf" + data,
        "crlf": data.replace(b"\n", b"\r\n"),
        "cr": data.replace(b"\n", b"\r"),
        "tabs": data.replace(b" ", b"\t"),
        "tabs_and_spaces": data.replace(b" ", b" \t "),
        "trailing_blank_lines": data + b"\n\n   \n",
        "no_final_newline": data.rstrip(b"\n"),
    }


LATIN1_COMMENT = {"off": b"# caf\xe9 \xa9 2024\n", "obj": b"# caf\xe9 \xa9\n",
                  "ply_ascii": b"comment caf\xe9 \xa9\n"}


@pytest.mark.parametrize("label", TEXT_FORMATS)
def test_legitimate_variants_read_the_same_mesh(label, samples, tmp_path):
    data = samples[label]
    V0, F0 = _read(label, _write(tmp_path, label, data))
    for kind, variant in _variants(data).items():
        o = _guarded_read(label, _write(tmp_path, label, variant, kind))
        assert o.status == "ok", f"{kind}: {H.describe(o)}"
        V, F = o.value
        np.testing.assert_array_equal(V, V0, err_msg=kind)
        np.testing.assert_array_equal(F, F0, err_msg=kind)


@pytest.mark.parametrize("label", sorted(LATIN1_COMMENT))
def test_latin1_comments(label, samples, tmp_path):
    data = samples[label]
    V0, F0 = _read(label, _write(tmp_path, label, data))
    if label == "ply_ascii":  # comments go after the magic line
        head, rest = data.split(b"\n", 1)
        variant = head + b"\n" + LATIN1_COMMENT[label] + rest
    elif label == "off":
        head, rest = data.split(b"\n", 1)
        variant = head + b"\n" + LATIN1_COMMENT[label] + rest
    else:
        variant = LATIN1_COMMENT[label] + data
    V, F = _read(label, _write(tmp_path, label, variant, "latin1"))
    np.testing.assert_array_equal(V, V0)
    np.testing.assert_array_equal(F, F0)


def _write(tmp_path, label, data, tag="plain"):
    p = tmp_path / f"{tag}_{label}{FORMATS[label][0]}"
    p.write_bytes(data)
    return p


# -- wrong counts, non-numeric fields, bad indices ----------------------------------------


OFF_BAD = {
    "more vertices declared": b"OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "more faces declared": b"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "fewer faces declared": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n",
    "non-numeric coordinate": b"OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n",
    "non-numeric count": b"OFF\nthree 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "negative count": b"OFF\n-3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "float index": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n",
    "index out of range": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
    "negative index": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n",
    "huge index": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 99999999999999999999999\n",
    "nan coordinate": b"OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n",
    "inf coordinate": b"OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n",
    "overflowing coordinate": b"OFF\n3 1 0\n0 0 0\n1e999 0 0\n0 1 0\n3 0 1 2\n",
    "two coordinates": b"OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n",
    "face corner count wrong": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n",
    "quad without triangulate": b"OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n",
    "header only": b"OFF\n",
    "bad magic": b"OFX\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
}

OBJ_BAD = {
    "non-numeric coordinate": b"v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n",
    "two coordinates": b"v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n",
    "index zero": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
    "index out of range": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
    "relative index out of range": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n",
    "float index": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3.5\n",
    "non-numeric index": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n",
    "huge index": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999999\n",
    "nan coordinate": b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
    "two-corner face": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
    "quad without triangulate": b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
    "empty texture slot": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/ 2/ /3\n",
}

PLY_HEAD = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n" \
           b"property float z\nelement face 1\nproperty list uchar int vertex_indices\n" \
           b"end_header\n"
PLY_BAD = {
    "more vertices declared": PLY_HEAD.replace(b"vertex 3", b"vertex 4")
    + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "more faces declared": PLY_HEAD.replace(b"face 1", b"face 2")
    + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "fewer faces declared": PLY_HEAD + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n",
    "non-numeric coordinate": PLY_HEAD + b"0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n",
    "index out of range": PLY_HEAD + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
    "negative index": PLY_HEAD + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n",
    "list count wrong": PLY_HEAD + b"0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n",
    "no end_header": PLY_HEAD.replace(b"end_header\n", b"") + b"0 0 0\n",
    "unknown format": PLY_HEAD.replace(b"ascii", b"ebcdic") + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "unknown type": PLY_HEAD.replace(b"float x", b"quad x") + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "missing x": PLY_HEAD.replace(b"property float x\n", b"") + b"0 0\n1 0\n0 1\n3 0 1 2\n",
    "bad magic": PLY_HEAD.replace(b"ply", b"plx", 1) + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "nan coordinate": PLY_HEAD + b"0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n",
}

STL_ASCII_BAD = {
    "non-numeric vertex": b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                          b"vertex 1 x 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n",
    "two vertices": b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                    b"vertex 1 0 0\nendloop\nendfacet\nendsolid s\n",
    "nan vertex": b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                  b"vertex nan 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n",
    "missing endloop": b"solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                       b"vertex 1 0 0\nvertex 0 1 0\nendfacet\nendsolid s\n",
}

CASES = ([("off", k, v) for k, v in OFF_BAD.items()]
         + [("obj", k, v) for k, v in OBJ_BAD.items()]
         + [("ply_ascii", k, v) for k, v in PLY_BAD.items()]
         + [("stl_ascii", k, v) for k, v in STL_ASCII_BAD.items()])


@pytest.mark.parametrize("label, what, data", CASES, ids=[f"{a}-{b}" for a, b, _ in CASES])
def test_malformed_text_files(label, what, data, tmp_path):
    p = _write(tmp_path, label, data)
    _assert_format_error(_guarded_read(label, p), p, context=what)


def _stl_binary(count: int, n_records: int) -> bytes:
    rec = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
    return b"\0" * 80 + struct.pack("<I", count) + rec * n_records


BINARY_BAD = {
    "stl count too large": (".stl", _stl_binary(5, 3)),
    "stl count too small": (".stl", _stl_binary(1, 3)),
    "stl header only": (".stl", b"\0" * 80),
    "stl short header": (".stl", b"\0" * 40),
    "stl nan vertex": (".stl", b"\0" * 80 + struct.pack("<I", 1)
                       + struct.pack("<12fH", 0, 0, 1, float("nan"), 0, 0, 1, 0, 0, 0, 1, 0, 0)),
    "ply binary short body": (".ply", PLY_HEAD.replace(b"ascii", b"binary_little_endian")
                              + struct.pack("<9f", *range(9))),
    "ply binary bad list count": (".ply", PLY_HEAD.replace(b"ascii", b"binary_little_endian")
                                  + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
                                  + struct.pack("<B3i", 200, 0, 1, 2)),
    "ply binary index out of range": (".ply", PLY_HEAD.replace(b"ascii", b"binary_big_endian")
                                      + struct.pack(">9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
                                      + struct.pack(">B3i", 3, 0, 1, 7)),
}


@pytest.mark.parametrize("what", BINARY_BAD)
def test_malformed_binary_files(what, tmp_path):
    suffix, data = BINARY_BAD[what]
    p = tmp_path / f"b{suffix}"
    p.write_bytes(data)
    o = H.guarded(lambda: ddg.read_mesh(p), seconds=10, max_bytes=MAX_BYTES)
    _assert_format_error(o, p, context=what)


# -- header bombs: rejected before allocating -----------------------------------------------


BOMBS = {
    "off 1e12 vertices": (".off", b"OFF\n1000000000000 1 0\n0 0 0\n"),
    "off 1e12 faces": (".off", b"OFF\n3 1000000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
    "off 2^63 vertices": (".off", b"OFF\n9223372036854775807 1 0\n0 0 0\n"),
    "off 10^30 vertices": (".off", b"OFF\n" + b"1" + b"0" * 30 + b" 1 0\n0 0 0\n"),
    "ply 1e12 vertices": (".ply", PLY_HEAD.replace(b"vertex 3", b"vertex 1000000000000")
                          + b"0 0 0\n"),
    "ply binary 1e12 vertices": (".ply", PLY_HEAD.replace(b"ascii", b"binary_little_endian")
                                 .replace(b"vertex 3", b"vertex 1000000000000")
                                 + b"\0" * 64),
    "ply binary 1e12 faces": (".ply", PLY_HEAD.replace(b"ascii", b"binary_little_endian")
                              .replace(b"face 1", b"face 1000000000000")
                              + struct.pack("<9f", *range(9)) + b"\3" + b"\0" * 12),
    "stl 4e9 facets": (".stl", b"\0" * 80 + struct.pack("<I", 4_000_000_000) + b"\0" * 100),
    "ply 2e4 properties": (".ply", b"ply\nformat ascii 1.0\nelement vertex 1\n"
                           + b"property float x\n" * 20_000 + b"end_header\n0\n"),
}


@pytest.mark.parametrize("what", BOMBS)
def test_header_bombs_fail_fast_without_allocating(what, tmp_path):
    suffix, data = BOMBS[what]
    p = tmp_path / f"bomb{suffix}"
    p.write_bytes(data)
    # the cap: proportional to the file itself (the reader holds its bytes, a
    # normalised copy and per-header-line records), never to the declared size
    o = H.guarded(lambda: ddg.read_mesh(p), seconds=10,
                  max_bytes=MAX_BYTES + 20 * len(data))
    _assert_format_error(o, p, context=what)


# -- OS-level failures --------------------------------------------------------------------


@pytest.mark.parametrize("reader", [ddg.read_mesh, ddg.read_off, ddg.read_obj, ddg.read_ply,
                                    ddg.read_stl, ddg.read_curve])
def test_missing_file_and_directory_raise_oserror(reader, tmp_path):
    with pytest.raises(FileNotFoundError):
        reader(tmp_path / "missing.obj" if reader is not ddg.read_curve
               else tmp_path / "missing.csv")
    d = tmp_path / ("dir.csv" if reader is ddg.read_curve else "dir.obj")
    d.mkdir()
    with pytest.raises(OSError):
        reader(d)


@pytest.mark.parametrize("label", FORMATS)
def test_empty_file(label, tmp_path):
    p = _write(tmp_path, label, b"")
    # every format, OBJ included: a file without records is not a mesh (issue 23)
    _assert_format_error(_guarded_read(label, p), p, context="empty")


def test_unknown_extension_and_bad_arguments(tmp_path):
    p = tmp_path / "mesh.xyz"
    p.write_bytes(b"OFF\n")
    with pytest.raises(FileFormatError, match=r"extension"):
        ddg.read_mesh(p)
    with pytest.raises(DDGError, match=r"format"):
        ddg.read_mesh(p, format="dwg")
    with pytest.raises(DDGError, match=r"path"):
        ddg.read_mesh(None)
    with pytest.raises(DDGError, match=r"triangulate"):
        ddg.read_mesh(tmp_path / "m.off", triangulate="yes")


# -- curves --------------------------------------------------------------------------------


CURVE_BAD = {
    ".csv": {
        "non-numeric": b"0,0\n1,x\n2,0\n",
        "ragged": b"0,0\n1,0,0\n2,0\n",
        "one coordinate": b"0\n1\n2\n",
        "four coordinates": b"0,0,0,0\n1,0,0,0\n",
        "nan": b"0,0\nnan,1\n2,0\n",
        "binary junk": bytes(range(256)),
        "empty": b"",
        "only comments": b"# nothing\n# here\n",
    },
    ".txt": {
        "non-numeric": b"0 0\n1 x\n2 0\n",
        "inf": b"0 0\n1 inf\n2 0\n",
    },
}


@pytest.mark.parametrize("suffix, what", [(s, w) for s in CURVE_BAD for w in CURVE_BAD[s]])
def test_malformed_curve_files(suffix, what, tmp_path):
    p = tmp_path / f"c{suffix}"
    p.write_bytes(CURVE_BAD[suffix][what])
    o = H.guarded(lambda: ddg.read_curve(p), seconds=10, max_bytes=MAX_BYTES)
    _assert_format_error(o, p, context=what)


def test_curve_variants_read_the_same_points(tmp_path):
    P = ddg.helix(10)
    p = tmp_path / "c.csv"
    ddg.write_curve(p, P)
    data = p.read_bytes()
    P0 = ddg.read_curve(p)
    for kind, variant in _variants(data).items():
        q = tmp_path / f"{kind}.csv"
        q.write_bytes(variant)
        np.testing.assert_array_equal(ddg.read_curve(q), P0, err_msg=kind)


@pytest.mark.parametrize("what", ["truncated", "wrong dtype", "pickle", "3-D"])
def test_malformed_npy_curves(what, tmp_path):
    p = tmp_path / "c.npy"
    if what == "truncated":
        np.save(p, ddg.helix(50))
        p.write_bytes(p.read_bytes()[:200])
    elif what == "wrong dtype":
        np.save(p, np.array(["a", "b"]))
    elif what == "pickle":
        np.save(p, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    else:
        np.save(p, np.zeros((2, 3, 3)))
    o = H.guarded(lambda: ddg.read_curve(p), seconds=10, max_bytes=MAX_BYTES)
    assert o.status == "ddg" and isinstance(o.exc, CurveError), H.describe(o)
    assert str(p) in str(o.exc)


# -- legitimate variants of each format are accepted -----------------------------------------


_TRI = b"0 0 0\n1 0 0\n0 1 0\n"
_STL_FACET = (b"facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
              b"endloop\nendfacet\n")
ACCEPTED = {
    "obj texture and normal slots": (".obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
                                     b"f 1/1/1 2/1/1 3/1/1\n", (3, 1)),
    "obj normal slots only": (".obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n", (3, 1)),
    "obj relative indices": (".obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n", (3, 1)),
    "obj vertex colours": (".obj", b"v 0 0 0 1 0 0\nv 1 0 0 1 0 0\nv 0 1 0 1 0 0\nf 1 2 3\n",
                           (3, 1)),
    "obj w coordinate": (".obj", b"v 0 0 0 1\nv 1 0 0 1\nv 0 1 0 1\nf 1 2 3\n", (3, 1)),
    "obj groups, materials, lines, points": (".obj", b"mtllib x.mtl\no a\ng b\nusemtl m\ns off\n"
                                             b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nl 1 2\np 1\n",
                                             (3, 1)),
    "obj line continuation": (".obj", b"v 0 0 0\nv 1 0 \\\n 0\nv 0 1 0\nf 1 2 3\n", (3, 1)),
    "obj number forms": (".obj", b"v 1e-5 0 0\nv 1. .5 -0\nv +0 1E2 0\nf 1 2 3\n", (3, 1)),
    "off counts on the magic line": (".off", b"OFF 3 1 0\n" + _TRI + b"3 0 1 2\n", (3, 1)),
    "off without the edge count": (".off", b"OFF\n3 1\n" + _TRI + b"3 0 1 2\n", (3, 1)),
    "off comments and blank lines": (".off", b"OFF\n# c\n\n3 1 0\n" + _TRI + b"3 0 1 2\n",
                                     (3, 1)),
    "coff with colours": (".off", b"COFF\n3 1 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1 1\n"
                          b"3 0 1 2 255 0 0\n", (3, 1)),
    "noff with normals": (".off", b"NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n"
                          b"3 0 1 2\n", (3, 1)),
    "upper-case extension": (".OFF", b"OFF\n3 1 0\n" + _TRI + b"3 0 1 2\n", (3, 1)),
    "ply extra properties and obj_info": (".ply", b"ply\nformat ascii 1.0\ncomment x\n"
                                          b"obj_info y\nelement vertex 3\nproperty double x\n"
                                          b"property double y\nproperty double z\n"
                                          b"property uchar red\nelement face 1\n"
                                          b"property list uint8 uint32 vertex_index\n"
                                          b"property int flags\nend_header\n"
                                          b"0 0 0 1\n1 0 0 2\n0 1 0 3\n3 0 1 2 7\n", (3, 1)),
    "ply point cloud": (".ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                        b"property float y\nproperty float z\nend_header\n" + _TRI, (3, 0)),
    "ply big-endian with an edge element": (
        ".ply", b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\n"
        b"property double y\nproperty double z\nelement edge 1\nproperty int a\n"
        b"property int b\nelement face 1\nproperty list ushort uint vertex_indices\n"
        b"end_header\n" + struct.pack(">9d", 0, 0, 0, 1, 0, 0, 0, 1, 0)
        + struct.pack(">ii", 0, 1) + struct.pack(">H3I", 3, 0, 1, 2), (3, 1)),
    "stl upper case": (".stl", b"SOLID X\n" + _STL_FACET.upper() + b"ENDSOLID X\n", (3, 1)),
    "stl two solids": (".stl", b"solid a\n" + _STL_FACET + b"endsolid a\nsolid b\n" + _STL_FACET
                       + b"endsolid b\n", (6, 2)),
    "stl empty solid": (".stl", b"solid\nendsolid\n", (0, 0)),
    "binary stl whose header starts with solid": (
        ".stl", b"solid but binary".ljust(80, b" ") + struct.pack("<I", 1)
        + struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0), (3, 1)),
}


@pytest.mark.parametrize("what", ACCEPTED)
def test_legitimate_variants_are_accepted(what, tmp_path):
    suffix, data, (n, m) = ACCEPTED[what]
    p = tmp_path / f"ok{suffix}"
    p.write_bytes(data)
    o = H.guarded(lambda: ddg.read_mesh(p), seconds=10, max_bytes=MAX_BYTES)
    assert o.status == "ok", H.describe(o)
    V, F = o.value
    assert V.shape == (n, 3) and F.shape == (m, 3)
    if m and "number forms" not in what:
        # the first triangle is (0, 0, 0), (1, 0, 0), (0, 1, 0) in every other case
        np.testing.assert_array_equal(V[F[0]], [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


# -- issue 23: no records, non-regular files, bounded memory, no MemoryError ------------------


@pytest.mark.parametrize("text", [b"hello world\n", b"\n\n# only comments\n", b"  \t\n",
                                  b"vt 0 0\nvn 0 0 1\ng x\n"])
def test_obj_without_records_is_an_error(text, tmp_path):
    p = tmp_path / "x.obj"
    p.write_bytes(text)
    o = H.guarded(lambda: ddg.read_mesh(p), seconds=10, max_bytes=MAX_BYTES)
    _assert_format_error(o, p, context=repr(text))
    assert "no vertex ('v') or face ('f') line" in str(o.exc)


def test_symlinked_system_files_are_not_meshes(tmp_path):
    import os

    passwd = tmp_path / "passwd.obj"
    os.symlink("/etc/passwd", passwd)
    o = H.guarded(lambda: ddg.read_mesh(passwd), seconds=10, max_bytes=MAX_BYTES)
    _assert_format_error(o, passwd, context="/etc/passwd")
    assert o.exc.line == 1 and "not an OBJ mesh" in str(o.exc)
    for target, kind in (("/dev/zero", "a device"), ("/dev/null", "a device")):
        link = tmp_path / f"{target.rsplit('/', 1)[1]}.off"
        os.symlink(target, link)
        with pytest.raises(FileFormatError, match=rf"{re.escape(str(link))}: this is {kind}, not "
                           "a regular file"):
            ddg.read_mesh(link)
    fifo = tmp_path / "pipe.ply"
    os.mkfifo(fifo)  # opening it would block until a writer comes: never opened
    o = H.guarded(lambda: ddg.read_mesh(fifo), seconds=5)
    assert o.status == "ddg" and "this is a FIFO" in str(o.exc) and o.exc.path == str(fifo)


def test_explicit_empty_meshes_stay_valid(tmp_path):
    """A header that declares zero elements is a legitimate empty mesh (docs/errors.md)."""
    cases = {
        "e.off": b"OFF\n0 0 0\n",
        "e.ply": b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                 b"property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
                 b"end_header\n",
        "e.stl": b"solid e\nendsolid e\n",
    }
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        V, F = ddg.read_mesh(tmp_path / name)
        assert V.shape == (0, 3) and F.shape == (0, 3), name
    ddg.write_stl(tmp_path / "b.stl", np.zeros((0, 3)), np.zeros((0, 3), dtype=int))
    V, F = ddg.read_mesh(tmp_path / "b.stl")
    assert V.shape == (0, 3) and F.shape == (0, 3)


@pytest.mark.parametrize("suffix, head", [
    (".off", b"OFF\n1000000000000 1 0\n"),
    (".off", b"OFF\n3 1000000000000\n"),
    (".ply", b"ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\n"
             b"property float y\nproperty float z\nend_header\n"),
    (".ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
             b"property float x\nproperty float y\nproperty float z\nend_header\n"),
])
def test_header_bomb_in_a_small_file_fails_at_once(suffix, head, tmp_path):
    """A count the file's size cannot hold names its line before anything is allocated."""
    import tracemalloc

    p = tmp_path / f"bomb{suffix}"
    p.write_bytes(head + b"0 0 0\n" * 10)
    tracemalloc.start()
    try:
        with pytest.raises(FileFormatError, match=r"the header declares .*1000000000000") as info:
            ddg.read_mesh(p)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2**20
    assert (info.value.line or info.value.offset) is not None


@pytest.mark.parametrize("suffix", [".obj", ".off", ".ply", ".stl"])
def test_sparse_two_gigabyte_file_is_refused_in_under_a_second(suffix, tmp_path):
    import time

    p = tmp_path / f"zeros{suffix}"
    with open(p, "wb") as fh:
        fh.truncate(2 * 2**30)  # sparse: no disk space, reads as zeros
    t = time.process_time()
    with pytest.raises(FileFormatError) as info:
        ddg.read_mesh(p)
    assert time.process_time() - t < 1.0
    assert info.value.path == str(p) and str(info.value).startswith(f"{p}:")


def test_memory_error_becomes_a_file_format_error(tmp_path, monkeypatch):
    import ddgkit.io.obj as obj_module

    p = tmp_path / "m.obj"
    ddg.write_obj(p, V_SMALL, F_SMALL)

    def no_memory(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(obj_module, "_parse_obj", no_memory)
    with pytest.raises(FileFormatError, match=rf"{re.escape(str(p))}: not enough memory") as info:
        ddg.read_mesh(p)
    assert info.value.path == str(p)
    monkeypatch.undo()
    import ddgkit.io.generic as generic_module

    # merge_vertices runs under the guard too
    monkeypatch.setattr(obj_module, "merge_coincident", no_memory)
    monkeypatch.setattr(generic_module, "merge_coincident", no_memory)
    with pytest.raises(FileFormatError, match=r"not enough memory"):
        ddg.read_mesh(p, merge_vertices=True)


_MEMORY_CHILD = r"""
import os, resource, sys, json
import numpy as np
import ddgkit as ddg
from ddgkit.io import obj, off
from ddgkit._kernels import obj as kobj, off as koff, ply as kply
kobj.parse(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")  # numba and the kernels, loaded first
koff.parse(b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", 0, 3, 1, 3, False)
one = np.ones(1, dtype=np.int64)
kply.walk(np.frombuffer(b"\x00", np.uint8), 0, 1, one, one, np.zeros(1, bool), False)
kply.pack(np.frombuffer(b"\x00", np.uint8), one * 0, np.ones((1, 1), dtype=np.int64), one,
          one * 0, 0, 0, np.zeros(1, np.uint8))
# the triangulation's kernels too (fans and, for the arrow, the ear clipper)
ddg.triangulate_polygons([[0, 1, 2, 3], [0, 1, 2]], V=[[0, 0, 0], [2, 1, 0], [4, 0, 0], [2, 4, 0]])
path, route = sys.argv[1], sys.argv[2]
if route == "numpy":
    obj._COMPILED_MIN_BYTES = off._COMPILED_MIN_BYTES = 1 << 62
if route == "limit":  # little address space left: a valid file must fail cleanly
    soft = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    with open("/proc/self/statm") as fh:
        vm = int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    resource.setrlimit(resource.RLIMIT_AS, (vm + 3 * os.path.getsize(path) // 2,) * 2)
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
try:
    V, F = ddg.read_mesh(path, triangulate=True)
    out, status = V.nbytes + F.nbytes, "ok"
except ddg.DDGError as exc:
    out, status = 0, type(exc).__name__ + ": " + str(exc)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
print(json.dumps({"extra": peak - base, "out": out, "status": status}))
"""


def _peak(path, route="auto"):
    import json
    import os
    import subprocess
    import sys

    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(__import__("pathlib").Path(ddg.__file__).parents[1])]
        + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    run = subprocess.run([sys.executable, "-c", _MEMORY_CHILD, str(path), route],
                         capture_output=True, text=True, timeout=300, env=env)
    assert run.returncode == 0, run.stderr
    return json.loads(run.stdout.strip().splitlines()[-1])


def _big_files(d):
    """A few-MB version of each reproduction of issue 23 item 4, a plain mesh, and mixed
    triangles and quads in each format that has polygons."""
    V, F = ddg.icosphere(1.0, 5)  # 10,242 vertices, 20,480 faces
    out = {}
    for ext in ("off", "obj", "ply", "stl"):
        out[f"mesh.{ext}"] = d / f"mesh.{ext}"
        ddg.write_mesh(out[f"mesh.{ext}"], V, F)
    out["mesh_ascii.ply"] = d / "mesh_ascii.ply"
    ddg.write_ply(out["mesh_ascii.ply"], V, F, binary=False)
    out["mesh_ascii.stl"] = d / "mesh_ascii.stl"
    ddg.write_stl(out["mesh_ascii.stl"], V, F, binary=False)
    out["blank.off"] = d / "blank.off"
    out["blank.off"].write_bytes(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n" + b"\n" * 6_000_000)
    out["badlast.obj"] = d / "badlast.obj"
    out["badlast.obj"].write_bytes(b"v 0.123456 1.234567 2.345678\n" * 200_000
                                   + b"f 1 2 3\nf 1 2 x\n")
    (d / "polygons").mkdir()
    out.update(_polygon_files(d / "polygons")[0])  # read with triangulate=True
    return out


@pytest.mark.slow
@pytest.mark.parametrize("route", ["auto", "numpy"])
def test_readers_peak_memory_is_bounded(route, tmp_path):
    """Peak RSS of a read: at most 4x the file (mapped file included) plus the outputs."""
    for name, path in _big_files(tmp_path).items():
        size = path.stat().st_size
        r = _peak(path, route)
        assert r["extra"] <= 4 * size + r["out"], (name, route, size, r)
        if name == "badlast.obj":
            assert r["status"].startswith("FileFormatError") and ":200002:" in r["status"]
        else:
            assert r["status"] == "ok", (name, r)


def _polygon_files(d):
    """A torus of 300 x 200 quads, a third of them split into two triangles (100,000
    faces), as binary PLY (float32 coordinates: the smallest file per face), ASCII
    PLY, OBJ and OFF: files that ``triangulate=True`` has to triangulate."""
    nu, nv = 300, 200
    u, v = np.meshgrid(np.arange(nu) * 2 * np.pi / nu, np.arange(nv) * 2 * np.pi / nv,
                       indexing="ij")
    V = np.stack([(2 + np.cos(v)) * np.cos(u), (2 + np.cos(v)) * np.sin(u), np.sin(v)],
                 axis=-1).reshape(-1, 3).astype(np.float32).astype(np.float64)
    i, j = (a.ravel() for a in np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij"))
    Q = np.stack([i * nv + j, (i + 1) % nu * nv + j, (i + 1) % nu * nv + (j + 1) % nv,
                  i * nv + (j + 1) % nv], axis=1)
    split = np.random.default_rng(0).random(len(Q)) < 1 / 3
    # the quads, the first halves of the split ones in their place, the second at the end
    T = Q[split][:, [0, 2, 3]]
    k = np.concatenate([np.where(split, 3, 4), np.full(len(T), 3)])
    rows = np.where(split[:, None], np.c_[Q[:, :3], np.full(len(Q), -1)], Q)
    flat = np.concatenate([rows.ravel()[rows.ravel() >= 0], T.ravel()])
    ends = np.cumsum(k)
    faces = np.split(flat, ends[:-1])
    out = {"mixed.ply": d / "mixed.ply", "mixed.obj": d / "mixed.obj",
           "mixed_ascii.ply": d / "mixed_ascii.ply", "mixed.off": d / "mixed.off"}
    head = (f"ply\nformat {{}} 1.0\nelement vertex {len(V)}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face {len(k)}\n"
            "property list uchar int vertex_indices\nend_header\n")
    body = np.zeros(len(k) + 4 * len(flat), dtype=np.uint8)  # a count byte, then the indices
    row = np.arange(len(k)) + 4 * (ends - k)
    body[row] = k
    item = np.repeat(row + 1, k) + 4 * (np.arange(len(flat)) - np.repeat(ends - k, k))
    body[item[:, None] + np.arange(4)] = flat.astype("<i4").view(np.uint8).reshape(-1, 4)
    out["mixed.ply"].write_bytes(head.format("binary_little_endian").encode()
                                 + V.astype("<f4").tobytes() + body.tobytes())
    vtext = "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in V.tolist())
    ftext = "".join(f"{len(f)} " + " ".join(map(str, f.tolist())) + "\n" for f in faces)
    out["mixed_ascii.ply"].write_text(head.format("ascii") + vtext + ftext)
    out["mixed.off"].write_text(f"OFF\n{len(V)} {len(k)} 0\n" + vtext + ftext)
    out["mixed.obj"].write_text("".join("v " + line for line in vtext.splitlines(True))
                                + "".join("f " + " ".join(str(x + 1) for x in f.tolist()) + "\n"
                                          for f in faces))
    return out, V, faces


def test_polygon_files_peak_memory_is_bounded(tmp_path):
    """``triangulate=True`` on mixed triangles and quads: at most 4x the file plus the outputs.

    The triangulation used to build sorted int64 keys of every polygon side and
    the PLY reader to gather the lists through large temporaries: 7.4 times the
    file for a binary PLY of 1M such faces. Binary PLY (the tightest case) and
    OBJ here; every format, on both parsing routes, in the slow test above.
    """
    files, V, faces = _polygon_files(tmp_path)
    want = ddg.triangulate_polygons(faces, V=V)
    for name in ("mixed.ply", "mixed.obj"):
        path = files[name]
        size = path.stat().st_size
        r = _peak(path)
        assert r["status"] == "ok", (name, r)
        assert r["out"] == V.nbytes + want.nbytes, (name, r)
        assert r["extra"] <= 4 * size + r["out"], (name, size, r, (r["extra"] - r["out"]) / size)
        np.testing.assert_array_equal(ddg.read_mesh(path, triangulate=True)[1], want)


@pytest.mark.slow
def test_out_of_address_space_is_a_file_format_error(tmp_path):
    """With RLIMIT_AS just above the file, a valid read fails as a ddgkit error (no traceback)."""
    files = _big_files(tmp_path)
    for name in ("mesh.off", "mesh.obj", "mesh.ply", "mesh.stl"):
        r = _peak(files[name], "limit")
        assert r["status"].startswith("FileFormatError") and "not enough memory" in r["status"], (
            name, r)


# -- chunked parsing reads what a whole-file parse reads -----------------------------------


def _text_samples():
    V, F = ddg.icosphere(1.0, 1)  # 42 vertices, 80 faces
    out = {}
    import pathlib
    import tempfile

    for label in TEXT_FORMATS:
        with tempfile.TemporaryDirectory() as d:
            p = pathlib.Path(d) / f"m{FORMATS[label][0]}"
            FORMATS[label][1](p, V, F)
            out[label] = (FORMATS[label][0], p.read_bytes())
    quads = b"".join(b"v %d %d 0\n" % (i % 3, i // 3) for i in range(9))
    out["obj quads, forward refs, continuations"] = (
        ".obj", b"f 1 2 5 4\n" + quads + b"f 2 3 6 \\\n 5\n# c\nf -4 -3 -2 \\\r\n -1\n")
    out["off polygons and comments"] = (
        ".off", b"OFF\n# c\n\n9 2 0\n" + quads.replace(b"v ", b"") + b"4 0 1 4 3 # q\n\n"
        b"5 1 2 5 4 3 255 0 0\n")
    return out


_SAMPLES = _text_samples()
_ENDS = {"lf": b"\n", "crlf": b"\r\n", "cr": b"\r"}


def _outcome(path, **kw):
    try:
        V, F = ddg.read_mesh(path, triangulate=True, **kw)
        return V.tolist(), F.tolist()
    except FileFormatError as exc:
        return str(exc), exc.line, exc.face, exc.vertex


@pytest.mark.parametrize("label", _SAMPLES)
@pytest.mark.parametrize("end", _ENDS)
@pytest.mark.parametrize("step", [1, 7, 64])
def test_chunked_reads_match_whole_reads(label, end, step, tmp_path, monkeypatch):
    """Valid files, and the same files with one bad line at the end or in the middle."""
    import ddgkit.io._common as common

    suffix, data = _SAMPLES[label]
    data = data.replace(b"\n", _ENDS[end])
    lines = data.split(_ENDS[end])
    middle = len(lines) // 2
    variants = {
        "valid": data,
        "bad last": data.rstrip() + _ENDS[end] + b"3 0 1 x" + _ENDS[end],
        "bad middle": _ENDS[end].join(lines[:middle] + [lines[middle] + b" x?"]
                                      + lines[middle + 1:]),
    }
    for what, text in variants.items():
        p = tmp_path / f"{what.replace(' ', '_')}{suffix}"
        p.write_bytes(text)
        monkeypatch.setattr(common, "CHUNK_MIN", 1 << 16)
        monkeypatch.setattr(common, "CHUNK_MAX", 1 << 25)
        whole = _outcome(p)
        monkeypatch.setattr(common, "CHUNK_MIN", step)
        monkeypatch.setattr(common, "CHUNK_MAX", step)
        assert _outcome(p) == whole, (label, end, what)
        if what == "valid":
            assert isinstance(whole[0], list), whole


def test_obj_forward_reference_past_the_last_vertex_across_chunks(tmp_path, monkeypatch):
    import ddgkit.io._common as common

    p = tmp_path / "fwd.obj"
    p.write_bytes(b"f 1 2 9\n" + b"v 0 0 0\n" * 4 + b"f 1 2 3\n")
    whole = _outcome(p)
    assert whole[0].endswith("fwd.obj:1: face 0 refers to vertex 9, but the file has 4 vertices")
    monkeypatch.setattr(common, "CHUNK_MIN", 3)
    monkeypatch.setattr(common, "CHUNK_MAX", 3)
    assert _outcome(p) == whole
