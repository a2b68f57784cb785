"""Tests for ddgkit.render.panels (several fields in one picture)."""

import numpy as np
import pytest

from ddgkit.errors import ParameterError
from ddgkit.render.panels import _title_strip, render_fields, render_fields_png, tile_images
from ddgkit.render.png import read_png
from ddgkit.render.raster import render_mesh
from ddgkit.shapes import torus


@pytest.fixture
def ring():
    return torus(2.0, 0.7, 24, 12)


def test_panels_are_the_single_field_renders_below_a_title(ring):
    V, F = ring
    fields = {"x": V[:, 0], "z": V[:, 2] + 5.0, "x again": V[:, 0]}
    img = render_fields(V, F, fields, width=150, height=120, columns=2, views="front")
    assert img.shape == (240, 300, 3)
    # a title strip at scale 1; below it, exactly render_mesh of the field
    t = _title_strip(1)
    for (name, values), (r, c) in zip(fields.items(), [(0, 0), (0, 1), (1, 0)], strict=True):
        signed = name.startswith("x")
        expect = render_mesh(V, F, values, limits="robust", diverging=signed, views="front",
                             width=150, height=120 - t)
        panel = img[r * 120 : (r + 1) * 120, c * 150 : (c + 1) * 150]
        assert np.array_equal(panel[t:], expect)
        assert (panel[:t] < 100).any()  # the title's ink
    assert np.all(img[120:, 150:] == 255)  # the unused cell
    assert not np.array_equal(img[:t, :150], img[120:120 + t, :150])  # the titles differ


def test_face_fields_are_detected_by_length(ring):
    V, F = ring
    img = render_fields(V, F, {"per face": np.arange(len(F), dtype=float)}, width=120,
                        height=100, titles=False)
    expect = render_mesh(V, F, np.arange(len(F), dtype=float), per="face", limits="robust",
                         views="iso", width=120, height=100)
    assert np.array_equal(img, expect)


def test_png_is_written(ring, tmp_path):
    V, F = ring
    out = render_fields_png(tmp_path / "p.png", V, F, {"x": V[:, 0]}, width=80, height=70)
    assert read_png(out).shape == (70, 80, 3)


def test_errors_name_the_field(ring):
    V, F = ring
    with pytest.raises(ParameterError, match="at least one"):
        render_fields(V, F, {})
    with pytest.raises(ParameterError, match=r"field 'bad'.*rows"):
        render_fields(V, F, {"ok": V[:, 0], "bad": [1.0, 2.0]})
    with pytest.raises(ParameterError, match="opaque"):
        render_fields(V, F, {"x": V[:, 0]}, background="transparent")
    with pytest.raises(ParameterError, match="columns"):
        render_fields(V, F, {"x": V[:, 0]}, columns=0)


@pytest.mark.parametrize("height", [100, 479, 500, 800])
def test_panel_size_is_exact_with_titles(ring, height):
    V, F = ring
    img = render_fields(V, F, {"a": V[:, 0], "b": V[:, 2]}, width=260, height=height,
                        supersample=1)
    assert img.shape == (height, 520, 3)


def test_tiles_are_centred_in_equal_cells():
    a = np.zeros((20, 30, 3), np.uint8)
    b = np.full((10, 10, 3), 100, np.uint8)
    out = tile_images([a, b, a], columns=2)
    assert out.shape == (40, 60, 3)
    assert np.all(out[:20, :30] == 0)  # a fills its cell
    assert np.all(out[5:15, 40:50] == 100)  # b centred in a 20 x 30 cell
    assert np.all(out[:5, 30:] == 255) and np.all(out[20:, 30:] == 255)  # gaps: background


def test_titles_are_drawn_above_each_tile():
    a = np.full((20, 60, 3), 128, np.uint8)
    out = tile_images([a, a], titles=["left", "right"], title_scale=1)
    strip = _title_strip(1)  # the title's line of text and its margins
    assert out.shape == (20 + strip, 120, 3)
    assert np.array_equal(out[strip:, :60], a)
    ink = out[:strip] < 100  # dark, anti-aliased ink
    assert ink[:, :60].any() and ink[:, 60:].any()
    assert not np.array_equal(ink[:, :60], ink[:, 60:])  # different words


def test_tile_errors():
    a = np.zeros((4, 4, 3), np.uint8)
    with pytest.raises(ParameterError, match="at least one"):
        tile_images([])
    with pytest.raises(ParameterError, match="item 1"):
        tile_images([a, np.zeros((4, 4), np.uint8)])
    with pytest.raises(ParameterError, match="titles"):
        tile_images([a, a], titles=["x"])
    with pytest.raises(ParameterError, match="opaque"):
        tile_images([a], background="transparent")
