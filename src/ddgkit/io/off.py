"""Geomview OFF reading and writing (SCOPE S1)."""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import mesh_function
from ._common import (
    CHUNK_MAX,
    PathLike,
    Text,
    as_flag,
    as_path,
    check_finite_rows,
    chunk_bytes,
    fail,
    find_byte,
    format_floats,
    merge_coincident,
    reading,
    show,
    text_chunks,
    write_bytes,
)
from .polygons import polygon_triangles, validate_for_writing

__all__ = ["read_off", "write_off"]

#: [ST][C][N][4][n]OFF, in Geomview's order
_HEADER_RE = re.compile(rb"(ST)?(C)?(N)?(4)?(n)?OFF\Z")


def read_off(
    path: PathLike, *, triangulate: bool = False, merge_vertices: bool = False
) -> tuple[FloatArray, IndexArray]:
    r"""Vertices and triangles of a Geomview OFF file.

    The file is a header keyword, the counts ``n m e``, then ``n`` vertex
    lines and ``m`` face lines ``k i_1 ... i_k`` with 0-based indices. With
    the ``4`` prefix, vertices are homogeneous and are divided by their last
    coordinate:

    .. math::

        (x, y, z, w) \mapsto (x / w, \; y / w, \; z / w).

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
        Vertex positions (2-D files get ``z = 0``).
    F : (m, 3) numpy.ndarray of int64
        Triangles as 0-based indices into ``V``, in file order.

    Raises
    ------
    FileFormatError
        The message starts with ``path:line:``: a missing or unknown header,
        counts that are not non-negative integers or that need more lines
        than the file has (checked before anything is allocated), a vertex
        line with too few coordinates, a field that is not a number, a
        non-finite coordinate or ``w = 0``, a face with fewer than 3 corners
        or fewer indices than it declares, a polygon without
        ``triangulate=True``, an index out of range (``.face``, ``.vertex``),
        extra lines after the last face, or binary OFF (not supported). A
        FIFO, socket or device (refused unopened), a text line longer than
        16 MiB, or arrays too large for the memory left (``not
        enough memory``; no ``MemoryError`` escapes) are FileFormatErrors too.
    OSError
        If the file cannot be opened.

    See Also
    --------
    write_off, read_mesh

    Notes
    -----
    All Geomview ASCII variants are read: ``OFF``, ``COFF``, ``NOFF``,
    ``CNOFF``, ``STOFF``, ``4OFF`` and ``nOFF`` (whose dimension follows the
    keyword). The counts may share the keyword's line or follow it. Normals,
    colours and texture coordinates after a vertex's coordinates, and face
    colours after a face's indices, are ignored. Each vertex and face is on
    its own line; ``#`` starts a comment; blank lines, a UTF-8 byte-order
    mark, CRLF or CR line ends and tabs are accepted. The edge count is
    optional and ignored. ``OFF`` with the counts ``0 0 0`` is a valid empty
    mesh (``V`` and ``F`` of shape ``(0, 3)``).

    Reading is O(bytes) time. The file is memory-mapped and its text parsed
    in chunks of whole lines (about 1/32 of the file each), so the peak
    memory is at most about 4 times the file's size, its mapped pages
    included, plus ``V`` and ``F`` (``docs/errors.md``, "Reliability
    guarantees").
    Bodies of 1 MiB or more are read by a compiled one-pass parser, smaller
    ones and any file it does not accept by NumPy; both give the same result
    bit for bit, and every error message comes from the NumPy route.

    References
    ----------
    .. [1] The Geometry Center. OFF Files, in the Geomview Manual, version
           1.9, University of Minnesota, 1998.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tri.off"
    >>> _ = path.write_text("COFF 3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
    ...                     "0 1 0 0 0 255 255\n3 0 1 2\n")
    >>> V, F = read_off(path)
    >>> V.shape, F.tolist()
    ((3, 3), [[0, 1, 2]])
    """
    p = as_path(path)
    triangulate = as_flag(triangulate, "triangulate")
    merge_vertices = as_flag(merge_vertices, "merge_vertices")
    with reading(p) as buf:
        V, F = _parse_off(buf, p, triangulate)
        if merge_vertices:
            V, F = merge_coincident(V, F)
    return V, F


#: bodies from this size on are first offered to the compiled reader (smaller ones are
#: read faster than numba imports)
_COMPILED_MIN_BYTES = 1 << 20


@dataclass
class _Header:
    dim: int  # 2 or 3
    homogeneous: bool  # 4OFF: a w column follows the coordinates
    nv: int
    nf: int
    line: int  # physical line of the counts
    body: int  # byte offset of the line after the counts
    body_line0: int  # physical lines before ``body``


def _count(text: Text, line: int, tok: bytes, what: str) -> int:
    if not re.fullmatch(rb"\+?\d+", tok):
        text.fail_line(line, f"{what} {show(tok)} is not a non-negative integer")
    return int(tok)


def _header(buf: np.ndarray, path: str) -> _Header:
    """Parse and check the header; the counts are checked against the file size."""
    # the smallest chunks: a header is a few short lines
    chunks = text_chunks(buf, path, step=chunk_bytes(0))

    def content() -> Iterator[tuple[Text, int]]:
        for text in chunks:
            for i in text.nonblank().tolist():
                yield text, i

    lines = content()
    first = next(lines, None)
    if first is None:
        fail(path, "empty file; expected an OFF header", line=1)
    cur: tuple[Text, int] = first
    text, i = cur
    toks = text.line_tokens(i)
    m = _HEADER_RE.match(toks[0])
    if m is None:
        text.fail_line(i, f"expected an OFF header such as 'OFF' or 'COFF', "
                       f"found {show(toks[0])}")
    homogeneous, has_dim = m.group(4) is not None, m.group(5) is not None
    queue = toks[1:]
    if queue and queue[0] == b"BINARY":
        text.fail_line(i, "binary OFF is not supported; convert the file to ASCII OFF, PLY "
                       "or STL")

    def refill() -> None:
        nonlocal queue, cur
        if not queue:
            nxt = next(lines, None)
            if nxt is None:
                cur[0].fail_line(cur[1], "the file ends inside the OFF header")
            cur = nxt
            queue = nxt[0].line_tokens(nxt[1])

    dim = 3
    if has_dim:
        refill()
        dim = _count(cur[0], cur[1], queue.pop(0), "dimension")
    refill()
    text, i = cur
    if not 2 <= len(queue) <= 3:
        text.fail_line(i, f"expected the counts 'vertices faces [edges]', "
                       f"found {len(queue)} values")
    nv = _count(text, i, queue[0], "vertex count")
    nf = _count(text, i, queue[1], "face count")
    if len(queue) == 3:
        _count(text, i, queue[2], "edge count")
    if dim < 2 or dim > 3:
        text.fail_line(i, f"vertex dimension {dim} is not supported "
                       "(ddgkit reads 2-D and 3-D vertices)")
    # the line after the counts (OFF has no continuation lines: logical = physical)
    nxt = i + 1
    body = text.offset0 + (int(text.starts[nxt]) if nxt < text.starts.size else len(text.data))
    if body < buf.size and buf[body] == 10 and buf[body - 1] == 13:  # the LF of a CRLF
        body += 1
    h = _Header(dim, homogeneous, nv, nf, text.line_of(i), body, text.line0 + nxt)
    # every vertex and face line takes at least 2 bytes (a value and a line end), so
    # a count the file cannot hold fails here, before anything is allocated
    avail = buf.size - body
    if nv + nf and 2 * (nv + nf) - 1 > avail:
        shown = "lines follow"
        if avail <= CHUNK_MAX:
            have = sum(t.nonblank().size for t in text_chunks(buf, path, start=body))
            shown = f"only {have} lines follow"
        else:
            shown = f"only {avail} bytes follow (at least {2 * (nv + nf) - 1} needed)"
        fail(path, f"the header declares {nv} vertices and {nf} faces, but {shown}",
             line=h.line)
    return h


def _parse_off(buf: np.ndarray, path: str, triangulate: bool) -> tuple[FloatArray, IndexArray]:
    V, flat, counts = parse_off_polygons(buf, path, triangulate)
    if counts.size == 0 or bool(np.all(counts == 3)):
        return V, np.ascontiguousarray(flat.reshape(-1, 3), dtype=np.int64)
    return V, polygon_triangles(flat, counts, V)


def parse_off_polygons(buf: np.ndarray, path: str,
                       triangulate: bool) -> tuple[FloatArray, np.ndarray, np.ndarray]:
    """``(V, flat, counts)``: the faces as read, before any triangulation."""
    h = _header(buf, path)
    ncoord = h.dim + h.homogeneous
    got = None
    if buf.size - h.body >= _COMPILED_MIN_BYTES and find_byte(buf, b"\x00", h.body) < 0:
        from .._kernels.off import parse

        status, X, flat, counts = parse(buf, h.body, h.nv, h.nf, ncoord, triangulate)
        if status == 0:
            got = _finish_vertices(X, h.homogeneous)
    if got is None:  # the NumPy route: every error message comes from here
        V, flat, counts = _body(buf, path, h, triangulate)
    else:
        V = got
    return V, np.asarray(flat, dtype=np.int64), np.asarray(counts, dtype=np.int64)


def _finish_vertices(X: np.ndarray, homogeneous: bool) -> FloatArray | None:
    """Divide by ``w`` and pad 2-D vertices; None if a ``w`` is 0 or a value not finite."""
    if homogeneous:
        w = X[:, -1]
        if np.any(w == 0):
            return None
        X = X[:, :-1] / w[:, None]
    if X.shape[1] == 2:
        X = np.hstack([X, np.zeros((X.shape[0], 1))])
    if not np.isfinite(X).all():
        return None
    return np.ascontiguousarray(X, dtype=np.float64)


def _body(buf: np.ndarray, path: str, h: _Header,
          triangulate: bool) -> tuple[FloatArray, IndexArray, np.ndarray]:
    """The NumPy route: vertices, flat face indices and corner counts, chunk by chunk."""
    nv, nf = h.nv, h.nf
    ncoord = h.dim + h.homogeneous
    V_parts: list[np.ndarray] = [np.zeros((0, 3))]
    flat_parts: list[np.ndarray] = [np.zeros(0, dtype=np.int64)]
    k_parts: list[np.ndarray] = [np.zeros(0, dtype=np.int64)]
    iv = jf = 0
    for text in text_chunks(buf, path, start=h.body, line0=h.body_line0):
        lines = text.nonblank()
        vl = lines[:nv - iv]
        fl = lines[vl.size:][:nf - jf]
        extra = lines[vl.size + fl.size:]
        if vl.size:
            V_parts.append(_vertices(text, vl, ncoord, h.homogeneous, iv))
            iv += vl.size
        if fl.size:
            idx, k = _faces(text, fl, nv, triangulate, jf)
            flat_parts.append(idx)
            k_parts.append(k)
            jf += fl.size
        if extra.size:
            text.fail_line(int(extra[0]), f"unexpected data after the last of the {nf} faces "
                           "the header declares")
    if iv + jf < nv + nf:
        fail(path, f"the header declares {nv} vertices and {nf} faces, but only {iv + jf} "
             "lines follow", line=h.line)
    return np.concatenate(V_parts), np.concatenate(flat_parts), np.concatenate(k_parts)


def _vertices(text: Text, vl: np.ndarray, ncoord: int, homogeneous: bool,
              row0: int) -> FloatArray:
    """Vertex rows ``row0, row0 + 1, ...`` from the lines ``vl`` of one chunk."""
    tok = text.tokens(vl, text.first[vl])
    short = np.flatnonzero(tok.count < ncoord)
    if short.size:
        r = int(short[0])
        tok.fail_row(r, f"vertex {row0 + r} has {int(tok.count[r])} values; expected at least "
                     f"{ncoord} coordinates", vertex=row0 + r)
    select = None if np.all(tok.count == ncoord) else tok.rank < ncoord
    X = tok.parse(select, np.float64, "coordinate").reshape(-1, ncoord)
    if homogeneous:
        w = X[:, -1]
        zero = np.flatnonzero(w == 0)
        if zero.size:
            r = int(zero[0])
            tok.fail_row(r, f"vertex {row0 + r} has homogeneous coordinate w = 0",
                         vertex=row0 + r)
        X = X[:, :-1] / w[:, None]
    if X.shape[1] == 2:
        X = np.hstack([X, np.zeros((X.shape[0], 1))])
    check_finite_rows(X, lambda r, msg: tok.fail_row(r, msg, vertex=row0 + r), row0)
    return np.ascontiguousarray(X, dtype=np.float64)


def _faces(text: Text, fl: np.ndarray, nv: int, triangulate: bool,
           row0: int) -> tuple[np.ndarray, np.ndarray]:
    """Flat indices and corner counts of faces ``row0, ...`` from the lines ``fl``."""
    tok = text.tokens(fl, text.first[fl])
    # one pass when every field is an integer (no float face colours)
    whole = tok.parse(None, np.int64, "value", strict=False)
    if whole.size == tok.ts.size:
        k = whole[tok.row_first]
    else:
        k = tok.parse(tok.rank == 0, np.int64, "corner count")
    few = np.flatnonzero(k < 3)
    if few.size:
        r = int(few[0])
        tok.fail_row(r, f"face {row0 + r} has {int(k[r])} corners; a face needs at least 3",
                     face=row0 + r)
    # compare without k + 1: a huge count saturates at the int64 maximum and would wrap
    missing = np.flatnonzero(k > tok.count - 1)
    if missing.size:
        r = int(missing[0])
        declared = ("2^63 - 1 or more" if k[r] == np.iinfo(np.int64).max else str(int(k[r])))
        tok.fail_row(r, f"face {row0 + r} declares {declared} corners but lists "
                     f"{int(tok.count[r]) - 1}", face=row0 + r)
    if not triangulate:
        poly = np.flatnonzero(k != 3)
        if poly.size:
            r = int(poly[0])
            tok.fail_row(r, f"face {row0 + r} has {int(k[r])} corners, but ddgkit reads "
                         "triangles; pass triangulate=True to triangulate polygons",
                         face=row0 + r)
    corner = (tok.rank >= 1) & (tok.rank <= k[tok.row])
    if whole.size == tok.ts.size:
        idx = whole[corner]
    else:
        idx = tok.parse(corner, np.int64, "vertex index")
    bad = (idx < 0) | (idx >= nv)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        t = int(np.flatnonzero(corner)[i])
        r = row0 + int(tok.row[t])
        tok.fail_token(t, f"face {r} refers to vertex {int(idx[i])}, but the file has "
                       f"{nv} vertices", face=r, vertex=int(idx[i]))
    return idx, k


@mesh_function
def write_off(path: PathLike, V: ArrayLike, F: ArrayLike) -> None:
    r"""Write a triangle mesh as an ASCII OFF file.

    The file holds the header ``OFF``, the counts ``n m 0``, one line
    ``x y z`` per vertex and one line ``3 i j k`` per triangle (0-based):

    .. math::

        \texttt{3}\; F_{t0}\; F_{t1}\; F_{t2}

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (overwritten).
    V : (n, 3) array_like of float
        Vertex positions; must be finite.
    F : (m, 3) array_like of int
        Triangles as 0-based indices into ``V``.

    Returns
    -------
    None

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed, ``V`` is not finite, or ``F`` refers to
        a vertex that does not exist.

    See Also
    --------
    read_off, write_mesh

    Notes
    -----
    Coordinates are written as the shortest decimal that reads back to the
    same float64 (Python ``repr``), so ``read_off`` returns exactly ``V``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tri.off"
    >>> write_off(path, [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> print(path.read_text(), end="")
    OFF
    3 1 0
    0.0 0.0 0.0
    1.0 0.0 0.0
    0.0 1.0 0.0
    3 0 1 2
    """
    p = as_path(path)
    V, F = validate_for_writing(V, F)
    parts = [
        f"OFF\n{V.shape[0]} {F.shape[0]} 0\n",
        ("%s %s %s\n" * V.shape[0]) % tuple(format_floats(V)),
        ("3 %d %d %d\n" * F.shape[0]) % tuple(F.ravel().tolist()),
    ]
    write_bytes(p, "".join(parts).encode("ascii"))
