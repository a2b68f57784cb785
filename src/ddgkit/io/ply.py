"""Stanford PLY reading and writing, ASCII and binary (SCOPE S1)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import mesh_function
from ..errors import MeshError
from ._common import (
    CHUNK_MAX,
    PathLike,
    Text,
    all_space,
    as_flag,
    as_path,
    fail,
    format_floats,
    merge_coincident,
    reading,
    text_chunks,
    write_bytes,
)
from .polygons import polygon_triangles, validate_for_writing

__all__ = ["read_ply", "write_ply"]

#: PLY type names (both the original and the sized spellings) -> NumPy codes
_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}
_FORMATS = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}
_INDEX_NAMES = ("vertex_indices", "vertex_index")


@dataclass
class _Prop:
    name: str
    code: str  # NumPy type code of the value (or of the list items)
    count_code: str | None  # NumPy type code of the list length; None for scalars
    line: int


@dataclass
class _Element:
    name: str
    count: int
    line: int
    props: list[_Prop] = field(default_factory=list)

    def find(self, names: tuple[str, ...]) -> int | None:
        for i, p in enumerate(self.props):
            if p.name in names:
                return i
        return None


def read_ply(
    path: PathLike, *, triangulate: bool = False, merge_vertices: bool = False
) -> tuple[FloatArray, IndexArray]:
    r"""Vertices and triangles of a Stanford PLY file (ASCII or binary).

    The ``vertex`` element gives ``V`` from its ``x``, ``y`` and ``z``
    properties; the ``face`` element's list property ``vertex_indices`` (or
    ``vertex_index``) and the ``tristrips`` element give ``F``. A triangle
    strip :math:`(s_0, s_1, \dots)` with ``-1`` restarts yields, for
    :math:`t = 0, 1, \dots`,

    .. math::

        (s_t, s_{t+1}, s_{t+2}) \text{ for even } t, \qquad
        (s_{t+1}, s_t, s_{t+2}) \text{ for odd } t,

    so that every triangle keeps the strip's orientation.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read.
    triangulate : bool
        Fan-triangulate faces with more than three corners (see
        :func:`triangulate_polygons`). Without it such a face is an error.
    merge_vertices : bool
        Merge vertices with exactly equal coordinates (first occurrence kept,
        in order of appearance).

    Returns
    -------
    V : (n, 3) numpy.ndarray of float64
        Vertex positions, in file order.
    F : (m, 3) numpy.ndarray of int64
        Triangles as 0-based indices into ``V``: the faces in file order,
        then the triangles of the strips.

    Raises
    ------
    FileFormatError
        Header problems name ``path:line:`` (missing ``ply`` magic, unknown
        format, keyword or type, no ``x``/``y``/``z``, a property name
        repeated within an element, more than
        :data:`MAX_HEADER_DECLARATIONS` element/property lines, counts that
        need more lines or bytes than the file has, checked before
        allocating). Body
        problems name ``path:line:`` (ASCII) or ``path: byte N:`` (binary):
        a truncated or malformed row, a negative list length or one longer
        than the rest of the row, a non-finite
        coordinate, a face with fewer than 3 corners, a polygon without
        ``triangulate=True``, or an index out of range (``.face``,
        ``.vertex``). A header longer than 16 MiB (no ``end_header``
        within it) is refused. A FIFO, socket or device (refused unopened), a text line
        longer than 16 MiB, or arrays too large for the memory left (``not
        enough memory``; no ``MemoryError`` escapes) are FileFormatErrors too.
    OSError
        If the file cannot be opened.

    See Also
    --------
    write_ply, read_mesh

    Notes
    -----
    Properties may have any PLY type, in either spelling (``uchar`` or
    ``uint8``, ``float`` or ``float32``, ...); list lengths may have any
    integer type, and indices any integer type or a float type holding whole
    numbers. Other properties and other elements (including ones with list
    properties) are skipped. ``comment`` and ``obj_info`` lines are ignored.
    An ASCII file holds one element row per line. Degenerate strip triangles
    (two equal corners, used to join strips) are dropped. Bytes that are all
    whitespace after the last element are ignored. A header that declares
    zero vertices and faces is a valid empty mesh.

    Reading is O(bytes) time. The file is memory-mapped and its text parsed
    in chunks of whole lines (about 1/32 of the file each), so the peak
    memory is at most about 4 times the file's size, its mapped pages
    included, plus ``V`` and ``F`` (``docs/errors.md``, "Reliability
    guarantees").
    The rows of a binary element with list properties are located by their
    counts: that every row has row 0's shape (the usual case: every face a
    triangle) is proved by one vectorised comparison of the counts, and any
    other element is walked by one compiled pass (O(rows)). The list items
    are then copied into a small buffer a block of rows at a time (one
    strided copy of a view of the file per block, or, for rows of different
    shapes, a compiled pass), and each block, while in the cache, is bounded
    (integer indices: one unsigned maximum, which also finds negative ones)
    and widened into the result, so the index range check needs no pass of
    its own over the int64 indices.

    References
    ----------
    .. [1] G. Turk. The PLY polygon file format. Stanford University, 1994.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tri.ply"
    >>> _ = path.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
    ...     "property float y\nproperty float z\nproperty uchar red\nelement face 1\n"
    ...     "property list uchar int vertex_indices\nend_header\n"
    ...     "0 0 0 255\n1 0 0 0\n0 1 0 7\n3 0 1 2\n")
    >>> V, F = read_ply(path)
    >>> V.tolist(), F.tolist()
    ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [[0, 1, 2]])
    """
    p = as_path(path)
    triangulate = as_flag(triangulate, "triangulate")
    merge_vertices = as_flag(merge_vertices, "merge_vertices")
    with reading(p) as buf:
        V, F = _parse_ply(buf, p, triangulate)
        if merge_vertices:
            V, F = merge_coincident(V, F)
    return V, F


# -- header ---------------------------------------------------------------------


#: element and property declarations a header may have (comments are not counted):
#: real files have a few dozen; a cap keeps a hostile header from costing seconds
MAX_HEADER_DECLARATIONS = 10_000


#: a header longer than this (comments included) is refused
MAX_HEADER_BYTES = 1 << 24


def _parse_header(buf: np.ndarray, path: str) -> tuple[str, list[_Element], int, int]:
    """Format, elements, offset of the body and line number of ``end_header``.

    Reads at most :data:`MAX_HEADER_BYTES` of the file, doubling the prefix it
    searches for ``end_header``.
    """
    size = 1 << 12
    while True:
        data = buf[:size].tobytes()
        start = 3 if data.startswith(b"\xef\xbb\xbf") else 0
        if data[start:start + 3] != b"ply" or data[start + 3:start + 4] not in (b"\n", b"\r", b" "):
            fail(path, "not a PLY file: it does not start with the line 'ply'", line=1)
        k = _find_end_header(data, start, whole=size >= buf.size)
        if k >= 0:
            break
        if size >= buf.size:
            fail(path, "the header has no 'end_header' line", line=data.count(b"\n") + 1)
        if size >= MAX_HEADER_BYTES:
            fail(path, f"the header has no 'end_header' line in the first {size} bytes; this "
                 "is not a mesh file ddgkit reads", line=data.count(b"\n") + 1)
        size *= 2
    tail = k + 10
    while data[tail:tail + 1] == b" ":
        tail += 1
    if data[tail:tail + 2] == b"\r\n":
        body = tail + 2
    elif data[tail:tail + 1] in (b"\n", b"\r"):
        body = tail + 1
    else:
        body = tail
    # split on LF, CRLF and CR only: str.splitlines would also split at the
    # Latin-1 bytes 0x85, 0x1c-0x1e and at form feeds inside comments
    head = data[start:k].replace(b"\r\n", b"\n").replace(b"\r", b"\n")
    lines = head.decode("latin-1").split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    end_line = len(lines) + 1
    fmt: str | None = None
    elements: list[_Element] = []
    names: set[str] = set()  # property names of the current element
    declared = 0
    for no, raw in enumerate(lines, start=1):
        words = raw.split()
        if no == 1 or not words or words[0] in ("comment", "obj_info"):
            continue
        key = words[0]
        declared += 1
        if declared > MAX_HEADER_DECLARATIONS:
            fail(path, f"the header has more than {MAX_HEADER_DECLARATIONS} format, element "
                 "and property lines; this is not a mesh file ddgkit reads", line=no)
        if key == "format":
            if len(words) != 3 or words[1] not in _FORMATS:
                fail(path, f"unknown PLY format {raw.strip()!r}; expected 'format ascii 1.0', "
                     "'format binary_little_endian 1.0' or 'format binary_big_endian 1.0'",
                     line=no)
            fmt = words[1]
        elif key == "element":
            if len(words) != 3 or not (words[2].isascii() and words[2].isdigit()):
                fail(path, f"expected 'element <name> <count>', found {raw.strip()!r}", line=no)
            elements.append(_Element(words[1], int(words[2]), no))
            names = set()
        elif key == "property":
            if not elements:
                fail(path, "a property comes before any element", line=no)
            pname = words[-1]
            if len(words) in (3, 5) and pname in names:
                fail(path, f"element {elements[-1].name!r} declares property {pname!r} twice",
                     line=no)
            names.add(pname)
            if len(words) == 3 and words[1] != "list":
                code = _type(words[1], path, no)
                elements[-1].props.append(_Prop(words[2], code, None, no))
            elif len(words) == 5 and words[1] == "list":
                ccode = _type(words[2], path, no)
                if ccode[0] == "f":
                    fail(path, f"list length type {words[2]!r} is not an integer type", line=no)
                elements[-1].props.append(_Prop(words[4], _type(words[3], path, no), ccode, no))
            else:
                fail(path, f"expected 'property <type> <name>' or 'property list <count type> "
                     f"<type> <name>', found {raw.strip()!r}", line=no)
        else:
            fail(path, f"unknown header keyword {key!r}", line=no)
    if fmt is None:
        fail(path, "the header has no 'format' line", line=2)
    return fmt, elements, body, end_line


def _find_end_header(data: bytes, start: int, whole: bool) -> int:
    """Offset of the line ``end_header`` in ``data`` (a prefix unless ``whole``), or -1.

    An earlier comment may mention the word; in a prefix, a match near its end
    is not trusted (the line may go on).
    """
    pos = start
    while True:
        k = data.find(b"end_header", pos)
        if k < 0 or (not whole and k + 64 > len(data)):
            return -1
        before = data[k - 1:k] if k else b"\n"
        after = data[k + 10:k + 11]
        if before in (b"\n", b"\r") and after in (b"\n", b"\r", b"", b" "):
            return k
        pos = k + 10


def _type(name: str, path: str, line: int) -> str:
    if name not in _TYPES:
        fail(path, f"unknown property type {name!r}; expected one of {', '.join(_TYPES)}",
             line=line)
    return _TYPES[name]


# -- the whole file -------------------------------------------------------------------


def _parse_ply(buf: np.ndarray, path: str, triangulate: bool) -> tuple[FloatArray, IndexArray]:
    V, F, _ = _parse_ply_parts(buf, path, triangulate, False)
    return V, F


def parse_ply_polygons(buf: np.ndarray, path: str) -> tuple[FloatArray, np.ndarray, np.ndarray]:
    """``(V, flat, counts)``: the faces as read (triangle strips as triangles)."""
    V, flat, counts = _parse_ply_parts(buf, path, True, True)
    return V, flat, counts


def _parse_ply_parts(buf: np.ndarray, path: str, triangulate: bool,
                     keep: bool) -> tuple[FloatArray, np.ndarray, np.ndarray]:
    fmt, elements, body, end_line = _parse_header(buf, path)
    vert = next((e for e in elements if e.name == "vertex"), None)
    if vert is None:
        fail(path, "the header declares no 'vertex' element", line=end_line)
    xyz = [vert.find((c,)) for c in "xyz"]
    for c, i in zip("xyz", xyz, strict=True):
        if i is None or vert.props[i].count_code is not None:
            fail(path, f"the 'vertex' element has no scalar property {c!r}", line=vert.line)
    for e in elements:
        if e.name in ("face", "tristrips"):
            i = e.find(_INDEX_NAMES)
            if i is None or e.props[i].count_code is None:
                fail(path, f"the {e.name!r} element has no list property 'vertex_indices'",
                     line=e.line)
    xyz_i = [int(i) for i in xyz if i is not None]
    if fmt == "ascii":
        V, faces = _read_ascii(buf, path, elements, vert, xyz_i, body, end_line)
    else:
        V, faces = _read_binary(buf, path, elements, vert, xyz_i, body, _FORMATS[fmt] or "<")
    n = V.shape[0]
    F_parts = []
    flat_parts: list[np.ndarray] = [np.zeros(0, dtype=np.int64)]
    k_parts: list[np.ndarray] = [np.zeros(0, dtype=np.int64)]
    for name, flat, counts, where, bounds in sorted(faces, key=lambda f: f[0] != "face"):
        if name == "face" and keep:
            _faces(flat, counts, where, V, triangulate, bounds, keep=True)
            flat_parts.append(np.asarray(flat, dtype=np.int64))
            k_parts.append(np.asarray(counts, dtype=np.int64))
        elif name == "face":
            F_parts.append(_faces(flat, counts, where, V, triangulate, bounds))
        elif keep:
            S = _strips(flat, counts, where, n)
            flat_parts.append(np.asarray(S, dtype=np.int64).reshape(-1))
            k_parts.append(np.full(S.shape[0], 3, dtype=np.int64))
        else:
            F_parts.append(_strips(flat, counts, where, n))
    if keep:
        return V, np.concatenate(flat_parts), np.concatenate(k_parts)
    empty = np.zeros(0)
    if len(F_parts) == 1:
        return V, np.ascontiguousarray(F_parts[0], dtype=np.int64), empty
    F = np.concatenate(F_parts) if F_parts else np.zeros((0, 3), dtype=np.int64)
    return V, np.ascontiguousarray(F, dtype=np.int64), empty


def _read_binary(buf: np.ndarray, path: str, elements: list[_Element], vert: _Element,
                 xyz: list[int], body: int, order: str) -> tuple[FloatArray, list[tuple]]:
    rows = _BinaryBody(buf, path, elements, body, order)
    V = np.zeros((0, 3))
    faces: list[tuple] = []
    for e in elements:
        if e is vert:
            V = rows.vertices(e, xyz)
        elif e.name in ("face", "tristrips"):
            faces.append((e.name, *rows.lists(e, int(e.find(_INDEX_NAMES) or 0))))
        else:
            rows.skip(e)
    rows.finish()
    return V, faces


Where = Callable[[int], tuple[str, dict]]


def _faces(flat: np.ndarray, k: np.ndarray, where: Where, V: FloatArray,
           triangulate: bool, bounds: tuple[int, int] | None = None,
           keep: bool = False) -> IndexArray:
    """Triangles of the faces ``flat`` (``k`` corners each), checked against ``V``.

    ``bounds`` ``(lo, hi)``, a range the reader found to hold every index,
    spare a pass over ``flat`` when it lies in ``[0, n)``.
    """
    nv = V.shape[0]
    one = k.size > 0 and k.strides[0] == 0  # every face has k[0] corners (a broadcast view)
    few = np.flatnonzero(k[:1] < 3 if one else k < 3)
    if few.size:
        r = int(few[0])
        _fail_at(where, r, f"face {r} has {int(k[r])} corners; a face needs at least 3", face=r)
    if not triangulate:
        poly = np.flatnonzero(k[:1] != 3 if one else k != 3)
        if poly.size:
            r = int(poly[0])
            _fail_at(where, r, f"face {r} has {int(k[r])} corners, but ddgkit reads triangles; "
                     "pass triangulate=True to triangulate polygons", face=r)
    # one unsigned comparison finds indices < 0 and >= nv (int64 from every reader)
    inside = bounds is not None and 0 <= bounds[0] and bounds[1] < nv
    if not inside and bool((flat.view(np.uint64) >= nv).any()):
        i = int(np.flatnonzero((flat < 0) | (flat >= nv))[0])
        r = int(np.searchsorted(np.cumsum(k), i, side="right"))
        _fail_at(where, r, f"face {r} refers to vertex {int(flat[i])}, but the file has "
                 f"{nv} vertices", face=r, vertex=int(flat[i]))
    if keep:
        return flat
    if (k.size == 0 or int(k[0]) == 3) if one or k.size == 0 else bool(np.all(k == 3)):
        return flat.reshape(-1, 3)
    return polygon_triangles(flat, k, V)


def _strips(flat: np.ndarray, k: np.ndarray, where: Where, nv: int) -> IndexArray:
    """Triangles of strip rows (compiled, one pass; the error names the strip's row)."""
    from .._kernels.ply import strip_triangles

    if flat.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    F, i, r = strip_triangles(np.asarray(flat, dtype=np.int64), np.asarray(k, dtype=np.int64),
                              nv)
    if i >= 0:
        _fail_at(where, int(r), f"triangle strip {r} refers to vertex {int(flat[i])}, but the "
                 f"file has {nv} vertices", face=int(r), vertex=int(flat[i]))
    return F


def _fail_at(where: Where, row: int, text: str, **fields: Any) -> None:
    path, loc = where(row)
    fail(path, text, **loc, **fields)


def _as_indices(values: np.ndarray, code: str, report: Callable[[int, str], None],
                bounds: tuple[int, int] | None = None) -> np.ndarray:
    """``values`` as int64 indices (a strip restart stored as unsigned -1 becomes -1).

    ``bounds`` ``(lo, hi)``, when known, is a range holding every value (no
    restart among them).
    """
    if values.dtype.kind == "f":  # float-typed indices, and every ASCII value
        whole = np.isfinite(values) & (np.floor(values) == values)
        if not whole.all():
            i = int(np.flatnonzero(~whole)[0])
            report(i, f"vertex index {float(values[i])!r} is not a whole number")
    out = values.astype(np.int64, copy=False)  # a copy unless gathered as int64 already
    if code == "u4" and bounds is None:  # a strip restart written as unsigned -1
        out[out == 0xFFFFFFFF] = -1
    return out


# -- ASCII body ------------------------------------------------------------------------


def _read_ascii(buf: np.ndarray, path: str, elements: list[_Element], vert: _Element,
                xyz: list[int], body: int, end_line: int) -> tuple[FloatArray, list[tuple]]:
    """Vertices and face lists of an ASCII body, one row per non-blank line, chunk by chunk."""
    # every row takes at least 2 bytes (a value and a line end): a count the file
    # cannot hold fails before anything is read
    avail, total = buf.size - body, 0
    for e in elements:
        total += e.count
        if total and 2 * total - 1 > avail:
            if avail <= CHUNK_MAX:
                have = sum(t.nonblank().size for t in text_chunks(buf, path, start=body,
                                                                 comments=False))
                shown = f"only {have} lines follow the header in all"
            else:
                shown = f"only {avail} bytes follow the header (at least {2 * total - 1} needed)"
            fail(path, f"the header declares {e.count} {e.name!r} rows (line {e.line}), but "
                 f"{shown}", line=end_line)
    V_parts: list[np.ndarray] = [np.zeros((0, 3))]
    lists: dict[int, list[tuple[np.ndarray, np.ndarray, np.ndarray]]] = {
        j: [] for j, e in enumerate(elements) if e.name in ("face", "tristrips")}
    ei, done, seen = 0, 0, 0  # current element, its rows read, lines read in all
    for text in text_chunks(buf, path, start=body, line0=end_line, comments=False):
        lines = text.nonblank()
        at = 0
        while at < lines.size:
            if ei == len(elements):
                text.fail_line(int(lines[at]),
                               "unexpected data after the last element the header declares")
            e = elements[ei]
            el = lines[at:at + e.count - done]
            if e is vert:
                V_parts.append(_ascii_vertices(text, el, e, xyz, done))
            elif ei in lists:
                lists[ei].append(_ascii_lists(text, el, e, int(e.find(_INDEX_NAMES) or 0), done))
            at += el.size
            done += el.size
            if done == e.count:
                ei, done = ei + 1, 0
        seen += lines.size
    while ei < len(elements) and elements[ei].count == done:  # trailing empty elements
        ei, done = ei + 1, 0
    if ei < len(elements):
        e = elements[ei]
        fail(path, f"the header declares {e.count} {e.name!r} rows (line {e.line}), but only "
             f"{seen} lines follow the header in all", line=end_line)
    faces = []
    for j, parts in lists.items():
        flat = np.concatenate([np.zeros(0, dtype=np.int64)] + [q[0] for q in parts])
        k = np.concatenate([np.zeros(0, dtype=np.int64)] + [q[1] for q in parts])
        line = np.concatenate([np.zeros(0, dtype=np.int64)] + [q[2] for q in parts])

        def where(r: int, line: np.ndarray = line) -> tuple[str, dict]:
            return path, {"line": int(line[r])}
        faces.append((elements[j].name, flat, k, where, None))
    return np.concatenate(V_parts), faces


def _ascii_rows(text: Text, el: np.ndarray, e: _Element, row0: int):
    """Tokens, parsed values and per-property token positions of rows ``row0, ...``."""
    tok = text.tokens(el, text.first[el])
    vals = np.zeros(0)
    if el.size:
        # integer rows (faces, strips) parse faster and exactly as int64
        integral = all(p.code[0] != "f" for p in e.props)
        if integral:
            vals = tok.parse(None, np.int64, "value", strict=False)
        if vals.size != tok.ts.size:
            vals = tok.parse(None, np.float64, f"{e.name!r} value")
    cur = np.zeros(el.size, dtype=np.int64)
    where_prop: list[tuple[np.ndarray, np.ndarray | None]] = []
    for p in e.props:
        short = np.flatnonzero(cur >= tok.count)
        if short.size:
            r = int(short[0])
            tok.fail_row(r, f"{e.name!r} row {row0 + r} has {int(tok.count[r])} values; "
                         f"property {p.name!r} is missing")
        g = tok.row_first + cur
        if p.count_code is None:
            where_prop.append((g, None))
            cur += 1
        else:
            n = vals[g]
            bad = np.flatnonzero((n < 0) | (np.floor(n) != n))
            if bad.size:
                r = int(bad[0])
                tok.fail_token(int(g[r]), f"list length {float(n[r])!r} of {p.name!r} is not a "
                               "non-negative integer")
            left = tok.count - cur - 1
            # longer than the whole row: refused here, before cur + n can wrap (a
            # length that saturates int64); shorter shortfalls get the row message below
            over = np.flatnonzero(n > tok.count)
            if over.size:
                r = int(over[0])
                big = n[r] >= np.iinfo(np.int64).max
                shown = "2^63 - 1 or more" if big else repr(n[r].item())
                tok.fail_token(int(g[r]), f"list length {shown} of {p.name!r} exceeds the "
                               f"{int(left[r])} values left on {e.name!r} row {row0 + r}")
            n = n.astype(np.int64)
            where_prop.append((g + 1, n))
            cur += 1 + n
    extra = np.flatnonzero(cur != tok.count)
    if extra.size:
        r = int(extra[0])
        tok.fail_row(r, f"{e.name!r} row {row0 + r} has {int(tok.count[r])} values; the header "
                     f"declares {int(cur[r])}")
    return tok, vals, where_prop


def _ascii_vertices(text: Text, el: np.ndarray, e: _Element, xyz: list[int],
                    row0: int) -> FloatArray:
    tok, vals, wp = _ascii_rows(text, el, e, row0)
    V = np.stack([vals[wp[i][0]] for i in xyz], axis=1).astype(np.float64)
    bad = ~np.isfinite(V).all(axis=1)
    if bad.any():
        r = int(np.flatnonzero(bad)[0])
        tok.fail_row(r, f"vertex {row0 + r} has a non-finite coordinate ({V[r].tolist()})",
                     vertex=row0 + r)
    return np.ascontiguousarray(V)


def _ascii_lists(text: Text, el: np.ndarray, e: _Element, i: int,
                 row0: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flat list ``i`` of rows ``row0, ...``, its lengths and each row's line number."""
    tok, vals, wp = _ascii_rows(text, el, e, row0)
    first, k = wp[i]
    assert k is not None  # a list property
    total = int(k.sum())
    row = np.repeat(np.arange(k.size), k)
    starts = np.concatenate([[0], np.cumsum(k)[:-1]]).astype(np.int64)
    g = np.repeat(first, k) + (np.arange(total) - starts[row])
    flat = _as_indices(vals[g], e.props[i].code, lambda j, msg: tok.fail_token(int(g[j]), msg))
    return flat, k, text.lines_of(el)


# -- binary body ------------------------------------------------------------------------


def _gather(buf: np.ndarray, offsets: np.ndarray, dtype: np.dtype) -> np.ndarray:
    """Values of ``dtype`` at the byte ``offsets`` (a million at a time: bounded temporaries)."""
    size = dtype.itemsize
    if size == 1:
        return buf[offsets].view(dtype)
    out = np.empty(offsets.size, dtype=dtype)
    step = 1 << 20
    for a in range(0, offsets.size, step):
        at = offsets[a:a + step, None] + np.arange(size)
        out[a:a + step] = np.ascontiguousarray(buf[at]).view(dtype).ravel()
    return out


#: bytes of list items copied per block from a binary element with rows of different shapes
_PACK_BYTES = 1 << 23

#: bytes of list items converted per block from an element whose rows all have one shape
#: (a block stays in the cache between its copy, its bounds and its widening)
_BLOCK_BYTES = 1 << 19


class _EvenStarts:
    """Start offsets ``first + step * r`` of ``size`` rows of one size, never materialised.

    Stands in for the array of row starts where every row has the same size:
    an integer index gives one offset, a slice an int64 array of them.
    """

    __slots__ = ("first", "step", "size")

    def __init__(self, first: int, step: int, size: int) -> None:
        self.first, self.step, self.size = first, step, size

    def __getitem__(self, key: int | slice) -> Any:
        if isinstance(key, slice):
            rows = range(self.size)[key]
            return self.first + self.step * np.arange(rows.start, rows.stop, rows.step,
                                                      dtype=np.int64)
        r = int(key) + (self.size if key < 0 else 0)
        if not 0 <= r < self.size:
            raise IndexError(key)
        return self.first + self.step * r


class _BinaryBody:
    """Rows of a binary body, element after element."""

    def __init__(self, buf: np.ndarray, path: str, elements: list[_Element], body: int,
                 order: str) -> None:
        self.data = self.buf = buf
        self.path, self.order, self.off = path, order, body
        need = 0
        for e in elements:
            need += e.count * self._min_row(e)
            if need > buf.size - body:
                fail(path, f"the header declares {e.count} {e.name!r} rows (line {e.line}), "
                     f"which need at least {need} bytes, but the body has "
                     f"{buf.size - body}", offset=body)

    def _dt(self, code: str) -> np.dtype:
        return np.dtype(self.order + code)

    def _min_row(self, e: _Element) -> int:
        return sum(np.dtype(p.count_code or p.code).itemsize for p in e.props)

    def _truncated(self, e: _Element, row: int, at: int) -> None:
        fail(self.path, f"the file ends inside {e.name!r} row {row} of {e.count} "
             f"(file size {self.buf.size} bytes)", offset=at)

    def _layout(self, e: _Element) -> tuple[Any, np.ndarray]:
        """Start offset of every row and the length of each list property.

        Rows of one size give their starts as an :class:`_EvenStarts`.
        """
        lists = [j for j, p in enumerate(e.props) if p.count_code is not None]
        n, size = e.count, self.buf.size
        if not lists:
            row = self._min_row(e)
            avail = (size - self.off) // row if row else n
            if avail < n:
                self._truncated(e, avail, self.off + avail * row)
            starts = _EvenStarts(self.off, row, n)
            self.off += row * n
            return starts, np.zeros((n, 0), dtype=np.int64)
        if n == 0:
            return np.zeros(0, dtype=np.int64), np.zeros((0, len(lists)), dtype=np.int64)
        from .._kernels.ply import walk

        props = e.props
        sizes, csizes = self._sizes(e)
        csigned = np.array([bool(p.count_code and p.count_code[0] == "i") for p in props])
        uniform = self._uniform(e, sizes, csizes, csigned)
        if uniform is not None:
            return uniform
        status, row, at, value, prop, end, starts, lens = walk(
            self.buf, self.off, n, sizes, csizes, csigned, self.order == ">")
        if status in (1, 2):
            self._truncated(e, int(row), int(at))
        if status == 3:
            fail(self.path, f"{e.name!r} row {row}: list {props[prop].name!r} has negative "
                 f"length {value}", offset=int(at))
        self.off = int(end)
        return starts, lens

    def _uniform(self, e: _Element, sizes: np.ndarray, csizes: np.ndarray,
                 csigned: np.ndarray) -> tuple[_EvenStarts, np.ndarray] | None:
        """:meth:`_layout` without the row walk when every row has row 0's shape, else None.

        Row 0's list counts give a row size ``R``. If every row had that
        shape, row ``r`` would start at ``off + r R``; reading the counts at
        those places as one strided view and finding them all equal to row
        0's proves it (by induction over the rows), in one vectorised pass.
        """
        from .._kernels.ply import walk

        n = e.count
        status, _, _, _, _, end, _, first = walk(self.buf, self.off, 1, sizes, csizes,
                                                 csigned, self.order == ">")
        R = int(end) - self.off
        if status != 0 or R <= 0 or self.off + n * R > self.buf.size:
            return None
        rows = np.frombuffer(self.buf, np.dtype(self._fields(e, first)), n, self.off)
        for q, p in enumerate(e.props):
            if p.count_code is not None and not bool(
                    (rows[f"c{q}"] == rows[f"c{q}"][0]).all()):
                return None
        starts = _EvenStarts(self.off, R, n)
        self.off += n * R
        return starts, np.broadcast_to(first, (n, first.shape[1]))

    def _fields(self, e: _Element, lens: np.ndarray) -> list[tuple]:
        """Structured dtype of a row with list lengths ``lens[0]``.

        Field ``p<i>`` is property ``i``, ``c<i>`` its list count.
        """
        fields: list[tuple] = []
        j = 0
        for q, prop in enumerate(e.props):
            if prop.count_code is None:
                fields.append((f"p{q}", self._dt(prop.code)))
            else:
                length = int(lens[0, j]) if lens.shape[0] else 0
                fields += [(f"c{q}", self._dt(prop.count_code)),
                           (f"p{q}", self._dt(prop.code), (length,))]
                j += 1
        return fields

    def _sizes(self, e: _Element) -> tuple[np.ndarray, np.ndarray]:
        """Bytes of each property's value (or list item) and of its list count (0: scalar)."""
        sizes = np.array([np.dtype(p.code).itemsize for p in e.props], dtype=np.int64)
        csizes = np.array([np.dtype(p.count_code).itemsize if p.count_code else 0
                           for p in e.props], dtype=np.int64)
        return sizes, csizes

    def _prop_offsets(self, e: _Element, starts: np.ndarray, lens: np.ndarray,
                      i: int) -> np.ndarray:
        acc = np.array(starts, dtype=np.int64)
        j = 0
        for p in e.props[:i]:
            if p.count_code is None:
                acc += np.dtype(p.code).itemsize
            else:
                acc += np.dtype(p.count_code).itemsize + lens[:, j] * np.dtype(p.code).itemsize
                j += 1
        return acc

    def skip(self, e: _Element) -> None:
        self._layout(e)

    def finish(self) -> None:
        if not all_space(self.buf, self.off):
            fail(self.path, f"{self.buf.size - self.off} unexpected bytes after the last element "
                 "the header declares", offset=self.off)

    def _fixed(self, e: _Element, starts: Any, lens: np.ndarray) -> np.ndarray | None:
        """The element as one structured array (a view of the file), or None.

        None unless every row has the same list lengths. Field ``p<i>`` is
        property ``i``.
        """
        if lens.shape[1] and lens.strides[0] and not bool((lens == lens[:1]).all()):
            return None
        at = int(starts[0]) if starts.size else self.off
        return np.frombuffer(self.buf, np.dtype(self._fields(e, lens)), e.count, at)

    def vertices(self, e: _Element, xyz: list[int]) -> FloatArray:
        starts, lens = self._layout(e)
        rows = self._fixed(e, starts, lens)
        V = np.empty((e.count, 3))  # filled column by column: no temporary copies
        codes = {e.props[i].code for i in xyz}
        # the values whose finiteness is checked: V, or the file's own narrower floats
        check: np.ndarray | None = V
        if rows is not None and xyz == list(range(xyz[0], xyz[0] + 3)) and len(codes) == 1:
            # x, y, z side by side (the usual layout): one (n, 3) view, one converting copy
            dt, fields = self._dt(codes.pop()), rows.dtype.fields
            assert fields is not None  # a structured dtype
            at = (int(starts[0]) if starts.size else self.off) + fields[f"p{xyz[0]}"][1]
            src = np.ndarray((e.count, 3), dt, buffer=self.buf, offset=at,
                             strides=(rows.dtype.itemsize, dt.itemsize))
            V[...] = src
            if dt.kind != "f":
                check = None  # integer coordinates are finite
            elif dt.isnative and dt.itemsize < 8:
                check = src  # float32 (or 16): half the bytes of V, same verdict
            xyz = []
        for c, i in enumerate(xyz):
            if rows is not None:
                V[:, c] = rows[f"p{i}"]
            else:
                V[:, c] = _gather(self.buf, self._prop_offsets(e, starts, lens, i),
                                  self._dt(e.props[i].code))
        if check is not None and not bool(np.isfinite(check).all()):
            r = int(np.flatnonzero(~np.isfinite(V).all(axis=1))[0])
            fail(self.path, f"vertex {r} has a non-finite coordinate ({V[r].tolist()})",
                 offset=int(starts[r]), vertex=r)
        return V

    def lists(self, e: _Element, i: int):
        starts, lens = self._layout(e)
        p = e.props[i]
        assert p.count_code is not None  # called for list properties only
        j = sum(1 for q in e.props[:i] if q.count_code is not None)
        k = lens[:, j] if lens.size else np.zeros(e.count, dtype=np.int64)
        csize, isz = np.dtype(p.count_code).itemsize, np.dtype(p.code).itemsize
        L = int(k[0]) if k.size else 0
        rows = self._fixed(e, starts, lens) if L > 0 else None

        def item(t: int) -> int:  # the byte offset of item t (for messages only)
            if rows is not None:
                r, within = t // L, t % L
            else:
                ends = np.cumsum(k)
                r = int(np.searchsorted(ends, t, side="right"))
                within = t - int(ends[r] - k[r])
            first = self._prop_offsets(e, starts[r:r + 1], lens[r:r + 1], i)
            return int(first[0]) + csize + within * isz

        def report(t: int, msg: str) -> None:
            fail(self.path, msg, offset=item(t))
        dt = self._dt(p.code)
        integral = p.code[0] != "f"
        # integer items are bounded by one reduction: the greatest of them read as
        # unsigned (a negative one reads as 2^(bits-1) or more)
        udt = np.dtype(f"{dt.byteorder}u{isz}") if integral else dt
        vals = np.empty(int(k.sum()) if rows is None else e.count * L,
                        dtype=np.int64 if integral else np.float64)
        top = -1  # the greatest item read as unsigned (-1: none yet)
        if rows is not None:
            # every row has the same layout: the items of row r are the L * isz bytes at
            # at + r R. A block of rows at a time, their bytes are copied into one
            # buffer (one void item per row), bounded and widened while in the cache
            fields = rows.dtype.fields
            assert fields is not None  # a structured dtype
            at = (int(starts[0]) if starts.size else self.off) + fields[f"p{i}"][1]
            items = np.ndarray((e.count,), np.dtype(f"V{L * isz}"), buffer=self.buf,
                               offset=at, strides=(rows.dtype.itemsize,))
            step = max(1, _BLOCK_BYTES // (L * isz))
            tmp = np.empty(min(step, e.count), dtype=items.dtype)
            for a in range(0, e.count, step):
                b = min(a + step, e.count)
                block = tmp[:b - a]
                block[...] = items[a:b]
                got = block.view(dt)
                if integral:
                    top = max(top, int(got.view(udt).max()))
                vals[a * L:b * L] = got
            del tmp
        else:
            # rows of different shapes: a compiled pass copies the items' bytes, a
            # block of rows at a time, into one buffer; NumPy bounds and converts each
            # block into the int64 (float64 for float-typed indices) array returned
            from .._kernels.ply import pack

            longest = int(k.max()) if k.size else 0
            raw = np.empty(max(_PACK_BYTES, longest * isz), dtype=np.uint8)
            sizes, csizes = self._sizes(e)
            # rows of one shape come here only with empty lists (L == 0): nothing to copy,
            # and their starts are no array for the compiled pass
            row, at = (0, 0) if vals.size else (e.count, 0)
            while row < e.count:
                row, nbytes = pack(self.buf, starts, lens, sizes, csizes, i, row, raw)
                got = raw[:nbytes].view(dt)
                if integral and got.size:
                    top = max(top, int(got.view(udt).max()))
                vals[at:at + got.size] = got
                at += got.size
            del raw
        # [0, top] holds every index when no item is negative; an unsigned 0xFFFFFFFF
        # is a strip restart (-1)
        if p.code[0] == "i":
            nonneg = 0 <= top < 1 << (8 * isz - 1)
        else:
            nonneg = 0 <= top and not (p.code == "u4" and top == 0xFFFFFFFF)
        bounds = (0, top) if integral and nonneg else None
        flat = _as_indices(vals, p.code, report, bounds)
        # ``where`` keeps no row starts alive: they are walked again for a message only
        body, n = (int(starts[0]) if starts.size else self.off), e.count

        def where(r: int) -> tuple[str, dict]:
            return self.path, {"offset": self._row_start(e, body, n, r)}
        return flat, k, where, bounds

    def _row_start(self, e: _Element, body: int, n: int, r: int) -> int:
        """The byte offset of row ``r`` of ``e``, whose ``n`` rows start at ``body``."""
        from .._kernels.ply import walk

        sizes, csizes = self._sizes(e)
        csigned = np.array([bool(p.count_code and p.count_code[0] == "i") for p in e.props])
        starts = walk(self.buf, body, min(r + 1, n), sizes, csizes, csigned,
                      self.order == ">")[6]
        return int(starts[r])


# -- writer --------------------------------------------------------------------------------


@mesh_function
def write_ply(path: PathLike, V: ArrayLike, F: ArrayLike, *, binary: bool = True) -> None:
    r"""Write a triangle mesh as a PLY file (binary little-endian or ASCII).

    The file declares

    .. math::

        \texttt{element vertex } n:\ (x, y, z) \in \texttt{double}^3, \qquad
        \texttt{element face } m:\ \texttt{list uchar int vertex\_indices}.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (overwritten).
    V : (n, 3) array_like of float
        Vertex positions; must be finite.
    F : (m, 3) array_like of int
        Triangles as 0-based indices into ``V``.
    binary : bool
        ``True`` (default) writes ``binary_little_endian``, ``False`` ASCII.

    Returns
    -------
    None

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed, ``V`` is not finite, ``F`` refers to a
        vertex that does not exist, or there are more vertices than a 32-bit
        ``int`` index can address.

    See Also
    --------
    read_ply, write_mesh

    Notes
    -----
    Both forms are lossless: binary stores float64, and ASCII writes the
    shortest decimal that reads back to the same float64.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tri.ply"
    >>> write_ply(path, [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], binary=False)
    >>> print(path.read_text().split("end_header\n")[1], end="")
    0.0 0.0 0.0
    1.0 0.0 0.0
    0.0 1.0 0.0
    3 0 1 2
    """
    p = as_path(path)
    binary = as_flag(binary, "binary")
    V, F = validate_for_writing(V, F)
    if V.shape[0] > np.iinfo(np.int32).max:
        raise MeshError(f"PLY 'int' indices address at most {np.iinfo(np.int32).max} vertices, "
                        f"got {V.shape[0]}")
    fmt = "binary_little_endian" if binary else "ascii"
    header = (f"ply\nformat {fmt} 1.0\ncomment written by ddgkit\n"
              f"element vertex {V.shape[0]}\nproperty double x\nproperty double y\n"
              f"property double z\nelement face {F.shape[0]}\n"
              "property list uchar int vertex_indices\nend_header\n").encode("ascii")
    if binary:
        rows = np.zeros(F.shape[0], dtype=[("k", "u1"), ("i", "<i4", (3,))])
        rows["k"] = 3
        rows["i"] = F
        body = V.astype("<f8").tobytes() + rows.tobytes()
    else:
        body = (("%s %s %s\n" * V.shape[0]) % tuple(format_floats(V))
                + ("3 %d %d %d\n" * F.shape[0]) % tuple(F.ravel().tolist())).encode("ascii")
    write_bytes(p, header + body)

