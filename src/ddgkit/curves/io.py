"""Read and write polylines as text (CSV/TXT) or NumPy ``.npy`` files (SCOPE C1, issue 4 item 9).

Text format: one point per line, ``x y`` or ``x y z``, separated by commas,
spaces or tabs (mixed freely); ``#`` starts a comment that runs to the end of
the line; blank lines are ignored; the first non-comment line may be a
header of column names (``x,y,z``). Every point has the same number of
coordinates. Whether the curve is closed is not stored: pass ``closed=`` to
the functions that use it (the first point is not repeated at the end).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_polyline
from ..errors import CurveError

__all__ = ["read_curve", "write_curve"]

_TEXT = (".csv", ".txt", ".dat", ".xyz")
_SPLIT = re.compile(r"[,\s]+")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _kind(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix == ".npy":
        return "npy"
    if suffix in _TEXT:
        return "text"
    raise CurveError(
        f"{path}: unknown curve file type {suffix or '(none)'!r}; "
        "use .csv, .txt, .dat, .xyz or .npy",
        path=str(path),
    )


def _read_text(path: Path) -> FloatArray:
    data = path.read_bytes()
    if data.startswith(b"\xef\xbb\xbf"):  # a UTF-8 byte-order mark is not a token
        data = data[3:]
    hint = ""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        # numbers are ASCII: Latin-1 comments are fine, and binary junk then
        # fails below at the line that holds it
        text = data.decode("latin-1")
        hint = f" (the file is not UTF-8 text at byte {exc.start}: binary data?)"
    # physical lines only (str.splitlines would also split at \x0b, \x1c, \x85, ...)
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    rows: list[list[float]] = []
    width = 0
    first_line = 0
    header_allowed = True
    for number, raw in enumerate(lines, start=1):
        body = raw.split("#", 1)[0].strip()
        if not body:
            continue
        tokens = [t for t in _SPLIT.split(body) if t]
        if header_allowed and all(_NAME.fullmatch(t) for t in tokens) and not any(
            t.lower() in ("nan", "inf", "infinity") for t in tokens
        ):
            header_allowed = False
            continue
        header_allowed = False
        try:
            values = [float(t) for t in tokens]
        except ValueError:
            bad = next(t for t in tokens if not _is_float(t))
            raise CurveError(
                f"{path}:{number}: {bad!r} is not a number{hint}", path=str(path), line=number
            ) from None
        if len(values) not in (2, 3):
            raise CurveError(
                f"{path}:{number}: expected 2 or 3 coordinates (x y [z]), got {len(values)}",
                path=str(path),
                line=number,
            )
        if not width:
            width, first_line = len(values), number
        elif len(values) != width:
            raise CurveError(
                f"{path}:{number}: {len(values)} coordinates, but line {first_line} has {width}",
                path=str(path),
                line=number,
            )
        if not all(np.isfinite(values)):
            raise CurveError(
                f"{path}:{number}: coordinates must be finite, got {body!r}",
                path=str(path),
                line=number,
            )
        rows.append(values)
    if not rows:
        last = max(1, len(lines) - (lines[-1] == ""))
        raise CurveError(f"{path}:{last}: the file holds no points (only blank lines, comments "
                         "or a header)", path=str(path), line=last)
    return np.array(rows, dtype=np.float64)


def _is_float(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def read_curve(path: str | os.PathLike[str]) -> FloatArray:
    r"""Points of a polyline read from a ``.csv``/``.txt`` text file or a ``.npy`` file.

    Parameters
    ----------
    path : str or path-like
        File name. The suffix picks the format: ``.csv``, ``.txt``, ``.dat``,
        ``.xyz`` (text, any of comma/space/tab separators) or ``.npy``.

    Returns
    -------
    P : (k, 2) or (k, 3) numpy.ndarray of float64
        The points in file order.

    Raises
    ------
    CurveError
        If the file cannot be parsed: the message starts with ``path:line:``
        for text files (``.path`` and ``.line`` hold them), e.g. a token that
        is not a number, a line with 1 or 4 coordinates, a line whose count
        differs from the first, or a non-finite coordinate; an ``.npy`` array
        of the wrong shape or dtype; an unknown suffix; or an empty file.
    OSError
        If the file cannot be opened.

    See Also
    --------
    write_curve

    Notes
    -----
    ``CurveError`` rather than ``FileFormatError`` (which is a ``MeshError``):
    the structured fields and the ``path:line:`` message are the same. Only
    ``.npy`` is read with ``allow_pickle=False``, so a file cannot execute
    code.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "c.csv").write_text("# a triangle\nx,y\n0,0\n1, 0\n0\t1  # last\n")
    >>> read_curve(d / "c.csv")
    array([[0., 0.],
           [1., 0.],
           [0., 1.]])
    >>> _ = (d / "bad.txt").write_text("0 0\n1 zero\n")
    >>> read_curve(d / "bad.txt")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ddgkit.errors.CurveError: ...bad.txt:2: 'zero' is not a number
    """
    p = Path(path)
    kind = _kind(p)
    if kind == "text":
        return _read_text(p)
    try:
        a = np.load(p, allow_pickle=False)
    except (ValueError, EOFError) as exc:  # not an .npy file, truncated, or pickled objects
        raise CurveError(f"{p}: not a readable .npy array ({exc})", path=str(p)) from None
    if not isinstance(a, np.ndarray) or a.ndim != 2 or a.shape[1] not in (2, 3):
        shape = getattr(a, "shape", None)
        raise CurveError(f"{p}: expected a (k, 2) or (k, 3) array, got shape {shape}", path=str(p))
    if a.dtype.kind not in "biuf":
        raise CurveError(f"{p}: expected numbers, got dtype {a.dtype}", path=str(p))
    out = np.ascontiguousarray(a, dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(out).all(axis=1))
    if bad.size:
        i = int(bad[0])
        raise CurveError(f"{p}: point {i} is not finite", path=str(p), index=i)
    return out


def write_curve(path: str | os.PathLike[str], P: ArrayLike) -> None:
    """Write the points of a polyline to a text (``.csv``/``.txt``) or ``.npy`` file.

    Parameters
    ----------
    path : str or path-like
        File name; the suffix picks the format as in :func:`read_curve`
        (``.csv`` is comma-separated, the other text suffixes
        space-separated).
    P : (k, 2) or (k, 3) array_like of float
        The points.

    Returns
    -------
    None

    Raises
    ------
    CurveError
        If ``P`` is malformed or the suffix is unknown.
    OSError
        If the file cannot be written.

    See Also
    --------
    read_curve

    Notes
    -----
    Text is written with 17 significant digits, so :func:`read_curve`
    returns exactly the same float64 values. A one-line ``#`` comment
    names the columns.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "c.csv"
    >>> write_curve(f, [[0, 0], [0.1, 2]])
    >>> print(f.read_text(), end="")
    # x,y
    0,0
    0.10000000000000001,2
    >>> read_curve(f).tolist()
    [[0.0, 0.0], [0.1, 2.0]]
    """
    p = Path(path)
    kind = _kind(p)
    Pv = as_polyline(P, closed=False, min_points=1)
    if kind == "npy":
        with open(p, "wb") as fh:
            np.save(fh, Pv, allow_pickle=False)
        return
    sep = "," if p.suffix.lower() == ".csv" else " "
    names = sep.join("xyz"[: Pv.shape[1]])
    np.savetxt(p, Pv, fmt="%.17g", delimiter=sep, header=names, comments="# ")
