"""Shared machinery of the mesh readers and writers (SCOPE S1).

Files are memory-mapped (:func:`reading`), never read whole into Python
objects. Text formats are parsed in bulk with NumPy, one bounded chunk of
whole lines at a time (:func:`text_chunks`): each chunk is copied out,
normalised in place (a byte-order mark, CR and CRLF line ends, tabs and other
ASCII whitespace become spaces or newlines *without changing any byte offset*),
and each line is described by its start, end and first non-blank byte. A
reader then selects the lines it wants (``v`` lines, face lines, ...), blanks
every other byte, and hands the remaining buffer to :func:`numpy.fromstring`.
Python loops run only over the chunks, the few header lines and, when
something is wrong, over the offending part of the file to name the exact
line. A chunk is about 1/32 of the file (between :data:`CHUNK_MIN` and
:data:`CHUNK_MAX` bytes) and its working arrays take at most about 50 bytes
per byte of text (a file of blank lines; 10-20 for mesh data), so the
working memory stays below about twice the file size (the mapped file itself
counts once more), plus the output arrays.

Every error is a :class:`~ddgkit.errors.FileFormatError` whose message starts
with ``path:line: `` (text) or ``path: byte N: `` (binary).
"""

from __future__ import annotations

import errno
import mmap
import os
import re
import stat
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, NoReturn

import numpy as np

from .._typing import FloatArray, IndexArray
from ..errors import FileFormatError, ParameterError

_SPACE = 32
_NEWLINE = 10
_BOM = b"\xef\xbb\xbf"
#: tab, vertical tab and form feed become spaces (CR is handled separately)
_WS_TABLE = bytes.maketrans(b"\t\x0b\x0c", b"   ")

_FLOAT_RE = re.compile(
    rb"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf|infinity)\Z", re.IGNORECASE
)
_INT_RE = re.compile(rb"[+-]?\d+\Z")

PathLike = str | os.PathLike


def fail(path: str, text: str, *, line: int | None = None, offset: int | None = None,
         **fields: Any) -> NoReturn:
    """Raise a FileFormatError whose message starts with ``path:line:``."""
    if line is not None:
        prefix = f"{path}:{line}: "
    elif offset is not None:
        prefix = f"{path}: byte {offset}: "
    else:
        prefix = f"{path}: "
    raise FileFormatError(prefix + text, path=path, line=line, offset=offset, **fields)


def as_path(path: PathLike) -> str:
    """Return ``path`` as a string, or raise ParameterError."""
    try:
        p = os.fspath(path)
    except TypeError:
        raise ParameterError(f"`path` must be a str or os.PathLike, got {path!r}",
                             parameter="path") from None
    if isinstance(p, bytes):
        p = os.fsdecode(p)
    return p


def as_flag(value: object, name: str) -> bool:
    """Return ``value`` if it is a bool, else raise ParameterError."""
    if not isinstance(value, bool | np.bool_):
        raise ParameterError(f"`{name}` must be True or False, got {value!r}", parameter=name)
    return bool(value)


#: the smallest and largest chunk of text parsed at once (bytes); a chunk is 1/32 of the file
CHUNK_MIN = 1 << 16
CHUNK_MAX = 1 << 25
#: a longer line is refused (its tokens would take about 16 times its length)
MAX_LINE = 1 << 24


def map_file(path: str) -> np.ndarray:
    """The bytes of a regular file as a read-only uint8 array (memory-mapped).

    ``FileNotFoundError``, ``IsADirectoryError``, ``PermissionError`` and the
    other OSErrors propagate; a FIFO, socket or device is a FileFormatError
    (checked before opening, which would block on a FIFO).
    """
    st = os.stat(path)
    if stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), path)
    if not stat.S_ISREG(st.st_mode):
        kind = ("a FIFO" if stat.S_ISFIFO(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode)
                else "a device")
        fail(path, f"this is {kind}, not a regular file; ddgkit reads mesh files only")
    with open(path, "rb") as fh:
        if os.fstat(fh.fileno()).st_size == 0:
            return np.zeros(0, dtype=np.uint8)
        try:
            mapped = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
        except OSError as exc:  # no address space left for the map: a memory problem
            if exc.errno == errno.ENOMEM:
                raise MemoryError(str(exc)) from None
            raise
    return np.frombuffer(mapped, dtype=np.uint8)


@contextmanager
def memory_guard(path: str) -> Iterator[None]:
    """Turn a MemoryError inside the block into a FileFormatError naming ``path``."""
    try:
        yield
    except MemoryError:
        try:
            size = f"{os.stat(path).st_size}-byte "
        except OSError:  # pragma: no cover - the file went away meanwhile
            size = ""
        raise FileFormatError(f"{path}: not enough memory to read this {size}file (its "
                              "vertices and faces need more than the machine has free)",
                              path=path) from None


@contextmanager
def reading(path: str) -> Iterator[np.ndarray]:
    """The file's bytes (:func:`map_file`), with :func:`memory_guard` around the block."""
    with memory_guard(path):
        yield map_file(path)


def chunk_bytes(size: int) -> int:
    """Bytes of text parsed at once for a file of ``size`` bytes."""
    return int(min(max(size // 32, CHUNK_MIN), CHUNK_MAX))


def _cut(buf: np.ndarray, pos: int, end: int, continuation: bool, path: str,
         line0: int) -> int:
    """The end of the last whole line in ``buf[pos:end]`` (``end`` grows if there is none).

    A cut never falls between the CR and LF of a CRLF, nor after a line that
    ends with a backslash when ``continuation`` is set. A window with a NUL
    byte is cut as it is (the text is refused there); one without a line end
    grows up to :data:`MAX_LINE` bytes.
    """
    n = buf.size
    while end < n:
        window = buf[pos:end].tobytes()
        if b"\x00" in window:
            return end
        k = len(window)
        while k > 0:
            k = max(window.rfind(b"\n", 0, k), window.rfind(b"\r", 0, k))
            if k < 0:
                break
            cut = pos + k + 1
            if window[k] == 13 and buf[cut] == 10:  # a CR ending the window, LF next
                cut += 1
            j = k - 1 if window[k] == 13 or k == 0 or window[k - 1] != 13 else k - 2
            if continuation and j >= 0 and window[j] == 92:  # a backslash before the line end
                continue
            return cut
        if end - pos >= MAX_LINE:
            fail(path, f"this line is longer than {MAX_LINE >> 20} MiB; that is not a mesh "
                 "file ddgkit reads", line=line0 + 1)
        end = min(n, pos + 2 * (end - pos))  # no line end in the window: a longer one
    return n


def text_chunks(buf: np.ndarray, path: str, *, start: int = 0, line0: int = 0,
                comments: bool = True, continuation: bool = False, lower: bool = False,
                step: int | None = None) -> Iterator[Text]:
    """The text of ``buf[start:]`` as :class:`Text` chunks of whole lines.

    ``line0`` is the number of physical lines before ``start``; ``lower``
    lowers ASCII letters first. Always yields at least one (possibly empty)
    chunk. O(bytes) in all; each chunk holds about :func:`chunk_bytes` bytes.
    """
    n = buf.size
    step = chunk_bytes(n) if step is None else step
    pos = start
    while True:
        end = _cut(buf, pos, min(n, pos + step), continuation, path, line0)
        data = buf[pos:end].tobytes()
        text = Text(data.lower() if lower else data, path, comments=comments,
                    continuation=continuation, offset0=pos, line0=line0)
        yield text
        line0 += text.newline_count
        pos = end
        if pos >= n:
            return


def find_byte(buf: np.ndarray, byte: bytes, start: int = 0) -> int:
    """Offset of the first ``byte`` in ``buf[start:]``, or -1 (a chunk at a time, memchr)."""
    step = 1 << 22
    for a in range(start, buf.size, step):
        k = buf[a:a + step].tobytes().find(byte)
        if k >= 0:
            return a + k
    return -1


def all_space(buf: np.ndarray, start: int) -> bool:
    """Whether ``buf[start:]`` is only ASCII whitespace (checked a chunk at a time)."""
    step = chunk_bytes(buf.size)
    for a in range(start, buf.size, step):
        if buf[a:a + step].tobytes().strip():
            return False
    return True


def write_bytes(path: str, data: bytes) -> None:
    """Write a whole file."""
    with open(path, "wb") as fh:
        fh.write(data)


def show(token: bytes, limit: int = 40) -> str:
    """A token as people should see it in a message (Latin-1 never fails)."""
    text = token.decode("latin-1")
    if len(text) > limit:
        text = text[:limit] + "..."
    return repr(text)


def range_mask(size: int, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Boolean mask of length ``size`` covering the sorted disjoint ranges [lo, hi)."""
    keep = hi > lo
    lo, hi = lo[keep], hi[keep]
    # alternate gap / range segments and repeat False / True over them
    bounds = np.empty(2 * lo.size + 2, dtype=np.int64)
    bounds[0], bounds[-1] = 0, size
    bounds[1:-1:2], bounds[2:-1:2] = lo, hi
    flags = np.zeros(bounds.size - 1, dtype=bool)
    flags[1::2] = True
    return np.repeat(flags, np.diff(bounds))


class Text:
    """A text file as a normalised byte buffer with per-line offsets.

    The text is ``data``, the bytes of the file from byte ``offset0`` on,
    after ``line0`` physical lines; line numbers and byte offsets in messages
    are those of the whole file.

    Attributes
    ----------
    buf : (N,) uint8 array
        The normalised bytes: same length and offsets as ``data``.
    starts, ends : (L,) int64 arrays
        Line ``i`` is ``buf[starts[i]:ends[i]]`` (comments cut off).
    first : (L,) int64 array
        Offset of the first non-blank byte of each line (``>= ends`` if blank).
    """

    def __init__(self, data: bytes, path: str, *, comments: bool = True,
                 continuation: bool = False, offset0: int = 0, line0: int = 0) -> None:
        self.path = path
        self.offset0, self.line0 = offset0, line0
        if offset0 == 0 and data.startswith(_BOM):
            data = b"   " + data[3:]
        if b"\r" in data:
            # "\r\n" -> "\n " keeps every offset and the line count; a lone CR
            # (classic Mac) is a line end of its own
            data = data.replace(b"\r\n", b"\n ").replace(b"\r", b"\n")
        data = data.translate(_WS_TABLE)
        buf = np.frombuffer(data, dtype=np.uint8)
        #: physical newlines, used for line numbers in messages
        self.newlines = np.flatnonzero(buf == _NEWLINE)
        self.newline_count = int(self.newlines.size)
        nul = data.find(b"\x00")
        if nul >= 0:  # binary data (or UTF-16) would otherwise read as "no vertices"
            fail(path, f"NUL byte at byte {offset0 + nul}: this is not a text file (binary "
                 "data, or a UTF-16 encoding?)", line=self.lineno(nul), offset=offset0 + nul)
        if continuation and b"\\\n" in data:
            data = data.replace(b"\\\n", b"  ")
            buf = np.frombuffer(data, dtype=np.uint8)
            nl = np.flatnonzero(buf == _NEWLINE)
        else:
            nl = self.newlines
        self.data = data
        self.buf = buf
        n = buf.size
        self.starts = np.concatenate([[0], nl + 1]).astype(np.int64)
        self.ends = np.concatenate([nl, [n]]).astype(np.int64)
        if comments:
            hashes = np.flatnonzero(buf == ord("#"))
            if hashes.size:
                line_of = np.searchsorted(self.starts, hashes, side="right") - 1
                firsts = np.ones(hashes.size, dtype=bool)
                firsts[1:] = line_of[1:] != line_of[:-1]
                self.ends[line_of[firsts]] = hashes[firsts]
        self.first = self._first_nonblank()

    def _first_nonblank(self) -> np.ndarray:
        buf, ends = self.buf, self.ends
        p = self.starts.copy()
        act = np.flatnonzero(p < ends)
        act = act[buf[p[act]] == _SPACE]
        rounds = 0
        while act.size and rounds < 16:
            p[act] += 1
            act = act[p[act] < ends[act]]
            act = act[buf[p[act]] == _SPACE]
            rounds += 1
        if act.size:  # deeply indented lines: one global search instead
            nonblank = np.flatnonzero(buf != _SPACE)
            k = np.searchsorted(nonblank, p[act])
            q = np.where(k < nonblank.size, nonblank[np.minimum(k, nonblank.size - 1)], buf.size)
            p[act] = np.minimum(q, ends[act])
        return p

    # -- line numbers -------------------------------------------------------

    def lineno(self, offset: int) -> int:
        """1-based physical line number (in the file) of a byte offset in the chunk."""
        return int(np.searchsorted(self.newlines, offset, side="right")) + 1 + self.line0

    def lines_of(self, lines: np.ndarray) -> np.ndarray:
        """1-based physical line numbers of the (non-blank) logical ``lines``."""
        return np.searchsorted(self.newlines, self.first[lines], side="right") + 1 + self.line0

    def line_of(self, i: int) -> int:
        """1-based physical line number of (logical) line ``i``."""
        return self.lineno(int(self.first[i]) if self.first[i] < self.ends[i]
                           else int(self.starts[i]))

    def fail_line(self, i: int, text: str, **fields: Any) -> NoReturn:
        """Raise a FileFormatError naming logical line ``i``."""
        fail(self.path, text, line=self.line_of(i), **fields)

    # -- keywords -------------------------------------------------------------

    def nonblank(self) -> np.ndarray:
        """Indices of the lines with content."""
        return np.flatnonzero(self.first < self.ends)

    def keyword_is(self, word: bytes, lines: np.ndarray | None = None) -> np.ndarray:
        """Mask of lines (or of ``lines``) whose first token is exactly ``word``."""
        p = self.first if lines is None else self.first[lines]
        e = self.ends if lines is None else self.ends[lines]
        n = self.buf.size
        ok = p + len(word) <= e
        for k, ch in enumerate(word):
            ok &= self.buf[np.minimum(p + k, n - 1)] == ch
        after = p + len(word)
        ok &= (after == e) | (self.buf[np.minimum(after, n - 1)] == _SPACE)
        return ok

    def keyword_codes(self, words: tuple[bytes, ...], lines: np.ndarray) -> np.ndarray:
        """For each of ``lines``, the index in ``words`` of its first token, or -1."""
        width = max(len(w) for w in words) + 1
        n = self.buf.size
        at = self.first[lines][:, None] + np.arange(width)
        window = self.buf[np.minimum(at, n - 1)]
        window[at >= self.ends[lines][:, None]] = _SPACE  # past the line end
        code = np.full(lines.size, -1)
        for c, w in enumerate(words):
            ok = window[:, len(w)] == _SPACE
            for k, ch in enumerate(w):
                ok &= window[:, k] == ch
            code[ok] = c
        return code

    def token_text(self, i: int) -> bytes:
        """The first token of line ``i``."""
        line = self.data[self.first[i]:self.ends[i]]
        return line.split(b" ", 1)[0] if line else b""

    def line_tokens(self, i: int) -> list[bytes]:
        """All tokens of line ``i`` (slow path: header lines, diagnostics)."""
        return self.data[self.first[i]:self.ends[i]].split()

    # -- bulk tokens ------------------------------------------------------------

    def tokens(self, lines: np.ndarray, lo: np.ndarray) -> Tokens:
        """Tokens of the given lines, each line read from ``lo`` to its end."""
        hi = self.ends[lines]
        sub = np.where(range_mask(self.buf.size, lo, hi), self.buf, np.uint8(_SPACE))
        return Tokens(self, sub, lines, lo)


class Tokens:
    """The whitespace-separated tokens of a selection of lines."""

    def __init__(self, text: Text, sub: np.ndarray, lines: np.ndarray, lo: np.ndarray) -> None:
        self.text = text
        self.sub = sub
        self.lines = lines
        nz = (sub != _SPACE).view(np.int8)
        edge = np.diff(nz, prepend=np.int8(0), append=np.int8(0))
        self.ts = np.flatnonzero(edge == 1)
        self.te = np.flatnonzero(edge == -1)
        #: index into ``lines`` of each token, and the token's rank in its line
        self.row = np.searchsorted(lo, self.ts, side="right") - 1
        self.count = np.bincount(self.row, minlength=lines.size)
        self.row_first = np.concatenate([[0], np.cumsum(self.count)[:-1]]).astype(np.int64)
        self.rank = np.arange(self.ts.size) - self.row_first[self.row]

    def token(self, t: int) -> bytes:
        return self.sub[self.ts[t]:self.te[t]].tobytes()

    def fail_token(self, t: int, text: str, **fields: Any) -> NoReturn:
        fail(self.text.path, text, line=self.text.lineno(int(self.ts[t])), **fields)

    def fail_row(self, r: int, text: str, **fields: Any) -> NoReturn:
        self.text.fail_line(int(self.lines[r]), text, **fields)

    def parse(self, select: np.ndarray | None, dtype: type, what: str,
              sub: np.ndarray | None = None, strict: bool = True) -> np.ndarray:
        """Parse the selected tokens (all when ``select`` is None) as numbers.

        ``sub`` may be a modified copy of the buffer whose tokens start at the
        same offsets (OBJ's ``1/2/3`` with everything after the slash blanked).
        With ``strict=False`` a token that does not parse gives an empty
        result instead of an error (for fast paths with a fallback).
        """
        buf = self.sub if sub is None else sub
        if select is None:
            idx = np.arange(self.ts.size)
        else:
            idx = np.flatnonzero(select) if select.dtype == bool else select
            if idx.size != self.ts.size:
                buf = np.where(range_mask(buf.size, self.ts[idx], self.te[idx]),
                               buf, np.uint8(_SPACE))
        if idx.size == 0:
            return np.zeros(0, dtype=dtype)
        # the sentinel " 1" stops a trailing lone sign from parsing as 0
        vals: np.ndarray | None
        try:
            vals = np.fromstring(buf.tobytes() + b" 1", dtype=dtype, sep=" ")
        except ValueError:
            vals = None
        ok = vals is not None and vals.size == idx.size + 1 and vals[-1] == 1
        if ok:
            # a lone "-" or "+" followed by a number would merge into it
            short = idx[(self.te[idx] - self.ts[idx]) == 1]
            if short.size:
                c = buf[self.ts[short]]
                ok = bool(np.all((c >= ord("0")) & (c <= ord("9"))))
        if not ok or vals is None:
            if not strict:
                return np.zeros(0, dtype=dtype)
            self._diagnose(idx, buf, dtype, what)
        return vals[:-1]

    def _diagnose(self, idx: np.ndarray, buf: np.ndarray, dtype: type, what: str) -> NoReturn:
        pattern = _INT_RE if np.dtype(dtype).kind in "iu" else _FLOAT_RE
        kind = "an integer" if np.dtype(dtype).kind in "iu" else "a number"
        for t in idx.tolist():
            tok = buf[self.ts[t]:self.te[t]].tobytes()
            if not pattern.match(tok):
                self.fail_token(t, f"{what} {show(tok)} is not {kind}")
        t = int(idx[0])
        self.fail_token(t, f"cannot parse the {what}s that start here")  # pragma: no cover


# -- after parsing ---------------------------------------------------------------


def check_finite_rows(V: np.ndarray, where: Callable[[int, str], None], row0: int = 0) -> None:
    """Raise (through ``where(row, text)``) at the first non-finite row of ``V``.

    ``V`` holds vertices ``row0, row0 + 1, ...``; ``where`` gets the row of ``V``.
    """
    bad = ~np.isfinite(V).all(axis=1)
    if bad.any():
        r = int(np.flatnonzero(bad)[0])
        where(r, f"vertex {row0 + r} has a non-finite coordinate ({V[r].tolist()})")


#: odd 64-bit multipliers of the row hash in :func:`merge_coincident`
_HASH = np.array([0x9E3779B97F4A7C15, 0xC2B2AE3D27D4EB4F, 0x165667B19E3779F9], dtype=np.uint64)


def merge_coincident(V: FloatArray, F: IndexArray) -> tuple[FloatArray, IndexArray]:
    """Merge exactly equal vertex rows (``-0.0 == 0.0``), keeping first-occurrence order.

    Rows are sorted by a 64-bit hash of their bits (one integer sort, about
    ten times faster than ``np.unique(V, axis=0)``'s row sort) and equal
    neighbours grouped; a stable sort puts each group's first occurrence
    first. Should two different rows share a hash, some pair of neighbours
    in that order differs with equal hashes: that is checked, and the rows
    are then grouped by the exact (slower) row sort instead. O(n log n).
    """
    n = V.shape[0]
    if n == 0:
        return V, F
    X = np.ascontiguousarray(V + 0.0).view(np.uint64)  # + 0.0: -0.0 becomes 0.0
    h = np.zeros(n, dtype=np.uint64)
    for c in range(3):  # mix in one coordinate at a time; the shift spreads the sign bit
        h ^= X[:, c]
        h ^= h >> np.uint64(31)
        h *= _HASH[c]
    h ^= h >> np.uint64(29)
    order = np.argsort(h, kind="stable")
    S, hs = X[order], h[order]
    new = np.empty(n, dtype=bool)
    new[0] = True
    new[1:] = (S[1:] != S[:-1]).any(axis=1)
    if bool((new[1:] & (hs[1:] == hs[:-1])).any()):  # a hash collision: group exactly
        order = np.lexsort(X.T[::-1])
        S = X[order]
        new[1:] = (S[1:] != S[:-1]).any(axis=1)
        order = order[np.lexsort((order, np.cumsum(new)))]  # first occurrence first
        S = X[order]
        new[1:] = (S[1:] != S[:-1]).any(axis=1)
    group = np.cumsum(new) - 1  # group of each sorted row
    first = order[new]  # the first occurrence of each group
    rank = np.empty(first.size, dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(first.size)
    inverse = np.empty(n, dtype=np.int64)
    inverse[order] = rank[group]
    V2 = np.ascontiguousarray(V[np.sort(first)])
    F2 = np.ascontiguousarray(inverse[F], dtype=np.int64)
    return V2, F2


def format_floats(values: np.ndarray) -> list[str]:
    """Shortest round-trip decimal strings (Python ``repr``) of finite floats."""
    return list(map(repr, values.ravel().tolist()))
