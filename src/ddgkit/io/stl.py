"""STL reading and writing, ASCII and binary (SCOPE S1)."""

from __future__ import annotations

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import mesh_function
from ..errors import MeshError
from ._common import (
    PathLike,
    Text,
    as_flag,
    as_path,
    fail,
    format_floats,
    merge_coincident,
    reading,
    show,
    text_chunks,
    write_bytes,
)
from .polygons import validate_for_writing

__all__ = ["read_stl", "write_stl"]

_RECORD = np.dtype([("normal", "<f4", (3,)), ("vertices", "<f4", (3, 3)), ("attr", "<u2")])
_KEYWORDS = (b"solid", b"facet", b"outer", b"vertex", b"endloop", b"endfacet", b"endsolid")
#: the lines of one facet, as indices into _KEYWORDS
_FACET = np.array([1, 2, 3, 3, 3, 4, 5])


def read_stl(path: PathLike, *, merge_vertices: bool = False) -> tuple[FloatArray, IndexArray]:
    r"""Vertices and triangles of an STL file (ASCII or binary).

    Each facet of the file becomes one triangle with three vertices of its
    own, so by default ``V`` has ``3 m`` rows and

    .. math::

        F = \begin{pmatrix} 0 & 1 & 2 \\ 3 & 4 & 5 \\ \vdots \end{pmatrix}.

    With ``merge_vertices=True``, vertices with exactly equal coordinates are
    merged (``numpy.unique`` on the rows, keeping the order of first
    appearance), which recovers the connectivity of a watertight mesh.

    Parameters
    ----------
    path : str or os.PathLike
        The file to read.
    merge_vertices : bool
        Merge exactly coincident vertices (no tolerance: points that differ
        in the last bit stay apart; ``-0.0`` and ``0.0`` are merged).

    Returns
    -------
    V : (n, 3) numpy.ndarray of float64
        Vertex positions (binary STL stores float32; they are widened exactly).
    F : (m, 3) numpy.ndarray of int64
        One triangle per facet, in file order. The stored facet normals are
        ignored; the orientation is the vertex order.

    Raises
    ------
    FileFormatError
        ASCII: ``path:line:`` for a line out of the
        ``solid / facet / outer loop / vertex x3 / endloop / endfacet /
        endsolid`` order, a ``vertex`` without exactly 3 numbers, a field
        that is not a number, a non-finite coordinate or a missing
        ``endsolid``. Binary: ``path: byte N:`` for a file shorter than its
        84-byte header or whose size is not ``84 + 50 * count`` (a truncated
        file; nothing is allocated from the count), or a non-finite
        coordinate. A FIFO, socket or device (refused unopened), a text line
        longer than 16 MiB, or arrays too large for the memory left (``not
        enough memory``; no ``MemoryError`` escapes) are FileFormatErrors too.
    OSError
        If the file cannot be opened.

    See Also
    --------
    write_stl, read_mesh

    Notes
    -----
    A file is binary when its size is exactly ``84 + 50 * count`` for the
    facet count stored at byte 80, even if its 80-byte header starts with
    ``solid`` (several exporters write that). Otherwise a file whose first
    word is ``solid`` and that holds no NUL byte near the start is ASCII;
    anything else is treated as a (damaged) binary file. Several ``solid``
    blocks in one ASCII file are read one after another. Keywords are
    matched case-insensitively and the text after ``facet`` is not checked.
    A ``solid`` block without facets, or a binary file with facet count 0,
    is a valid empty mesh.

    Reading is O(bytes) time. The file is memory-mapped and its text parsed
    in chunks of whole lines (about 1/32 of the file each), so the peak
    memory is at most about 4 times the file's size, its mapped pages
    included, plus ``V`` and ``F`` (``docs/errors.md``, "Reliability
    guarantees").

    References
    ----------
    .. [1] 3D Systems. StereoLithography Interface Specification. 3D Systems
           Inc., Valencia, CA, 1988.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "two.stl"
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
    >>> write_stl(path, V, [[0, 1, 2], [2, 1, 3]])
    >>> read_stl(path)[0].shape
    (6, 3)
    >>> V2, F2 = read_stl(path, merge_vertices=True)
    >>> V2.shape, F2.tolist()
    ((4, 3), [[0, 1, 2], [2, 1, 3]])
    """
    p = as_path(path)
    merge_vertices = as_flag(merge_vertices, "merge_vertices")
    with reading(p) as buf:
        if _is_binary(buf):
            V = _parse_binary(buf, p)
        else:
            V = _parse_ascii(buf, p)
        F = np.arange(V.shape[0], dtype=np.int64).reshape(-1, 3)
        if merge_vertices:
            V, F = merge_coincident(V, F)
    return V, F


def _is_binary(buf: np.ndarray) -> bool:
    if buf.size >= 84:
        count = int(np.frombuffer(buf, "<u4", 1, 80)[0])
        if buf.size == 84 + 50 * count:
            return True
    data = buf[:4096].tobytes()
    head = data[3:] if data.startswith(b"\xef\xbb\xbf") else data
    ascii_like = head.lstrip()[:5].lower() == b"solid" and b"\x00" not in data
    return not ascii_like


def _parse_binary(buf: np.ndarray, path: str) -> FloatArray:
    size = buf.size
    if size < 84:
        fail(path, f"the file ends inside the 84-byte binary STL header ({size} bytes; "
             "an ASCII STL starts with 'solid')", offset=size)
    count = int(np.frombuffer(buf, "<u4", 1, 80)[0])
    need = 84 + 50 * count
    if size < need:
        whole = (size - 84) // 50
        fail(path, f"the file ends inside facet {whole} of the {count} its header declares "
             f"({need} bytes expected, {size} found)", offset=84 + 50 * whole)
    if size > need:
        fail(path, f"{size - need} unexpected bytes after the last of the {count} facets "
             "the header declares", offset=need)
    rec = np.frombuffer(buf, _RECORD, count, 84)
    V = np.empty((3 * count, 3))
    V.reshape(count, 3, 3)[...] = rec["vertices"]  # one converting copy from the file
    # float32 values cannot overflow a float64 sum: it is finite exactly when every value is
    if not np.isfinite(V.sum()):
        r = int(np.flatnonzero(~np.isfinite(V).all(axis=1))[0])
        f = r // 3
        fail(path, f"facet {f} has a non-finite vertex ({V[r].tolist()})",
             offset=84 + 50 * f + 12 + 12 * (r % 3), face=f)
    return V


def _parse_ascii(buf: np.ndarray, path: str) -> FloatArray:
    """The vertices of an ASCII STL, chunk by chunk (the facet pattern runs across chunks)."""
    V_parts: list[np.ndarray] = [np.zeros((0, 3))]
    nb = nm = 0  # facet lines and solid / endsolid lines so far
    last: tuple[Text, int] | None = None
    # keywords are matched case-insensitively (some exporters write 'SOLID');
    # lowering ASCII letters leaves numbers such as 1E5 or NaN meaning the same
    for text in text_chunks(buf, path, comments=False, lower=True):
        lines = text.nonblank()
        if lines.size == 0:
            continue
        code = text.keyword_codes(_KEYWORDS, lines)
        if last is None and code[0] != 0:
            first = show(text.token_text(int(lines[0])))
            text.fail_line(int(lines[0]), f"expected 'solid', found {first}")
        last = (text, int(lines[-1]))
        _check_order(text, lines, code, nb, nm)
        body = (code != 0) & (code != 6)
        vl = lines[code == 3]
        if vl.size:
            V_parts.append(_vertex_lines(text, vl, sum(p.shape[0] for p in V_parts)))
        nb += int(np.count_nonzero(body))
        nm += lines.size - int(np.count_nonzero(body))
    if last is not None and (nm % 2 == 1 or nb % 7):
        fail(path, "the file ends without 'endsolid' (truncated?)",
             line=last[0].line_of(last[1]))
    return np.concatenate(V_parts)


def _check_order(text: Text, lines: np.ndarray, code: np.ndarray, nb: int, nm: int) -> None:
    """Facet lines follow the 7-line pattern; 'solid' and 'endsolid' alternate between facets.

    ``nb`` facet lines and ``nm`` solid / endsolid lines come before this chunk.
    """
    is_solid, is_end = code == 0, code == 6
    body = ~(is_solid | is_end)
    seq = code[body]
    expect = _FACET[(nb + np.arange(seq.size)) % 7]
    wrong = np.flatnonzero(seq != expect)
    before = nb + np.cumsum(body) - body  # facet lines before each line
    marks = np.flatnonzero(~body)
    marks_ok = (before[marks] % 7 == 0)
    alt = np.where((nm + np.arange(marks.size)) % 2 == 0, 0, 6)
    bad_mark = np.flatnonzero(~marks_ok | (code[marks] != alt))
    first_bad = []
    if wrong.size:
        first_bad.append((int(np.flatnonzero(body)[wrong[0]]), _KEYWORDS[expect[wrong[0]]]))
    if bad_mark.size:
        j = int(marks[bad_mark[0]])
        want = (_KEYWORDS[_FACET[before[j] % 7]] if not marks_ok[bad_mark[0]]
                else _KEYWORDS[int(alt[bad_mark[0]])])
        first_bad.append((j, want))
    if first_bad:
        j, want = min(first_bad)
        text.fail_line(int(lines[j]), f"expected {want.decode()!r}, found "
                       f"{show(text.token_text(int(lines[j])))}")


def _vertex_lines(text: Text, vl: np.ndarray, row0: int) -> FloatArray:
    """Vertices ``row0, ...`` from the 'vertex' lines ``vl`` of one chunk."""
    tok = text.tokens(vl, text.first[vl] + len(b"vertex"))
    wrong_n = np.flatnonzero(tok.count != 3)
    if wrong_n.size:
        r = int(wrong_n[0])
        tok.fail_row(r, f"a 'vertex' line needs 3 coordinates, found {int(tok.count[r])}")
    V = tok.parse(None, np.float64, "coordinate").reshape(-1, 3)
    bad = ~np.isfinite(V).all(axis=1)
    if bad.any():
        r = int(np.flatnonzero(bad)[0])
        f = (row0 + r) // 3
        tok.fail_row(r, f"facet {f} has a non-finite vertex ({V[r].tolist()})", face=f)
    return np.ascontiguousarray(V)


def _unit_normals(V: FloatArray, F: IndexArray) -> FloatArray:
    P = V[F]
    # scale each triangle to unit size first so that the cross product of
    # huge (or tiny) coordinates neither overflows nor underflows
    scale = np.abs(P).max(axis=(1, 2))
    scale[scale == 0] = 1.0
    P = P / scale[:, None, None]
    N = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    norm = np.linalg.norm(N, axis=1, keepdims=True)
    return np.divide(N, norm, out=np.zeros_like(N), where=norm > 0)


@mesh_function
def write_stl(path: PathLike, V: ArrayLike, F: ArrayLike, *, binary: bool = True) -> None:
    r"""Write a triangle mesh as an STL file (binary or ASCII).

    Each triangle becomes a facet with its three corner positions and the
    unit normal

    .. math::

        n = \frac{(p_1 - p_0) \times (p_2 - p_0)}{\lVert (p_1 - p_0) \times (p_2 - p_0) \rVert}

    (zero for a zero-area triangle).

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (overwritten).
    V : (n, 3) array_like of float
        Vertex positions; must be finite.
    F : (m, 3) array_like of int
        Triangles as 0-based indices into ``V``.
    binary : bool
        ``True`` (default) writes binary STL, ``False`` ASCII.

    Returns
    -------
    None

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed, ``V`` is not finite, ``F`` refers to a
        vertex that does not exist, or (binary) a coordinate exceeds the
        float32 range.

    See Also
    --------
    read_stl, write_mesh

    Notes
    -----
    STL has no shared vertices: reading the file back gives ``3 m`` vertices
    unless ``merge_vertices=True``. Binary STL stores float32, so
    coordinates are rounded to the nearest float32; ASCII STL writes the
    shortest decimal that reads back to the same float64 (lossless). The
    binary header does not start with ``solid``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tri.stl"
    >>> write_stl(path, [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], binary=False)
    >>> print(path.read_text(), end="")
    solid ddgkit
    facet normal 0.0 0.0 1.0
     outer loop
      vertex 0.0 0.0 0.0
      vertex 1.0 0.0 0.0
      vertex 0.0 1.0 0.0
     endloop
    endfacet
    endsolid ddgkit
    """
    p = as_path(path)
    binary = as_flag(binary, "binary")
    V, F = validate_for_writing(V, F)
    N = _unit_normals(V, F)
    m = F.shape[0]
    if binary:
        used = np.zeros(V.shape[0], dtype=bool)
        used[F] = True
        big = used & (np.abs(V).max(axis=1, initial=0.0) > np.finfo(np.float32).max)
        if big.any():
            v = int(np.flatnonzero(big)[0])
            raise MeshError(f"`V` row {v} ({V[v].tolist()}) is outside the float32 range that "
                            "binary STL stores; write ASCII STL (binary=False) instead",
                            vertex=v)
        rec = np.zeros(m, dtype=_RECORD)
        rec["normal"] = N
        rec["vertices"] = V[F]
        header = b"binary STL written by ddgkit".ljust(80, b" ")
        write_bytes(p, header + np.uint32(m).astype("<u4").tobytes() + rec.tobytes())
        return
    values = np.concatenate([N, V[F].reshape(m, 9)], axis=1)
    facet = ("facet normal %s %s %s\n outer loop\n  vertex %s %s %s\n  vertex %s %s %s\n"
             "  vertex %s %s %s\n endloop\nendfacet\n")
    body = (facet * m) % tuple(format_floats(values))
    write_bytes(p, ("solid ddgkit\n" + body + "endsolid ddgkit\n").encode("ascii"))
