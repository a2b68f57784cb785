"""Tests for ddgkit.render.png (PNG writer and reader built on zlib)."""

import struct
import zlib

import numpy as np
import pytest

from ddgkit.errors import FileFormatError, ParameterError
from ddgkit.render.png import read_png, save_png


@pytest.mark.parametrize("shape", [(5, 7), (5, 7, 3), (5, 7, 4), (1, 1, 3)])
def test_round_trip_is_lossless(tmp_path, rng, shape):
    img = rng.integers(0, 256, size=shape, dtype=np.uint8)
    out = save_png(tmp_path / "a.png", img)
    back = read_png(out)
    np.testing.assert_array_equal(back.reshape(img.shape), img)


def test_float_images_are_scaled_clipped_and_rounded(tmp_path):
    img = np.array([[[0.0, 0.5, 1.0], [-1.0, 2.0, 0.2]]])
    back = read_png(save_png(tmp_path / "f.png", img))
    np.testing.assert_array_equal(back[0], [[0, 128, 255], [0, 255, 51]])


def test_file_structure_and_checksums(tmp_path):
    # signature, then IHDR with width, height, depth 8 and colour type 2 (RGB); valid CRCs
    raw = save_png(tmp_path / "s.png", np.zeros((3, 4, 3), np.uint8)).read_bytes()
    assert raw[:8] == b"\x89PNG\r\n\x1a\n"
    pos, kinds = 8, []
    while pos < len(raw):
        (n,) = struct.unpack(">I", raw[pos : pos + 4])
        kind, body = raw[pos + 4 : pos + 8], raw[pos + 8 : pos + 8 + n]
        (crc,) = struct.unpack(">I", raw[pos + 8 + n : pos + 12 + n])
        assert crc == zlib.crc32(kind + body) & 0xFFFFFFFF
        kinds.append(kind)
        if kind == b"IHDR":
            assert struct.unpack(">IIBBBBB", body) == (4, 3, 8, 2, 0, 0, 0)
        pos += 12 + n
    assert kinds == [b"IHDR", b"IDAT", b"IEND"]


def _png_with_filters(img, filters):
    """Encode ``img`` (H, W, C) by hand with the given filter type per row."""
    H, W, C = img.shape
    a = img.astype(np.int64)
    rows = []
    for r in range(H):
        cur = a[r].ravel()
        prev = a[r - 1].ravel() if r else np.zeros_like(cur)
        left = np.r_[np.zeros(C, np.int64), cur[:-C]]
        upleft = np.r_[np.zeros(C, np.int64), prev[:-C]]
        f = filters[r % len(filters)]
        if f == 0:
            pred = 0 * cur
        elif f == 1:
            pred = left
        elif f == 2:
            pred = prev
        elif f == 3:
            pred = (left + prev) // 2
        else:
            p = left + prev - upleft
            pa, pb, pc = abs(p - left), abs(p - prev), abs(p - upleft)
            pred = np.where((pa <= pb) & (pa <= pc), left, np.where(pb <= pc, prev, upleft))
        rows.append(bytes([f]) + ((cur - pred) % 256).astype(np.uint8).tobytes())
    def chunk(k, d):
        return struct.pack(">I", len(d)) + k + d + struct.pack(">I", zlib.crc32(k + d))
    ctype = {1: 0, 3: 2, 4: 6}[C]
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, 8, ctype, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"".join(rows))) + chunk(b"IEND", b""))


def test_reader_undoes_all_five_filters(tmp_path, rng):
    img = rng.integers(0, 256, size=(10, 6, 4), dtype=np.uint8)
    path = tmp_path / "filters.png"
    path.write_bytes(_png_with_filters(img, [0, 1, 2, 3, 4]))
    np.testing.assert_array_equal(read_png(path), img)


@pytest.mark.crosscheck
def test_pillow_reads_what_we_write(tmp_path, rng):
    Image = pytest.importorskip("PIL.Image")
    img = rng.integers(0, 256, size=(9, 11, 4), dtype=np.uint8)
    with Image.open(save_png(tmp_path / "p.png", img)) as im:
        np.testing.assert_array_equal(np.asarray(im), img)


@pytest.mark.parametrize("bad", [np.zeros((2, 2, 2), np.uint8), np.zeros(3, np.uint8),
                                 np.zeros((0, 4, 3), np.uint8)])
def test_bad_shapes_are_rejected(tmp_path, bad):
    with pytest.raises(ParameterError, match="shape"):
        save_png(tmp_path / "x.png", bad)


def test_bad_dtype_and_nan_are_rejected(tmp_path):
    with pytest.raises(ParameterError, match="dtype"):
        save_png(tmp_path / "x.png", np.zeros((2, 2), np.int32))
    with pytest.raises(ParameterError, match="non-finite"):
        save_png(tmp_path / "x.png", np.full((2, 2), np.nan))


def test_reading_a_non_png_names_the_file(tmp_path):
    p = tmp_path / "not.png"
    p.write_bytes(b"GIF89a....")
    with pytest.raises(FileFormatError, match="not.png"):
        read_png(p)
