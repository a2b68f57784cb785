"""A self-contained interactive WebGL page for a mesh and its scalar fields.

:func:`write_viewer` writes one HTML file that needs no network and no
library: the mesh and every field are embedded as base64 little-endian
``Float32`` / ``Uint32`` arrays, and the page's script (written for ddgkit,
below) draws them with WebGL 2. Drag orbits, the wheel zooms, double-click
resets the view, a ``<select>`` switches the field, and a checkbox toggles
isolines, which the fragment shader draws where the normalised value crosses
a level (``fract`` of the value per level step, widened by ``fwidth`` so the
lines stay about one pixel wide at any zoom).

For programs and tests the page exposes ``window.ddgkitViewer`` with
``ready`` (true after the first frame), ``error`` (a message, or null),
``fields`` (the names), ``field`` (the current name), ``setField(name)``,
``setIsolines(on)``, ``setView(yaw, pitch, zoom)``, ``pixels()`` (the
canvas as base64 RGBA, bottom row first) and ``frames`` (frames drawn).
Opening ``page.html#field=NAME`` starts on that field.
"""

from __future__ import annotations

import base64
import html
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_count, as_mesh, as_vertex_values, mesh_function
from ..errors import ParameterError
from .colormaps import COLORMAPS, color_limits

__all__ = ["write_viewer", "viewer_html"]


def _b64(a: np.ndarray, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(a, dtype=dtype).tobytes()).decode("ascii")


def _field_entry(
    name: str,
    values: FloatArray,
    limits: None | str | Sequence[float],
    diverging: bool | None,
    cmap: str | None,
    label: str,
) -> dict[str, object]:
    lo0, hi0 = color_limits(values, limits)
    div = (lo0 < 0.0 < hi0) if diverging is None else bool(diverging)
    lo, hi = color_limits(values, limits, diverging=div)
    cm = cmap if cmap is not None else ("coolwarm" if div else "viridis")
    return {
        "name": name,
        "label": label or name,
        "values": _b64(values, "<f4"),
        "lo": lo,
        "hi": hi,
        "min": float(values.min()) if values.size else 0.0,
        "max": float(values.max()) if values.size else 0.0,
        "cmap": cm,
    }


@mesh_function
def viewer_html(
    V: ArrayLike,
    F: ArrayLike,
    fields: Mapping[str, ArrayLike] | None = None,
    *,
    title: str = "ddgkit viewer",
    default_field: str | None = None,
    limits: None | str | Sequence[float] = "robust",
    diverging: bool | None = None,
    cmap: str | None = None,
    isolines: int = 10,
    labels: Mapping[str, str] | None = None,
) -> str:
    """Text of the viewer page that :func:`write_viewer` writes.

    Parameters
    ----------
    V, F, fields, title, default_field, limits, diverging, cmap, isolines, labels
        As in :func:`write_viewer`.

    Returns
    -------
    page : str
        A complete HTML document.

    Raises
    ------
    MeshError, ParameterError
        As :func:`write_viewer`.

    Examples
    --------
    >>> page = viewer_html([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], {"x": [0, 1, 0]})
    >>> page.startswith("<!DOCTYPE html>"), "ddgkitViewer" in page, "http" in page
    (True, True, False)
    """
    V, F = as_mesh(V, F)
    n = V.shape[0]
    fields = {} if fields is None else dict(fields)
    labels = {} if labels is None else dict(labels)
    isolines = as_count(isolines, "isolines", minimum=1)
    color_limits(np.zeros(0), limits)  # validate `limits` even when there are no fields
    if cmap is not None and cmap not in COLORMAPS:
        opts = ", ".join(repr(c) for c in COLORMAPS)
        raise ParameterError(f"`cmap` must be one of {opts}; got {cmap!r}", parameter="cmap")
    entries = []
    for name, values in fields.items():
        if not isinstance(name, str) or not name:
            raise ParameterError(f"field names must be non-empty strings; got {name!r}",
                                 parameter="fields")
        u = as_vertex_values(values, n, name=f"fields[{name!r}]")
        if u.ndim != 1:
            raise ParameterError(
                f"`fields[{name!r}]` must be one value per vertex, shape ({n},); got {u.shape}",
                parameter="fields",
            )
        entries.append(_field_entry(name, u, limits, diverging, cmap, labels.get(name, "")))
    if default_field is None:
        default_field = str(entries[0]["name"]) if entries else None
    elif default_field not in fields:
        raise ParameterError(
            f"`default_field` {default_field!r} is not one of the fields {list(fields)}",
            parameter="default_field",
        )
    # centre on the bounding box and scale to unit radius (float32 keeps detail)
    used = np.zeros(n, dtype=bool)
    used[F.ravel()] = True
    Vu = V[used] if used.any() else np.zeros((1, 3))
    ctr = 0.5 * (Vu.min(0) + Vu.max(0))
    radius = float(np.linalg.norm(Vu - ctr, axis=1).max()) or 1.0
    P = np.where(used[:, None], (V - ctr) / radius, 0.0)
    data = {
        "title": title,
        "n": n,
        "m": int(F.shape[0]),
        "positions": _b64(P, "<f4"),
        "indices": _b64(F, "<u4"),
        "fields": entries,
        "default": default_field,
        "isolines": isolines,
        "colormaps": {k: [list(c) for c in v] for k, v in COLORMAPS.items()},
    }
    blob = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    return (
        _PAGE.replace("@TITLE@", html.escape(title))
        .replace("@DATA@", blob)
        .replace("@SCRIPT@", _SCRIPT)
    )


@mesh_function
def write_viewer(
    path: str | os.PathLike[str],
    V: ArrayLike,
    F: ArrayLike,
    fields: Mapping[str, ArrayLike] | None = None,
    *,
    title: str = "ddgkit viewer",
    default_field: str | None = None,
    limits: None | str | Sequence[float] = "robust",
    diverging: bool | None = None,
    cmap: str | None = None,
    isolines: int = 10,
    labels: Mapping[str, str] | None = None,
) -> Path:
    r"""Write one self-contained HTML page that shows a mesh and its fields in 3-D.

    Each field ``s`` is coloured per fragment from its normalised value

    .. math::

        t = \operatorname{clip}\!\left(\frac{s - \ell}{u - \ell}, 0, 1\right),

    with ``s`` interpolated linearly across each triangle and ``(l, u)`` the
    field's own colour limits. Isolines sit at ``l + k (u - l) / (K + 1)``
    for ``k = 1..K``.

    Parameters
    ----------
    path : str or path-like
        Output ``.html`` file.
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    fields : mapping of str to (n,) array_like of float, optional
        Named per-vertex fields, shown in this order in the selector. With no
        fields the mesh is drawn plain grey.
    title : str
        Page title and heading.
    default_field : str, optional
        Field shown first (default: the first one).
    limits : None, "robust" or (lo, hi)
        Colour limits of every field, see
        :func:`~ddgkit.render.color_limits`; ``"robust"`` (2nd to 98th
        percentile) is the default because discrete curvature has spikes.
    diverging : bool, optional
        Centre the limits on zero with a diverging map. Default: per field,
        when its limits straddle zero.
    cmap : str, optional
        One map for all fields (default ``"coolwarm"`` for diverging fields
        and ``"viridis"`` otherwise).
    isolines : int
        Number of isolines ``K`` when they are switched on.
    labels : mapping of str to str, optional
        Colour-bar caption per field, e.g. units (default: the name).

    Returns
    -------
    path : pathlib.Path
        The file written.

    Raises
    ------
    MeshError
        On an invalid mesh (names the face or vertex).
    ParameterError
        On a field of the wrong length or with a non-finite value (names the
        field and the vertex), an unknown ``default_field`` or ``cmap``.
    OSError
        If the file cannot be written.

    See Also
    --------
    render_mesh : A static PNG picture of the same data.

    Notes
    -----
    The page needs a browser with WebGL 2 (any current browser; headless
    Chromium with SwiftShader works). Its size is about ``16 n + 16 m``
    bytes plus ``5.4 n`` per field (base64), e.g. 3.5 MB for a 100k-face
    mesh with four fields. Positions are centred and scaled to unit radius
    before they are stored as float32.

    Examples
    --------
    >>> import os, tempfile
    >>> from ddgkit.shapes import icosphere
    >>> V, F = icosphere(1.0, 2)
    >>> out = write_viewer(os.path.join(tempfile.mkdtemp(), "s.html"), V, F,
    ...                    {"height": V[:, 2], "x": V[:, 0]}, title="sphere")
    >>> "sphere" in out.read_text()
    True
    """
    page = viewer_html(
        V, F, fields, title=title, default_field=default_field, limits=limits,
        diverging=diverging, cmap=cmap, isolines=isolines, labels=labels,
    )
    out = Path(path)
    out.write_text(page, encoding="utf-8")
    return out


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="ddgkit">
<title>@TITLE@</title>
<style>
  html, body { margin: 0; height: 100%; overflow: hidden; background: #ffffff;
               font: 13px/1.3 system-ui, sans-serif; color: #222; }
  #view { position: absolute; inset: 0; width: 100%; height: 100%; display: block;
          cursor: grab; }
  #panel { position: absolute; left: 10px; top: 8px; background: rgba(255,255,255,0.85);
           padding: 6px 8px; border-radius: 4px; }
  #panel h1 { font-size: 14px; margin: 0 0 4px 0; }
  #legend { position: absolute; right: 14px; top: 40px; bottom: 40px; width: 70px; }
  #legend canvas { position: absolute; left: 0; top: 18px; bottom: 18px; width: 18px;
                   height: calc(100% - 36px); border: 1px solid #333; }
  #legend .max { position: absolute; left: 24px; top: 12px; }
  #legend .min { position: absolute; left: 24px; bottom: 12px; }
  #legend .name { position: absolute; right: 0; top: -4px; white-space: nowrap; }
  #message { position: absolute; left: 10px; bottom: 8px; color: #a00; }
</style>
</head>
<body>
<canvas id="view"></canvas>
<div id="panel">
  <h1>@TITLE@</h1>
  <label>field <select id="field"></select></label>
  <label><input type="checkbox" id="isolines"> isolines</label>
</div>
<div id="legend"><div class="name" id="legend-name"></div><canvas id="legend-bar" width="1"
  height="256"></canvas><div class="max" id="legend-max"></div><div class="min"
  id="legend-min"></div></div>
<div id="message"></div>
<script type="application/json" id="ddgkit-data">@DATA@</script>
<script>
@SCRIPT@
</script>
</body>
</html>
"""

# The viewer script (WebGL 2, no libraries). Kept small and readable on purpose.
_SCRIPT = r"""
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("ddgkit-data").textContent);
  var api = { ready: false, fields: data.fields.map(function (f) { return f.name; }),
              field: null, isolines: false, frames: 0, error: null };
  window.ddgkitViewer = api;

  function fail(msg) {
    api.error = msg;
    document.getElementById("message").textContent = msg;
  }
  function decode(b64, Type) {
    var bin = atob(b64), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  var canvas = document.getElementById("view");
  var gl = canvas.getContext("webgl2", { antialias: true, preserveDrawingBuffer: true });
  if (!gl) { fail("This page needs WebGL 2, which this browser does not provide."); return; }

  var P = decode(data.positions, Float32Array);
  var I = decode(data.indices, Uint32Array);
  var n = data.n, m = data.m;

  // area-weighted vertex normals
  var N = new Float32Array(3 * n);
  for (var f = 0; f < m; f++) {
    var a = 3 * I[3 * f], b = 3 * I[3 * f + 1], c = 3 * I[3 * f + 2];
    var ux = P[b] - P[a], uy = P[b + 1] - P[a + 1], uz = P[b + 2] - P[a + 2];
    var vx = P[c] - P[a], vy = P[c + 1] - P[a + 1], vz = P[c + 2] - P[a + 2];
    var nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    N[a] += nx; N[a + 1] += ny; N[a + 2] += nz;
    N[b] += nx; N[b + 1] += ny; N[b + 2] += nz;
    N[c] += nx; N[c + 1] += ny; N[c + 2] += nz;
  }

  var VS = "#version 300 es\n" +
    "in vec3 aPos; in vec3 aNor; in float aVal;\n" +
    "uniform mat4 uModelView; uniform mat4 uProj;\n" +
    "out vec3 vNor; out float vVal;\n" +
    "void main() {\n" +
    "  vNor = mat3(uModelView) * aNor; vVal = aVal;\n" +
    "  gl_Position = uProj * (uModelView * vec4(aPos, 1.0));\n" +
    "}\n";
  var FS = "#version 300 es\nprecision highp float;\n" +
    "in vec3 vNor; in float vVal;\n" +
    "uniform sampler2D uMap; uniform float uLo; uniform float uHi;\n" +
    "uniform bool uHasField; uniform bool uIso; uniform float uLevels;\n" +
    "out vec4 outColor;\n" +
    "void main() {\n" +
    "  vec3 nrm = normalize(vNor);\n" +
    "  float lam = abs(dot(nrm, normalize(vec3(-0.35, 0.45, 1.0))));\n" +
    "  vec3 col = vec3(0.78, 0.78, 0.80);\n" +
    "  if (uHasField) {\n" +
    "    float t = (vVal - uLo) / (uHi - uLo);\n" +
    "    col = texture(uMap, vec2(clamp(t, 0.0, 1.0), 0.5)).rgb;\n" +
    "    if (uIso) {\n" +
    "      float q = t * (uLevels + 1.0);\n" +
    "      float d = abs(fract(q + 0.5) - 0.5);\n" +
    "      float w = max(fwidth(q), 1e-6);\n" +
    "      float on = 1.0 - smoothstep(0.5 * w, 1.5 * w, d);\n" +
    "      if (q < 0.5 || q > uLevels + 0.5) on = 0.0;\n" +
    "      col = mix(col, vec3(0.08), on);\n" +
    "    }\n" +
    "  }\n" +
    "  outColor = vec4(col * (0.3 + 0.7 * lam), 1.0);\n" +
    "}\n";

  function shader(type, src) {
    var s = gl.createShader(type);
    gl.shaderSource(s, src); gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }
  var prog = gl.createProgram();
  try {
    gl.attachShader(prog, shader(gl.VERTEX_SHADER, VS));
    gl.attachShader(prog, shader(gl.FRAGMENT_SHADER, FS));
  } catch (e) { fail("shader error: " + e.message); return; }
  gl.linkProgram(prog);
  if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) { fail(gl.getProgramInfoLog(prog)); return; }
  gl.useProgram(prog);
  var loc = {};
  ["uModelView", "uProj", "uMap", "uLo", "uHi", "uHasField", "uIso", "uLevels"].forEach(
    function (u) { loc[u] = gl.getUniformLocation(prog, u); });

  function buffer(target, array) {
    var buf = gl.createBuffer();
    gl.bindBuffer(target, buf); gl.bufferData(target, array, gl.STATIC_DRAW);
    return buf;
  }
  var vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  function attribute(name, buf, size) {
    var l = gl.getAttribLocation(prog, name);
    if (l < 0) return;
    gl.bindBuffer(gl.ARRAY_BUFFER, buf);
    gl.enableVertexAttribArray(l);
    gl.vertexAttribPointer(l, size, gl.FLOAT, false, 0, 0);
  }
  attribute("aPos", buffer(gl.ARRAY_BUFFER, P), 3);
  attribute("aNor", buffer(gl.ARRAY_BUFFER, N), 3);
  buffer(gl.ELEMENT_ARRAY_BUFFER, I);
  var valLoc = gl.getAttribLocation(prog, "aVal");
  var zeroVals = buffer(gl.ARRAY_BUFFER, new Float32Array(n));
  var valueBuffers = {};

  // colour maps: control colours at even positions, interpolated to 256 texels
  function mapTexels(name) {
    var stops = data.colormaps[name], k = stops.length - 1, out = new Uint8Array(256 * 4);
    for (var i = 0; i < 256; i++) {
      var t = i / 255 * k, j = Math.min(Math.floor(t), k - 1), s = t - j;
      for (var ch = 0; ch < 3; ch++)
        out[4 * i + ch] = Math.round(255 * ((1 - s) * stops[j][ch] + s * stops[j + 1][ch]));
      out[4 * i + 3] = 255;
    }
    return out;
  }
  var tex = gl.createTexture();
  gl.activeTexture(gl.TEXTURE0);
  gl.bindTexture(gl.TEXTURE_2D, tex);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  gl.uniform1i(loc.uMap, 0);
  gl.uniform1f(loc.uLevels, data.isolines);

  // legend (colour bar with min and max labels)
  var legend = document.getElementById("legend");
  function fmt(x) {
    if (x === 0) return "0";
    var a = Math.abs(x);
    return (a >= 1e4 || a < 1e-3) ? x.toExponential(2) : String(Number(x.toPrecision(3)));
  }
  function drawLegend(field) {
    if (!field) { legend.style.display = "none"; return; }
    legend.style.display = "block";
    var bar = document.getElementById("legend-bar"), ctx = bar.getContext("2d");
    var texels = mapTexels(field.cmap), img = ctx.createImageData(1, 256);
    for (var i = 0; i < 256; i++)
      for (var ch = 0; ch < 4; ch++) img.data[4 * i + ch] = texels[4 * (255 - i) + ch];
    ctx.putImageData(img, 0, 0);
    document.getElementById("legend-max").textContent = fmt(field.hi);
    document.getElementById("legend-min").textContent = fmt(field.lo);
    document.getElementById("legend-name").textContent = field.label;
  }

  // camera: orbit (yaw, pitch) about the origin at distance dist
  // zoom 1 fits the unit ball in the narrower side of the canvas
  var yaw = 0, pitch = 0, zoom = 1, dist = 3.4, fov = 35 * Math.PI / 180;
  function fitDistance(aspect) { return 1.08 / Math.tan(fov / 2) / Math.min(1, aspect); }
  function mul(A, B) {
    var C = new Float32Array(16);
    for (var i = 0; i < 4; i++) for (var j = 0; j < 4; j++) {
      var s = 0;
      for (var k = 0; k < 4; k++) s += A[k * 4 + j] * B[i * 4 + k];
      C[i * 4 + j] = s;
    }
    return C;
  }
  function rotX(t) { var c = Math.cos(t), s = Math.sin(t);
    return new Float32Array([1, 0, 0, 0, 0, c, s, 0, 0, -s, c, 0, 0, 0, 0, 1]); }
  function rotY(t) { var c = Math.cos(t), s = Math.sin(t);
    return new Float32Array([c, 0, -s, 0, 0, 1, 0, 0, s, 0, c, 0, 0, 0, 0, 1]); }
  function perspective(aspect) {
    var f = 1 / Math.tan(fov / 2), near = Math.max(dist - 1.5, 0.01), far = dist + 1.5;
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0,
      0, 0, (far + near) / (near - far), -1, 0, 0, 2 * far * near / (near - far), 0]);
  }

  var pending = false;
  function draw() {
    pending = false;
    var dpr = window.devicePixelRatio || 1;
    var w = Math.max(1, Math.round(canvas.clientWidth * dpr));
    var h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    dist = zoom * fitDistance(w / h);
    gl.clearColor(1, 1, 1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    var view = mul(new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -dist, 1]),
                   mul(rotX(pitch), rotY(yaw)));
    gl.uniformMatrix4fv(loc.uModelView, false, view);
    gl.uniformMatrix4fv(loc.uProj, false, perspective(w / h));
    gl.uniform1i(loc.uIso, api.isolines ? 1 : 0);
    gl.drawElements(gl.TRIANGLES, 3 * m, gl.UNSIGNED_INT, 0);
    gl.finish();
    api.frames += 1;
  }
  function redraw() { if (!pending) { pending = true; requestAnimationFrame(draw); } }

  var select = document.getElementById("field");
  api.setField = function (name) {
    var field = null;
    data.fields.forEach(function (f) { if (f.name === name) field = f; });
    if (name !== null && !field) throw new Error("no field named " + name);
    gl.bindVertexArray(vao);
    if (valLoc >= 0) {
      var buf = zeroVals;
      if (field) {
        if (!valueBuffers[name])
          valueBuffers[name] = buffer(gl.ARRAY_BUFFER, decode(field.values, Float32Array));
        buf = valueBuffers[name];
      }
      gl.bindBuffer(gl.ARRAY_BUFFER, buf);
      gl.enableVertexAttribArray(valLoc);
      gl.vertexAttribPointer(valLoc, 1, gl.FLOAT, false, 0, 0);
    }
    gl.uniform1i(loc.uHasField, field ? 1 : 0);
    if (field) {
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, 256, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE,
                    mapTexels(field.cmap));
      gl.uniform1f(loc.uLo, field.lo); gl.uniform1f(loc.uHi, field.hi);
      select.value = name;
    }
    api.field = field ? name : null;
    drawLegend(field);
    draw();
    return api.field;
  };
  api.setIsolines = function (on) {
    api.isolines = !!on;
    document.getElementById("isolines").checked = api.isolines;
    draw();
    return api.isolines;
  };
  api.setView = function (y, p, z) {
    yaw = y; pitch = p; if (z) zoom = z; draw();
  };

  data.fields.forEach(function (f) {
    var opt = document.createElement("option");
    opt.value = f.name; opt.textContent = f.name; select.appendChild(opt);
  });
  if (!data.fields.length) select.disabled = true;
  select.addEventListener("change", function () { api.setField(select.value); });
  document.getElementById("isolines").addEventListener("change", function (e) {
    api.setIsolines(e.target.checked); });

  var dragging = false, lastX = 0, lastY = 0;
  canvas.addEventListener("pointerdown", function (e) {
    dragging = true; lastX = e.clientX; lastY = e.clientY;
    canvas.setPointerCapture(e.pointerId); canvas.style.cursor = "grabbing"; });
  canvas.addEventListener("pointerup", function () {
    dragging = false; canvas.style.cursor = "grab"; });
  canvas.addEventListener("pointermove", function (e) {
    if (!dragging) return;
    yaw += (e.clientX - lastX) * 0.01;
    pitch = Math.max(-1.55, Math.min(1.55, pitch + (e.clientY - lastY) * 0.01));
    lastX = e.clientX; lastY = e.clientY; redraw(); });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    zoom = Math.max(0.3, Math.min(6, zoom * Math.exp(e.deltaY * 0.001))); redraw();
  }, { passive: false });
  canvas.addEventListener("dblclick", function () { yaw = 0; pitch = 0; zoom = 1; redraw(); });
  window.addEventListener("resize", redraw);

  // pixels of the WebGL canvas as base64 RGBA rows, bottom row first (for tests)
  api.pixels = function () {
    var w = canvas.width, h = canvas.height, px = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    var s = "";
    for (var i = 0; i < px.length; i += 8192)
      s += String.fromCharCode.apply(null, px.subarray(i, i + 8192));
    return { width: w, height: h, rgba: btoa(s) };
  };

  // "page.html#field=NAME" opens on that field
  var first = data.default, hash = decodeURIComponent(location.hash.slice(1));
  if (hash.indexOf("field=") === 0 && api.fields.indexOf(hash.slice(6)) >= 0) first = hash.slice(6);
  api.setField(first);
  api.ready = true;
})();
"""
