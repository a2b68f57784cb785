r"""Point-cloud files: PLY (vertex element), XYZ and NPY, with optional normals (SCOPE P1).

:func:`read_points` returns ``(P, N)``: points ``(n, 3)`` float64 and unit-free
normals ``(n, 3)`` or ``None`` when the file has none. :func:`write_points`
writes them back. The format follows the extension:

``.ply``
    The ``vertex`` element's ``x y z`` and, when all three are declared,
    ``nx ny nz`` (ASCII or binary, parsed by :mod:`ddgkit.io.ply`; a ``face``
    element, if any, is read and ignored). Written as binary (default) or
    ASCII doubles, vertex element only.
``.xyz`` (also ``.txt``, ``.pts``)
    One point per line, ``x y z`` or ``x y z nx ny nz``, whitespace
    separated; blank lines and ``#`` comments are skipped. Every line must
    have the same number of values.
``.npy``
    A NumPy array of shape ``(n, 3)`` (points) or ``(n, 6)`` (points and normals).

Every parse error is a :class:`~ddgkit.errors.FileFormatError` naming
``path:line:``. Points are not validated beyond finiteness here (duplicates
are an error of the algorithms, :func:`ddgkit.pointcloud.as_points`).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import to_array
from ..errors import FileFormatError, MeshError, ParameterError
from ._common import as_path, fail, format_floats, reading, write_bytes
from .ply import _FORMATS, _parse_header, _read_ascii, _read_binary

__all__ = ["POINT_FORMATS", "read_points", "write_points"]

#: extensions :func:`read_points` and :func:`write_points` understand
POINT_FORMATS = (".ply", ".xyz", ".txt", ".pts", ".npy")


def _format(path: str) -> str:
    ext = os.path.splitext(path)[1].lower()
    if ext not in POINT_FORMATS:
        raise ParameterError(
            f"{path}: unknown point-cloud extension {ext!r}; use one of {', '.join(POINT_FORMATS)}",
            parameter="path", path=path,
        )
    return ext


def _read_ply_points(path: str) -> tuple[FloatArray, FloatArray | None]:
    with reading(path) as buf:
        fmt, elements, body, end_line = _parse_header(buf, path)
        vert = next((e for e in elements if e.name == "vertex"), None)
        if vert is None:
            fail(path, "the header declares no 'vertex' element", line=end_line)
        cols: list[list[int]] = []
        for names in ("xyz", ("nx", "ny", "nz")):
            idx = [vert.find((c,)) for c in names]
            if all(i is not None and vert.props[i].count_code is None for i in idx):
                cols.append([int(i) for i in idx if i is not None])
            elif names == "xyz":
                fail(path, "the 'vertex' element has no scalar properties 'x', 'y', 'z'",
                     line=vert.line)
        out = []
        for c in cols:  # one pass per triple (the PLY reader reads three columns)
            if fmt == "ascii":
                X, _ = _read_ascii(buf, path, elements, vert, c, body, end_line)
            else:
                X, _ = _read_binary(buf, path, elements, vert, c, body, _FORMATS[fmt] or "<")
            out.append(np.ascontiguousarray(X, dtype=np.float64))
    return out[0], (out[1] if len(out) > 1 else None)


def _read_xyz(path: str) -> tuple[FloatArray, FloatArray | None]:
    with open(path, "rb") as fh:
        data = fh.read()
    rows: list[list[float]] = []
    lines: list[int] = []
    width = None
    text = data.decode("utf-8", errors="replace").splitlines()
    try:
        # fast path: one numeric table (NumPy's parser)
        A = np.loadtxt(text, comments="#", ndmin=2, dtype=np.float64)
    except ValueError:
        A = None
    if A is None or (A.size and A.shape[1] not in (3, 6)):
        for i, line in enumerate(text, start=1):  # slow path, only to name the bad line
            body = line.split("#", 1)[0].split()
            if not body:
                continue
            try:
                vals = [float(t) for t in body]
            except ValueError:
                fail(path, f"not a number in {line.strip()[:60]!r}", line=i)
            if len(vals) not in (3, 6):
                fail(path, f"expected 3 (x y z) or 6 (x y z nx ny nz) values, got {len(vals)}",
                     line=i)
            if width is None:
                width = len(vals)
            elif len(vals) != width:
                fail(path, f"{len(vals)} values, but the first point has {width}", line=i)
            rows.append(vals)
            lines.append(i)
        A = np.array(rows, dtype=np.float64).reshape(-1, width or 3)
    if A.size == 0:
        A = np.zeros((0, 3))
    bad = ~np.isfinite(A).all(axis=1)
    if bad.any():
        r = int(np.flatnonzero(bad)[0])
        # the file line of data row r (counting non-blank, non-comment lines)
        data_lines = [i for i, line in enumerate(text, start=1) if line.split("#", 1)[0].strip()]
        fail(path, f"point {r} has a non-finite value ({A[r].tolist()})", line=data_lines[r],
             vertex=r)
    A = np.ascontiguousarray(A)
    return (A[:, :3].copy(), A[:, 3:].copy()) if A.shape[1] == 6 else (A, None)


def _read_npy(path: str) -> tuple[FloatArray, FloatArray | None]:
    try:
        A = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as err:
        raise FileFormatError(f"{path}: not a NumPy .npy array ({err})", path=path) from None
    if A.ndim != 2 or A.shape[1] not in (3, 6) or not np.issubdtype(A.dtype, np.number):
        raise FileFormatError(
            f"{path}: expected a numeric (n, 3) or (n, 6) array, got {A.dtype} {A.shape}",
            path=path,
        )
    A = np.asarray(A, dtype=np.float64)
    bad = ~np.isfinite(A).all(axis=1)
    if bad.any():
        r = int(np.flatnonzero(bad)[0])
        raise FileFormatError(f"{path}: point {r} has a non-finite value ({A[r].tolist()})",
                              path=path, vertex=r)
    A = np.ascontiguousarray(A)
    return (A[:, :3].copy(), A[:, 3:].copy()) if A.shape[1] == 6 else (A, None)


def read_points(path: Any) -> tuple[FloatArray, FloatArray | None]:
    r"""Points and (if present) normals of a PLY, XYZ or NPY file.

    Parameters
    ----------
    path : str or os.PathLike
        ``.ply``, ``.xyz`` / ``.txt`` / ``.pts`` or ``.npy`` (module docstring).

    Returns
    -------
    P : (n, 3) numpy.ndarray of float64
        Point positions, in file order.
    N : (n, 3) numpy.ndarray of float64 or None
        Normals as stored (not re-normalised), or ``None``.

    Raises
    ------
    FileFormatError
        On a malformed file (names ``path:line:`` or the byte offset), a
        non-finite value (names the point, ``.vertex``).
    ParameterError
        On an unknown extension.
    OSError
        If the file cannot be opened.

    See Also
    --------
    write_points, ddgkit.pointcloud.as_points

    Notes
    -----
    O(bytes). PLY is parsed by ddgkit's PLY reader (memory-mapped, compiled
    binary row walk), XYZ by :func:`numpy.loadtxt`.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "p.xyz"
    >>> _ = path.write_text("0 0 0 0 0 1\n1 0 0 0 0 1\n")
    >>> P, N = read_points(path)
    >>> P.shape, N[:, 2].tolist()
    ((2, 3), [1.0, 1.0])
    """
    p = as_path(path)
    ext = _format(p)
    if ext == ".ply":
        return _read_ply_points(p)
    if ext == ".npy":
        return _read_npy(p)
    return _read_xyz(p)


def _finite(X: ArrayLike, name: str, n: int | None = None) -> FloatArray:
    A = to_array(X, name, MeshError)
    if A.ndim != 2 or A.shape[1] != 3 or (n is not None and A.shape[0] != n):
        want = "(n, 3)" if n is None else f"({n}, 3)"
        raise MeshError(f"`{name}` must have shape {want}, got {A.shape}")
    A = np.array(A, dtype=np.float64, order="C", copy=True)
    bad = ~np.isfinite(A).all(axis=1)
    if bad.any():
        r = int(np.flatnonzero(bad)[0])
        raise MeshError(f"`{name}`: point {r} has a non-finite coordinate ({A[r].tolist()})",
                        vertex=r)
    return A


def write_points(
    path: Any, P: ArrayLike, N: ArrayLike | None = None, *, binary: bool = True
) -> None:
    r"""Write points (and normals) as PLY, XYZ or NPY, chosen by the extension.

    Parameters
    ----------
    path : str or os.PathLike
        The file (overwritten): ``.ply``, ``.xyz`` / ``.txt`` / ``.pts``, ``.npy``.
    P : (n, 3) array_like of float
        Finite points.
    N : (n, 3) array_like of float, optional
        Finite normals, written as ``nx ny nz``.
    binary : bool
        PLY only: binary little-endian doubles (default) or ASCII.

    Returns
    -------
    None

    Raises
    ------
    MeshError
        If ``P`` or ``N`` has the wrong shape or a non-finite value (names the point).
    ParameterError
        On an unknown extension.

    Notes
    -----
    Lossless: binary PLY and NPY store float64, text formats the shortest
    decimal that reads back to the same float64. O(n).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "p.ply"
    >>> write_points(path, [[0, 0, 0], [1, 2, 3]], [[0, 0, 1], [0, 1, 0]])
    >>> P, N = read_points(path)
    >>> P[1].tolist(), N[1].tolist()
    ([1.0, 2.0, 3.0], [0.0, 1.0, 0.0])
    """
    p = as_path(path)
    ext = _format(p)
    if not isinstance(binary, bool | np.bool_):
        raise ParameterError(f"`binary` must be True or False, got {binary!r}",
                             parameter="binary")
    X = _finite(P, "P")
    Nn = None if N is None else _finite(N, "N", X.shape[0])
    A = X if Nn is None else np.concatenate([X, Nn], axis=1)
    if ext == ".npy":
        with open(p, "wb") as fh:
            np.save(fh, A, allow_pickle=False)
        return
    if ext == ".ply":
        props = "".join(f"property double {c}\n" for c in ("x", "y", "z", "nx", "ny", "nz")[
            : A.shape[1]])
        fmt = "binary_little_endian" if binary else "ascii"
        header = (f"ply\nformat {fmt} 1.0\ncomment written by ddgkit\n"
                  f"element vertex {A.shape[0]}\n{props}end_header\n").encode("ascii")
        if binary:
            body = A.astype("<f8").tobytes()
        else:
            row = " ".join(["%s"] * A.shape[1]) + "\n"
            body = ((row * A.shape[0]) % tuple(format_floats(A))).encode("ascii")
        write_bytes(p, header + body)
        return
    row = " ".join(["%s"] * A.shape[1]) + "\n"
    write_bytes(p, ((row * A.shape[0]) % tuple(format_floats(A))).encode("ascii"))
