"""PNG files written with :mod:`zlib` and :mod:`struct` alone (no imaging library).

Only what ddgkit needs: 8-bit greyscale, RGB and RGBA, every row with the
"Up" filter (the difference to the row above), which compresses rendered
images with smooth shading well and is one vectorised subtraction.
:func:`read_png` decodes any non-interlaced 8-bit PNG of those colour types,
so tests can read back what :func:`save_png` wrote.
"""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .._typing import ArrayLike
from ..errors import FileFormatError, ParameterError

__all__ = ["save_png", "read_png"]

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_COLOR_TYPE = {1: 0, 3: 2, 4: 6}  # channels -> PNG colour type
_CHANNELS = {v: k for k, v in _COLOR_TYPE.items()}


def _chunk(kind: bytes, data: bytes) -> bytes:
    crc = zlib.crc32(kind + data) & 0xFFFFFFFF
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def _as_image(image: ArrayLike) -> np.ndarray:
    a = np.asarray(image)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in _COLOR_TYPE or a.shape[0] < 1 or a.shape[1] < 1:
        raise ParameterError(
            f"`image` must have shape (H, W), (H, W, 3) or (H, W, 4); got {np.shape(image)}",
            parameter="image",
        )
    if a.dtype == np.uint8:
        return np.ascontiguousarray(a)
    if a.dtype.kind == "f":
        if not np.isfinite(a).all():
            raise ParameterError("`image` holds non-finite values", parameter="image")
        return np.round(np.clip(a, 0.0, 1.0) * 255.0).astype(np.uint8)
    raise ParameterError(
        f"`image` must be uint8 (0..255) or float (0..1); got dtype {a.dtype}",
        parameter="image",
    )


def save_png(path: str | os.PathLike[str], image: ArrayLike) -> Path:
    """Write an image to a PNG file (lossless, 8 bits per channel).

    Parameters
    ----------
    path : str or path-like
        Output file; parent folders must exist.
    image : (H, W), (H, W, 3) or (H, W, 4) array_like
        ``uint8`` values in ``0..255``, or floats in ``[0, 1]`` (clipped and
        rounded). Row 0 is the top of the picture.

    Returns
    -------
    path : pathlib.Path
        The file written.

    Raises
    ------
    ParameterError
        On a wrong shape or dtype.
    OSError
        If the file cannot be written.

    Notes
    -----
    The file holds one ``IHDR``, one ``IDAT`` (zlib level 6) and one ``IEND``
    chunk; every scanline uses filter type 2 ("Up").

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> img = np.zeros((2, 3, 3), dtype=np.uint8); img[0, 0] = (255, 0, 0)
    >>> out = save_png(os.path.join(tempfile.mkdtemp(), "tiny.png"), img)
    >>> bool(np.array_equal(read_png(out), img))
    True
    """
    a = _as_image(image)
    H, W, C = a.shape
    up = a.astype(np.int16)
    up[1:] -= a[:-1]
    rows = np.zeros((H, 1 + W * C), dtype=np.uint8)
    rows[:, 0] = 2
    rows[:, 1:] = (up % 256).astype(np.uint8).reshape(H, W * C)
    header = struct.pack(">IIBBBBB", W, H, 8, _COLOR_TYPE[C], 0, 0, 0)
    data = (
        _SIGNATURE
        + _chunk(b"IHDR", header)
        + _chunk(b"IDAT", zlib.compress(rows.tobytes(), 6))
        + _chunk(b"IEND", b"")
    )
    out = Path(path)
    out.write_bytes(data)
    return out


def _unfilter_sequential(kind: int, line: list[int], prev: list[int], C: int) -> np.ndarray:
    cur = [0] * len(line)
    for i, x in enumerate(line):
        a = cur[i - C] if i >= C else 0
        b = prev[i]
        if kind == 3:
            pred = (a + b) >> 1
        else:
            c = prev[i - C] if i >= C else 0
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
        cur[i] = (x + pred) & 255
    return np.array(cur, dtype=np.int32)


def read_png(path: str | os.PathLike[str]) -> NDArray[np.uint8]:
    """Read an 8-bit, non-interlaced greyscale, RGB or RGBA PNG file.

    Parameters
    ----------
    path : str or path-like
        The file.

    Returns
    -------
    image : (H, W, C) numpy.ndarray of uint8
        ``C`` is 1, 3 or 4.

    Raises
    ------
    FileFormatError
        If the file is not a PNG of a supported kind (names the path).

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> out = save_png(os.path.join(tempfile.mkdtemp(), "g.png"), np.full((4, 5), 7, np.uint8))
    >>> read_png(out).shape
    (4, 5, 1)
    """
    raw = Path(path).read_bytes()
    if not raw.startswith(_SIGNATURE):
        raise FileFormatError(f"{path}: not a PNG file", path=str(path))
    pos, idat, header = 8, [], None
    while pos + 8 <= len(raw):
        (length,) = struct.unpack(">I", raw[pos : pos + 4])
        kind = raw[pos + 4 : pos + 8]
        body = raw[pos + 8 : pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if header is None:
        raise FileFormatError(f"{path}: PNG has no IHDR chunk", path=str(path))
    W, H, depth, ctype, _, _, interlace = header
    if depth != 8 or ctype not in _CHANNELS or interlace:
        raise FileFormatError(
            f"{path}: only 8-bit non-interlaced grey/RGB/RGBA PNGs are supported", path=str(path)
        )
    C = _CHANNELS[ctype]
    data = np.frombuffer(zlib.decompress(b"".join(idat)), dtype=np.uint8)
    data = data.reshape(H, 1 + W * C)
    out = np.zeros((H, W * C), dtype=np.int32)
    prev = np.zeros(W * C, dtype=np.int32)
    for r in range(H):  # filters depend on the previous row: one pass per row
        kind, line = data[r, 0], data[r, 1:].astype(np.int32)
        if kind == 0:
            cur = line
        elif kind == 2:
            cur = (line + prev) % 256
        elif kind == 1:  # Sub: a running sum along the row, per channel
            cur = (np.cumsum(line.reshape(W, C), axis=0) % 256).ravel()
        elif kind in (3, 4):  # Average, Paeth: sequential along the row (reader only)
            cur = _unfilter_sequential(int(kind), line.tolist(), prev.tolist(), C)
        else:
            raise FileFormatError(f"{path}: bad PNG filter type {kind} in row {r}", path=str(path))
        out[r] = cur
        prev = cur
    return out.astype(np.uint8).reshape(H, W, C)
