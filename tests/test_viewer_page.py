"""Tests for ddgkit.render.viewer: the HTML page and the data embedded in it."""

import base64
import json
import re

import numpy as np
import pytest

from ddgkit.errors import MeshError, ParameterError
from ddgkit.render.colormaps import COLORMAPS
from ddgkit.render.viewer import _pack, _unpack, _unpack_faces, viewer_html, write_viewer
from ddgkit.shapes import grid, icosphere


def embedded(page):
    m = re.search(r'<script type="application/json" id="ddgkit-data">(.*?)</script>', page, re.S)
    return json.loads(m.group(1))


def decode(b64, dtype):
    return np.frombuffer(base64.b64decode(b64), dtype=dtype)


def test_page_is_self_contained():
    V, F = icosphere(1.0, 1)
    page = viewer_html(V, F, {"z": V[:, 2]})
    assert page.startswith("<!DOCTYPE html>")
    # nothing is fetched: no URLs, no external scripts, styles or images
    assert not re.search(r"https?://|<script[^>]+src=|<link|<img|@import|url\(", page)
    assert "window.ddgkitViewer" in page and "webgl2" in page


def test_mesh_and_fields_round_trip_through_the_page():
    V, F = grid(4, 3, size=(2.0, 1.5))
    V[:, 2] = V[:, 0] ** 2
    fields = {"x": V[:, 0], "bump": np.arange(len(V), dtype=float)}
    data = embedded(viewer_html(V, F, fields, default_field="bump", labels={"x": "x (m)"}))
    assert (data["n"], data["m"]) == (len(V), len(F))
    # the same triangles (each starting at its smallest vertex, orientation kept), reordered
    G = _unpack_faces(data["indices"])
    k = np.argmin(F, axis=1)
    R = F[np.arange(len(F))[:, None], (k[:, None] + np.arange(3)) % 3]
    assert sorted(map(tuple, G.tolist())) == sorted(map(tuple, R.tolist()))
    # positions are centred on the bounding box, scaled to unit radius, 16-bit planar
    ctr = 0.5 * (V.min(0) + V.max(0))
    r = np.linalg.norm(V - ctr, axis=1).max()
    q = _unpack(data["positions"]).reshape(3, -1).T
    P = q / data["plevels"] * 2 - 1
    np.testing.assert_allclose(P, (V - ctr) / r, atol=1.0 / data["plevels"])
    assert [f["name"] for f in data["fields"]] == ["x", "bump"]
    assert data["default"] == "bump"
    for f, values in zip(data["fields"], fields.values(), strict=True):
        u = f["qlo"] + _unpack(f["values"]) * (f["qhi"] - f["qlo"]) / data["levels"]
        np.testing.assert_allclose(u, values, atol=np.ptp(values) / data["levels"])
    assert data["fields"][0]["label"] == "x (m)" and data["fields"][1]["label"] == "bump"
    assert set(data["colormaps"]) == set(COLORMAPS)


def test_packing_is_lossless_and_wraps_around():
    rng = np.random.default_rng(1)
    for a, dtype in ((rng.integers(0, 65536, 1000).astype(np.uint16), "<u2"),
                     (rng.integers(0, 2**32, 999, dtype=np.uint64).astype(np.uint32), "<u4")):
        np.testing.assert_array_equal(_unpack(_pack(a, dtype)), a)


def test_unreachable_values_get_their_own_code():
    V, F = icosphere(1.0, 1)
    d = np.linalg.norm(V - V[0], axis=1)
    d[:3] = np.inf
    data = embedded(viewer_html(V, F, {"d": d}))
    f, data_levels = data["fields"][0], data["levels"]
    q = _unpack(f["values"])
    assert np.all(q[:3] == data_levels + 1) and np.all(q[3:] <= data_levels)
    assert f["scale"]["n_unreachable"] == 3 and np.isfinite(f["hi"])


def test_embedded_strings_escape_markup_and_line_separators():
    V, F = icosphere(1.0, 1)
    evil = "<!--<script>&\u2028\u2029>"
    page = viewer_html(V, F, {evil: V[:, 0]}, title=evil, labels={evil: evil})
    blob = re.search(r'id="ddgkit-data">(.*?)</script>', page, re.S).group(1)
    for ch in "<>&\u2028\u2029":
        assert ch not in blob
    data = json.loads(blob)
    assert data["title"] == evil and data["fields"][0]["name"] == evil
    assert data["fields"][0]["label"] == evil


def test_page_opens_on_the_front_of_the_mesh():
    from ddgkit.datasets import load_spot

    V, F = load_spot()  # spot faces -z: the front is azimuth 180
    data = embedded(viewer_html(V, F))
    np.testing.assert_allclose(data["front"], [-np.pi, 0.0])


def test_field_limits_are_robust_and_signed_fields_diverge():
    V, F = icosphere(1.0, 2)
    s = V[:, 2].copy()
    s[0] = 1e6  # a spike must not set the colour range
    data = embedded(viewer_html(V, F, {"signed": s, "positive": V[:, 2] + 2}))
    signed, positive = data["fields"]
    assert signed["cmap"] == "coolwarm" and signed["lo"] == -signed["hi"] and signed["hi"] < 2
    assert signed["max"] == 1e6
    # a smooth field keeps its full range under the robust rule (no spiky tail)
    assert positive["cmap"] == "heat" and (positive["lo"], positive["hi"]) == (1.0, 3.0)


def test_options_override_the_automatic_choices():
    V, F = icosphere(1.0, 1)
    data = embedded(viewer_html(V, F, {"z": V[:, 2]}, limits=(0, 0.5), diverging=False,
                                cmap="magma", isolines=4))
    f = data["fields"][0]
    assert (f["lo"], f["hi"], f["cmap"]) == (0.0, 0.5, "magma") and data["isolines"] == 4


def test_no_fields_gives_a_plain_mesh():
    V, F = icosphere(1.0, 1)
    data = embedded(viewer_html(V, F))
    assert data["fields"] == [] and data["default"] is None


def test_markup_in_names_cannot_break_out_of_the_page():
    V, F = icosphere(1.0, 1)
    evil = "</script><script>alert(1)</script>"
    page = viewer_html(V, F, {evil: V[:, 0]}, title=evil)
    assert page.count("</script>") == 2  # only the page's own two script elements
    assert embedded(page)["fields"][0]["name"] == evil


def test_write_viewer_writes_the_page(tmp_path):
    V, F = icosphere(1.0, 1)
    out = write_viewer(tmp_path / "v.html", V, F, {"z": V[:, 2]}, title="ball")
    assert out == tmp_path / "v.html"
    assert out.read_text(encoding="utf-8") == viewer_html(V, F, {"z": V[:, 2]}, title="ball")


# -- errors -------------------------------------------------------------------


def test_field_errors_name_the_field_and_vertex():
    V, F = icosphere(1.0, 1)
    with pytest.raises(ParameterError, match=r"fields\['k'\].*42 rows"):
        viewer_html(V, F, {"k": [1.0, 2.0]})
    bad = V[:, 0].copy()
    bad[5] = np.nan
    with pytest.raises(ParameterError, match=r"fields\['k'\].*vertex 5"):
        viewer_html(V, F, {"k": bad})
    with pytest.raises(ParameterError, match="one value per vertex"):
        viewer_html(V, F, {"k": V})
    with pytest.raises(ParameterError, match="field names"):
        viewer_html(V, F, {"": V[:, 0]})


def test_unknown_default_field_and_cmap_are_rejected():
    V, F = icosphere(1.0, 1)
    with pytest.raises(ParameterError, match=r"default_field` 'y'"):
        viewer_html(V, F, {"x": V[:, 0]}, default_field="y")
    with pytest.raises(ParameterError, match="cmap"):
        viewer_html(V, F, {"x": V[:, 0]}, cmap="jet")
    with pytest.raises(ParameterError, match="isolines"):
        viewer_html(V, F, {"x": V[:, 0]}, isolines=0)


def test_bad_mesh_names_the_face():
    with pytest.raises(MeshError, match=r"face 0 .*vertex 3"):
        viewer_html(np.eye(3), [[0, 1, 3]])


def test_limits_are_validated_even_without_fields():
    V, F = icosphere(1.0, 1)
    with pytest.raises(ParameterError, match="limits") as info:
        viewer_html(V, F, limits="no-such-option")
    assert info.value.parameter == "limits"
    with pytest.raises(ParameterError, match="limits"):
        viewer_html(V, F, {"z": V[:, 2]}, limits=(1.0, 0.0))


def test_page_is_under_a_quarter_of_the_float32_page():
    V, F = grid(200, 200, size=(2.0, 2.0))
    V[:, 2] = 0.1 * np.sin(3 * V[:, 0]) * np.cos(2 * V[:, 1])
    rng = np.random.default_rng(0)
    fields = {f"f{i}": np.sin((i + 1) * V[:, 0]) + 1e-3 * rng.standard_normal(len(V))
              for i in range(5)}
    page = viewer_html(V, F, fields)
    # float32 positions and fields, uint32 indices, in base64 (the page before issue 24)
    float32 = 4 / 3 * (12 * len(V) + 12 * len(F) + 4 * len(V) * len(fields))
    assert len(page.encode()) < 0.25 * float32
