"""Mesh objects of other libraries wherever ``(V, F)`` is accepted (issue 25, item 3).

trimesh and meshio are test extras and are used for real. pyvista is not (its VTK
wheel is large): ``PolyDataLike`` below mimics the attributes of ``pyvista.PolyData``
that ddgkit reads, as pyvista documents them -- ``points`` (n, 3), ``faces``, the
flat "padded" connectivity ``[3, i, j, k, 3, ...]``, and ``is_all_triangles``
(a property since pyvista 0.43, a method before).
"""

import inspect

import meshio
import numpy as np
import pytest
import trimesh

import ddgkit as ddg
from ddgkit.errors import MeshError, ParameterError


class PolyDataLike:
    def __init__(self, V, faces, method=False):
        self.points = np.asarray(V, dtype=np.float32)  # pyvista stores float32 points
        self.faces = np.asarray(faces)
        tri = bool(self.faces.size) and all(self._counts() == 3)
        self.is_all_triangles = (lambda: tri) if method else tri

    def _counts(self):
        out, i = [], 0
        while i < self.faces.size:
            out.append(int(self.faces[i]))
            i += out[-1] + 1
        return np.array(out)


def padded(F):
    F = np.asarray(F)
    return np.hstack([np.full((len(F), 1), F.shape[1]), F]).ravel()


@pytest.fixture(scope="module")
def sphere():
    V, F = ddg.icosphere(radius=1.5, subdivisions=2)
    return V, F


def objects(V, F):
    """The same mesh as each kind of object ddgkit accepts."""
    return {
        "ddgkit.Mesh": ddg.Mesh(V, F),
        "trimesh": trimesh.Trimesh(V, F, process=False),
        "meshio": meshio.Mesh(V, [("vertex", [[0]]), ("triangle", F[:100]),
                                  ("line", [[0, 1]]), ("triangle", F[100:])]),
        "pyvista-like": PolyDataLike(V.astype(np.float32).astype(np.float64), padded(F)),
        "pyvista-like (method)": PolyDataLike(V.astype(np.float32).astype(np.float64),
                                              padded(F), method=True),
    }


KINDS = ["ddgkit.Mesh", "trimesh", "meshio", "pyvista-like", "pyvista-like (method)"]


@pytest.mark.parametrize("kind", KINDS)
def test_curvature_of_an_object_equals_that_of_its_arrays(sphere, kind):
    V, F = sphere
    if kind.startswith("pyvista"):
        V = V.astype(np.float32).astype(np.float64)  # what the PolyData holds
    obj = objects(V, F)[kind]
    np.testing.assert_array_equal(ddg.mean_curvature(obj), ddg.mean_curvature(V, F))
    H = ddg.mean_curvature(obj)
    assert np.allclose(H, 1 / 1.5, rtol=0.02)  # and it is the right number
    gb = ddg.gauss_bonnet(obj)
    assert gb.defect_error < 1e-12
    assert ddg.Mesh(obj).euler_characteristic == 2
    assert ddg.mesh_summary(obj)["genus"] == 0


@pytest.mark.parametrize("kind", KINDS)
def test_arguments_after_F_move_up_and_keywords_pass(sphere, kind):
    V, F = sphere
    if kind.startswith("pyvista"):
        V = V.astype(np.float32).astype(np.float64)
    obj = objects(V, F)[kind]
    d = ddg.heat_method_distance(obj, [0])
    np.testing.assert_allclose(d, ddg.heat_method_distance(V, F, [0]), rtol=0, atol=0)
    assert d.max() == pytest.approx(np.pi * 1.5, rel=0.05)  # antipode: half a great circle
    u0 = ddg.delta_function(obj, [3])
    np.testing.assert_array_equal(ddg.heat_diffusion(obj, u0, t=0.1, steps=2),
                                  ddg.heat_diffusion(V, F, u0, t=0.1, steps=2))
    np.testing.assert_array_equal(ddg.vertex_areas(obj, kind="barycentric"),
                                  ddg.vertex_areas(V, F, kind="barycentric"))
    np.testing.assert_array_equal(ddg.face_areas(V=obj), ddg.face_areas(V, F))
    assert ddg.cotan_laplacian(obj, None).shape == (len(V), len(V))  # the solvers' spelling


@pytest.mark.parametrize("kind", KINDS)
def test_solver_classes_take_objects(sphere, kind):
    V, F = sphere
    if kind.startswith("pyvista"):
        V = V.astype(np.float32).astype(np.float64)
    obj = objects(V, F)[kind]
    ref = ddg.HeatMethodDistanceSolver(V, F).distance([5])
    np.testing.assert_allclose(ddg.HeatMethodDistanceSolver(obj).distance([5]), ref,
                               rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ddg.LaplacianEigensolver(obj).eigenpairs(4).values,
                               ddg.laplacian_eigenpairs(V, F, 4).values, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(ddg.FairingSolver(obj, weight=1.0).solve(V),
                               ddg.fairing(V, F, weight=1.0), rtol=1e-10, atol=1e-12)
    np.testing.assert_array_equal(ddg.FastMarchingDistanceSolver(obj).distance([0]),
                                  ddg.fast_marching_distance(V, F, [0]))


def _vf_callables():
    out = []
    for name in ddg.__all__:
        obj = getattr(ddg, name)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        names = list(inspect.signature(obj).parameters)
        if "V" in names and names.index("V") + 1 < len(names) and \
                names[names.index("V") + 1] == "F":
            out.append(name)
    return out


def _digest(x):
    """A comparable summary of a result (arrays by value, files by content)."""
    import dataclasses
    import hashlib
    from pathlib import Path

    import scipy.sparse as sp

    if isinstance(x, np.ndarray):
        return ("array", x.shape, hashlib.sha1(np.ascontiguousarray(x).tobytes()).hexdigest())
    if sp.issparse(x):
        return ("sparse",) + _digest(x.toarray())
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return tuple(_digest(getattr(x, f.name)) for f in dataclasses.fields(x))
    if isinstance(x, tuple | list):
        return tuple(_digest(v) for v in x)
    if isinstance(x, dict):
        return tuple((k, _digest(v)) for k, v in x.items())
    if isinstance(x, Path):
        return ("file", hashlib.sha1(x.read_bytes()).hexdigest())
    if isinstance(x, bool | int | float | str | np.generic) or x is None:
        return x
    return type(x).__name__  # a solver object: built, compared by type


def _outcome(fn, *args, **kwargs):
    try:
        return _digest(fn(*args, **kwargs))
    except Exception as exc:  # noqa: BLE001 - compared, not swallowed
        return (type(exc).__name__, str(exc))


def test_every_public_function_of_V_and_F_takes_a_mesh_object(sphere, tmp_path):
    V, F = sphere
    tm = trimesh.Trimesh(V, F, process=False)
    names = _vf_callables()
    assert len(names) > 70
    values = {"k": 3, "sources": [0], "vertices": [0], "u0": V[:, 0], "U": V[:, 0],
              "u": V[:, 0], "times": [0.1], "levels": [0.0], "distance": V[:, 0] + 2.0,
              "target": 5, "fields": {"x": V[:, 0]}, "response": lambda lam: 0 * lam + 1,
              "dt": 1e-3, "weight": 1.0, "t": 0.1,
              # tangent vectors (issue 26)
              "X": np.zeros_like(V), "z": np.zeros(len(V), dtype=complex), "vectors": [1j],
              "values": [1.0], "source": 0, "start": 0, "direction": 0.1j, "points": V[:5]}
    differ = []
    for name in names:
        fn = getattr(ddg, name)
        params = list(inspect.signature(fn).parameters.values())
        iv = [p.name for p in params].index("V")
        suffix = ".html" if "viewer" in name else ".png" if "render" in name else ".obj"
        # required arguments after F: the same values both ways
        extra = {p.name: values[p.name] for p in params[iv + 2:]
                 if p.default is p.empty and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
        a = _outcome(fn, *[str(tmp_path / f"a_{name}{suffix}")] * iv, tm, **extra)
        b = _outcome(fn, *[str(tmp_path / f"b_{name}{suffix}")] * iv, V, F, **extra)
        if a != b or (isinstance(a, tuple) and a and a[0] == "TypeError"):
            differ.append(f"{name}: {a!r:.200} != {b!r:.200}")
    assert not differ, "\n".join(differ)


def test_converters_round_trip(sphere):
    V, F = sphere
    m = ddg.Mesh(V, F)
    tm = m.to_trimesh()
    assert isinstance(tm, trimesh.Trimesh)
    np.testing.assert_array_equal(tm.vertices, V)
    np.testing.assert_array_equal(tm.faces, F)
    assert tm.is_watertight and tm.volume == pytest.approx(m.enclosed_volume, rel=1e-12)
    back = ddg.Mesh.from_trimesh(tm)
    np.testing.assert_array_equal(back.F, F)
    mm = m.to_meshio()
    assert isinstance(mm, meshio.Mesh) and mm.cells[0].type == "triangle"
    again = ddg.Mesh.from_meshio(mm)
    np.testing.assert_array_equal(again.V, V)
    np.testing.assert_array_equal(again.F, F)
    tm.vertices[0] = 99.0  # the view keeps copies
    assert back.V[0, 0] != 99.0
    with pytest.raises(ParameterError, match="expected a trimesh.Trimesh"):
        ddg.Mesh.from_trimesh(mm)
    with pytest.raises(ParameterError, match="expected a meshio.Mesh"):
        ddg.Mesh.from_meshio(tm)


def test_meshio_file_round_trip(sphere, tmp_path):
    V, F = sphere
    path = tmp_path / "s.vtu"
    ddg.Mesh(V, F).to_meshio().write(path)
    m = ddg.Mesh(meshio.read(path))
    np.testing.assert_allclose(m.V, V)
    assert m.n_faces == len(F) and m.genus == 0


def test_objects_that_are_not_triangle_meshes_are_refused_by_name(sphere):
    V, F = sphere
    quads = np.array([[0, 1, 2, 3]])
    Vq = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    with pytest.raises(MeshError, match="PolyData has faces that are not triangles.*triangulate"):
        ddg.face_areas(PolyDataLike(Vq, padded(quads)))
    with pytest.raises(MeshError, match=r"meshio.Mesh has no triangle cells \(quad\)"):
        ddg.face_areas(meshio.Mesh(Vq, [("quad", quads)]))
    tm = trimesh.Trimesh(V, F, process=False)
    with pytest.raises(ParameterError, match="mesh object alone, or `V` and `F`"):
        ddg.mean_curvature(tm, F)  # faces given twice
    with pytest.raises(ParameterError, match="mesh object alone"):
        ddg.mean_curvature(tm, F=F)
    with pytest.raises(ParameterError, match="mesh object alone"):
        ddg.HeatMethodDistanceSolver(tm, F)
    with pytest.raises(MeshError):  # anything else is validated as before
        ddg.mean_curvature("not a mesh", F)
    # a trimesh with a bad face index is caught by the usual validation
    bad = trimesh.Trimesh(V.copy(), F.copy(), process=False, validate=False)
    bad.faces[0, 0] = len(V) + 7
    with pytest.raises(MeshError, match=f"face 0 refers to vertex {len(V) + 7}"):
        ddg.mean_curvature(bad)


def test_arrays_from_the_objects_still_work(sphere):
    V, F = sphere
    tm = trimesh.Trimesh(V, F, process=False)
    np.testing.assert_array_equal(ddg.mean_curvature(tm.vertices, tm.faces),
                                  ddg.mean_curvature(V, F))
