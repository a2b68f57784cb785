"""The thin Mesh view (STYLE.md 4.2 c): cached calls of the public functions, immutable."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

import ddgkit as ddg
from ddgkit._mesh import _TOPOLOGICAL
from ddgkit.errors import MeshError, NonManifoldError, ParameterError

GEOMETRIC = [
    "edge_lengths", "face_edge_lengths", "face_areas", "total_area", "vertex_areas",
    "face_normals", "vertex_normals", "vertex_vector_areas", "corner_angles",
    "corner_cotangents", "dihedral_angles", "cotan_laplacian", "mass_matrix",
    "gradient_operator", "divergence_operator", "hodge0", "hodge1", "hodge2", "angle_defect",
    "gaussian_curvature", "gauss_bonnet", "mean_curvature", "principal_curvatures",
    "enclosed_volume",
]


def _same(a, b):
    if sp.issparse(a):
        assert sp.issparse(b) and a.shape == b.shape
        assert abs(a - b).max() == 0 if a.nnz else b.nnz == 0
    elif isinstance(a, tuple) and not isinstance(b, tuple):  # a cached list
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            _same(x, y)
    elif hasattr(a, "_fields"):  # NamedTuple
        for x, y in zip(a, b, strict=True):
            _same(x, y)
    elif hasattr(a, "__dataclass_fields__"):
        for f in a.__dataclass_fields__:
            _same(getattr(a, f), getattr(b, f))
    else:
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


@pytest.fixture(scope="module")
def torus():
    return ddg.torus(2.0, 0.7, 24, 12)


def test_every_attribute_is_its_function(torus):
    V, F = torus
    m = ddg.Mesh(V, F)
    for name in sorted(_TOPOLOGICAL):
        _same(getattr(m, name), getattr(ddg, name)(F, n_vertices=len(V)))
    for name in GEOMETRIC:
        _same(getattr(m, name), getattr(ddg, name)(V, F))
    # and the closed forms come through: a torus has genus 1 and total curvature 0
    assert m.genus == 1 and m.euler_characteristic == 0
    assert abs(m.angle_defect.sum()) < 1e-10
    assert m.d1 @ m.d0 is not None and abs(m.d1 @ m.d0).max() == 0


def test_results_are_cached_and_read_only(torus):
    m = ddg.Mesh(*torus)
    assert m.cotan_laplacian is m.cotan_laplacian
    assert m.face_areas is m.face_areas
    with pytest.raises(ValueError):
        m.face_areas[0] = 1.0
    with pytest.raises(ValueError):
        m.cotan_laplacian.data[0] = 1.0
    with pytest.raises(ValueError):
        m.halfedges.twin[0] = 0
    with pytest.raises(ValueError):
        m.V[0, 0] = 1.0
    with pytest.raises(ValueError):
        m.F[0, 0] = 1
    assert isinstance(m.boundary_loops, tuple)


def test_the_view_is_immutable_and_owns_its_arrays(torus):
    V, F = (np.array(a) for a in torus)
    m = ddg.Mesh(V, F)
    area = m.total_area
    V *= 2.0  # the caller's arrays change; the mesh does not
    F[0] = F[1]
    assert m.total_area == area and m.V[0, 0] != V[0, 0]
    with pytest.raises(AttributeError):
        m.V = V  # type: ignore[misc]
    with pytest.raises(AttributeError):
        m.face_areas = None
    with pytest.raises(AttributeError):
        del m.V
    assert repr(m) == f"Mesh(n_vertices={len(V)}, n_faces={len(F)})"
    assert m.n_vertices == len(V) and m.n_faces == len(F)


def test_with_vertices_keeps_topology_and_recomputes_geometry(torus):
    V, F = torus
    m = ddg.Mesh(V, F)
    E, d0, K, A = m.edges, m.d0, m.gaussian_curvature, m.total_area
    rng = np.random.default_rng(0)
    V2 = V + 0.05 * rng.standard_normal(V.shape)
    m2 = m.with_vertices(V2)
    assert m2.edges is E and m2.d0 is d0  # shared, not recomputed
    assert "gaussian_curvature" not in m2.__dict__  # geometric caches dropped
    np.testing.assert_array_equal(m2.gaussian_curvature, ddg.gaussian_curvature(V2, F))
    assert not np.array_equal(m2.gaussian_curvature, K) and m2.total_area != A
    # a rigid motion leaves the intrinsic quantities unchanged (to rounding)
    c, s = np.cos(0.3), np.sin(0.3)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    m3 = m.with_vertices(V @ R.T + 1.0)
    np.testing.assert_allclose(m3.angle_defect, m.angle_defect, rtol=0, atol=1e-12)
    assert m3.total_area == pytest.approx(A, rel=1e-13)


def test_bad_input_is_refused_with_the_culprit(torus):
    V, F = torus
    with pytest.raises(MeshError, match="row 3"):
        Vb = np.array(V)
        Vb[3, 1] = np.nan
        ddg.Mesh(Vb, F)
    with pytest.raises(MeshError, match="face 2"):
        Fb = np.array(F)
        Fb[2, 0] = len(V)
        ddg.Mesh(V, Fb)
    m = ddg.Mesh(V, F)
    with pytest.raises(ParameterError, match="one row per vertex") as info:
        m.with_vertices(V[:-1])
    assert info.value.parameter == "V"
    with pytest.raises(MeshError, match="row 0"):
        m.with_vertices(np.full_like(V, np.inf))


def test_an_attribute_that_raises_raises_every_time():
    # three faces on edge (0, 1): non-manifold, so genus is undefined and says why, twice
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1.0]])
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    m = ddg.Mesh(V, F)
    for _ in range(2):
        with pytest.raises(NonManifoldError, match="edge 0"):
            getattr(m, "genus")  # noqa: B009
    assert m.is_manifold is False and "genus" not in m.__dict__


def test_lab_functions_take_the_view_and_validate_once(torus, monkeypatch):
    import ddgkit._validate as val
    from ddgkit.summary import mesh_summary

    V, F = torus
    m = ddg.Mesh(V, F)
    s = mesh_summary(m)
    assert s == mesh_summary(V, F)
    assert m.__dict__["gauss_bonnet"] is m.gauss_bonnet  # the summary filled the view's cache
    with pytest.raises(ParameterError, match="F"):
        mesh_summary(m, F)
    with pytest.raises(ParameterError, match="F"):
        mesh_summary(V)
    # a function given the view's arrays runs no checks: as_vertices' full path is not reached
    full = []
    monkeypatch.setattr(val, "to_array", lambda *a: full.append(a) or np.asarray(a[0]))
    ddg.face_areas(m.V, m.F)
    ddg.edge_topology(m.F, n_vertices=m.n_vertices)
    assert full == []
    ddg.face_areas(np.array(m.V), m.F)  # a copy is checked as usual
    assert len(full) == 1


# -- solver objects take a Mesh (issue 22, step 3) -----------------------------------------


@pytest.mark.parametrize(
    "make, query",
    [
        (lambda M, F=None: ddg.HeatSolver(M, F, dt=1e-3), lambda s, V: s.step(V[:, 0], steps=2)),
        (lambda M, F=None: ddg.ImplicitSmoothingSolver(M, F, dt=1e-3), lambda s, V: s.step(V)),
        (lambda M, F=None: ddg.LaplacianEigensolver(M, F), lambda s, V: s.eigenpairs(6).values),
        (lambda M, F=None: ddg.HeatMethodDistanceSolver(M, F), lambda s, V: s.distance([0, 7])),
        (
            lambda M, F=None: ddg.HeatMethodDistanceSolver(M, F, robust=False),
            lambda s, V: s.distance([3]),
        ),
    ],
)
def test_solver_objects_take_a_mesh_and_give_the_same_bits(make, query):
    V, F = ddg.load_spot()
    m = ddg.Mesh(V, F)
    np.testing.assert_array_equal(query(make(m), V), query(make(V, F), V))


def test_a_solver_on_a_mesh_reuses_its_cached_operators(monkeypatch):
    import ddgkit.backward_euler as be

    m = ddg.Mesh(*ddg.icosphere(radius=1.0, subdivisions=2))
    W = m.cotan_laplacian

    def no_assembly(*args, **kwargs):
        raise AssertionError("the operators were assembled again")

    monkeypatch.setattr(be, "laplacian_operators", no_assembly)
    for cls in (ddg.HeatSolver, ddg.ImplicitSmoothingSolver):
        s = cls(m, dt=1e-2)
        np.testing.assert_array_equal(s.W.toarray(), W.toarray())
        np.testing.assert_array_equal(s.A.diagonal(), m.mass_matrix.diagonal())


def test_a_mesh_with_faces_or_arrays_without_them_are_refused():
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    m = ddg.Mesh(V, F)
    for cls in (ddg.HeatSolver, ddg.ImplicitSmoothingSolver):
        with pytest.raises(ParameterError, match="Mesh alone") as info:
            cls(m, F, dt=1e-2)
        assert info.value.parameter == "F"
        with pytest.raises(ParameterError, match="`F` is missing"):
            cls(V, dt=1e-2)
    for cls in (ddg.LaplacianEigensolver, ddg.HeatMethodDistanceSolver):
        with pytest.raises(ParameterError, match="Mesh alone"):
            cls(m, F)
        with pytest.raises(ParameterError, match="`F` is missing"):
            cls(V)
