"""PNG files, encoded and decoded by Pillow.

Only what ddgkit needs: 8-bit greyscale, RGB and RGBA images as NumPy arrays,
row 0 at the top. Pillow (a core dependency, README "Dependencies") does the
filtering and compression; these functions check shapes and types and name
the file in every error.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from PIL import Image, UnidentifiedImageError

from .._typing import ArrayLike
from ..errors import FileFormatError, ParameterError

__all__ = ["save_png", "read_png", "png_bytes"]

_MODES = {1: "L", 3: "RGB", 4: "RGBA"}  # channels -> Pillow mode


def _as_image(image: ArrayLike) -> np.ndarray:
    a = np.asarray(image)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in _MODES or a.shape[0] < 1 or a.shape[1] < 1:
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


def png_bytes(image: ArrayLike) -> bytes:
    r"""The PNG encoding of an image (what :func:`save_png` writes), as bytes.

    Parameters
    ----------
    image : (H, W), (H, W, 3) or (H, W, 4) array_like
        ``uint8`` values, or floats in ``[0, 1]`` (clipped and rounded).

    Returns
    -------
    bytes
        A complete PNG file.

    Raises
    ------
    ParameterError
        On a wrong shape or dtype.

    Examples
    --------
    >>> import numpy as np
    >>> png_bytes(np.zeros((2, 3, 3), np.uint8))[:8]
    b'\x89PNG\r\n\x1a\n'
    """
    a = _as_image(image)
    pic = Image.fromarray(a[:, :, 0] if a.shape[2] == 1 else a)
    buf = io.BytesIO()
    pic.save(buf, format="PNG")
    return buf.getvalue()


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

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> img = np.zeros((2, 3, 3), dtype=np.uint8); img[0, 0] = (255, 0, 0)
    >>> out = save_png(os.path.join(tempfile.mkdtemp(), "tiny.png"), img)
    >>> bool(np.array_equal(read_png(out), img))
    True
    """
    data = png_bytes(image)
    out = Path(path)
    out.write_bytes(data)
    return out


def read_png(path: str | os.PathLike[str]) -> NDArray[np.uint8]:
    """Read an 8-bit greyscale, RGB or RGBA PNG file.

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
    OSError
        If the file cannot be read.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> out = save_png(os.path.join(tempfile.mkdtemp(), "g.png"), np.full((4, 5), 7, np.uint8))
    >>> read_png(out).shape
    (4, 5, 1)
    """
    raw = Path(path).read_bytes()
    try:
        with Image.open(io.BytesIO(raw)) as pic:
            if pic.format != "PNG":
                raise FileFormatError(f"{path}: not a PNG file", path=str(path))
            if pic.mode not in ("L", "RGB", "RGBA"):
                raise FileFormatError(
                    f"{path}: only 8-bit grey/RGB/RGBA PNGs are supported (this one is "
                    f"{pic.mode})", path=str(path))
            a = np.asarray(pic.convert(pic.mode), dtype=np.uint8)
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        if isinstance(exc, FileFormatError):
            raise
        raise FileFormatError(f"{path}: not a readable PNG file ({exc})", path=str(path)) from None
    return a[:, :, None] if a.ndim == 2 else a
