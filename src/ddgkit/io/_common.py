"""Shared machinery of the mesh readers and writers (SCOPE S1).

Text formats are parsed in bulk with NumPy: the file is read as bytes,
normalised in place (a byte-order mark, CR and CRLF line ends, tabs and other
ASCII whitespace become spaces or newlines *without changing any byte offset*),
and each line is described by its start, end and first non-blank byte. A
reader then selects the lines it wants (``v`` lines, face lines, ...), blanks
every other byte, and hands the remaining buffer to :func:`numpy.fromstring`.
Python loops run only over the few header lines and, when something is wrong,
over the offending part of the file to name the exact line.

Every error is a :class:`~ddgkit.errors.FileFormatError` whose message starts
with ``path:line: `` (text) or ``path: byte N: `` (binary).
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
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


def read_bytes(path: str) -> bytes:
    """Read a whole file (OSError such as FileNotFoundError propagates)."""
    with open(path, "rb") as fh:
        return fh.read()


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

    Attributes
    ----------
    buf : (N,) uint8 array
        The normalised bytes: same length and offsets as the file.
    starts, ends : (L,) int64 arrays
        Line ``i`` is ``buf[starts[i]:ends[i]]`` (comments cut off).
    first : (L,) int64 array
        Offset of the first non-blank byte of each line (``>= ends`` if blank).
    """

    def __init__(self, data: bytes, path: str, *, comments: bool = True,
                 continuation: bool = False) -> None:
        self.path = path
        if data.startswith(_BOM):
            data = b"   " + data[3:]
        if b"\r" in data:
            # "\r\n" -> "\n " keeps every offset and the line count; a lone CR
            # (classic Mac) is a line end of its own
            data = data.replace(b"\r\n", b"\n ").replace(b"\r", b"\n")
        data = data.translate(_WS_TABLE)
        buf = np.frombuffer(data, dtype=np.uint8)
        #: physical newlines, used for line numbers in messages
        self._newlines = np.flatnonzero(buf == _NEWLINE)
        nul = data.find(b"\x00")
        if nul >= 0:  # binary data (or UTF-16) would otherwise read as "no vertices"
            fail(path, f"NUL byte at byte {nul}: this is not a text file (binary data, or "
                 "a UTF-16 encoding?)", line=self.lineno(nul), offset=nul)
        if continuation and b"\\\n" in data:
            data = data.replace(b"\\\n", b"  ")
            buf = np.frombuffer(data, dtype=np.uint8)
            nl = np.flatnonzero(buf == _NEWLINE)
        else:
            nl = self._newlines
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
        """1-based physical line number of a byte offset."""
        return int(np.searchsorted(self._newlines, offset, side="right")) + 1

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


def check_finite_rows(V: np.ndarray, where: Callable[[int, str], None]) -> None:
    """Raise (through ``where(row, text)``) at the first non-finite row of ``V``."""
    bad = ~np.isfinite(V).all(axis=1)
    if bad.any():
        r = int(np.flatnonzero(bad)[0])
        where(r, f"vertex {r} has a non-finite coordinate ({V[r].tolist()})")


def merge_coincident(V: FloatArray, F: IndexArray) -> tuple[FloatArray, IndexArray]:
    """Merge exactly equal vertex rows, keeping first-occurrence order."""
    if V.shape[0] == 0:
        return V, F
    _, first, inverse = np.unique(V, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")  # unique rows in order of appearance
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    V2 = np.ascontiguousarray(V[first[order]])
    F2 = np.ascontiguousarray(rank[inverse.reshape(-1)][F], dtype=np.int64)
    return V2, F2


def format_floats(values: np.ndarray) -> list[str]:
    """Shortest round-trip decimal strings (Python ``repr``) of finite floats."""
    return list(map(repr, values.ravel().tolist()))
