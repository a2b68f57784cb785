"""Reliability of the whole public API on bad and degenerate arrays (issue 8).

Every callable in ``ddgkit.__all__`` that takes ``(V, F)``, ``(F, n_vertices)``,
``(lengths, F, n_vertices)`` or a polyline ``P`` is found by
``inspect.signature`` and called with a battery of bad inputs (see
``_fuzz_helpers``). Each must raise a :class:`ddgkit.errors.DDGError` (a
``ValueError``) whose message names the culprit: the face or vertex number, or
the parameter. It must never raise anything else, print, hang, or return None,
NaN or inf. Good but degenerate inputs must give finite results with one row
per vertex.
"""

from __future__ import annotations

import inspect
import re

import _fuzz_helpers as H
import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import DDGError, DegenerateError, MeshError, NonManifoldError, ParameterError

FNS = H.public_callables()
KINDS = {name: H.kind_of(name, fn) for name, fn in FNS.items()}


def _names(*kinds: str) -> list[str]:
    return sorted(n for n, k in KINDS.items() if k in kinds and n not in H.SKIP)


V0, F0 = H.base_mesh()
N0 = len(V0)
L0 = ddg.face_edge_lengths(V0, F0)
P0 = ddg.helix(20)
P0_PLANE = ddg.circle(20)


def _bad_cases(name: str) -> list[H.Bad]:
    kind = KINDS[name]
    if kind in ("VF", "pathVF"):
        return H.bad_vf(V0, F0)
    if kind == "F":
        return H.bad_f(F0, N0)
    if kind == "LF":
        return H.bad_lengths(L0, F0, N0)
    plane = name in H.PLANE_CURVES
    return H.bad_polylines(P0_PLANE if plane else P0)


def _thunk(name: str, b: H.Bad, tmp_path):
    fn, kind = FNS[name], KINDS[name]
    if kind == "F":
        return lambda: H.call(name, fn, kind, b.F, n=N0)
    if kind == "LF":
        return lambda: H.call(name, fn, kind, b.V, b.F, n=N0)
    if kind == "P":
        return lambda: H.call(name, fn, kind, b.V)
    return lambda: H.call(name, fn, kind, b.V, b.F, tmp_path=tmp_path)


def test_the_walk_finds_the_api():
    # a guard against the classifier silently finding nothing
    counts = {k: len(_names(k)) for k in ("VF", "F", "LF", "P", "pathVF")}
    assert counts["VF"] >= 50 and counts["F"] >= 15 and counts["LF"] >= 15
    assert counts["P"] >= 20 and counts["pathVF"] >= 4


# -- 1. bad inputs raise a DDGError naming the culprit ----------------------------------


@pytest.mark.parametrize("name", _names("VF", "F", "LF", "P", "pathVF"))
def test_bad_inputs_raise_a_named_ddg_error(name, tmp_path, capfd):
    problems = []
    for b in _bad_cases(name):
        o = H.guarded(_thunk(name, b, tmp_path), seconds=20)
        if o.status != "ddg":
            problems.append(f"[{b.label}] {H.describe(o)}")
        elif not re.search(b.names, str(o.exc)):
            problems.append(f"[{b.label}] message does not name {b.names!r}: {o.exc}")
        elif not isinstance(o.exc, ValueError):
            problems.append(f"[{b.label}] {type(o.exc).__name__} is not a ValueError")
        if o.printed:
            problems.append(f"[{b.label}] printed {o.printed[:100]!r}")
    out, err = capfd.readouterr()
    assert not problems, "\n".join(problems)
    assert out == "" and err == ""


def test_errors_carry_the_element_as_attributes():
    F = F0.copy()
    F[3, 2] = N0
    with pytest.raises(MeshError) as info:
        ddg.cotan_laplacian(V0, F)
    assert (info.value.face, info.value.vertex) == (3, N0)
    V = V0.copy()
    V[F0[3, 1]] = np.nan
    with pytest.raises(MeshError) as info:
        ddg.vertex_normals(V, F0)
    assert info.value.vertex == F0[3, 1]
    with pytest.raises(ParameterError) as info:
        ddg.vertex_areas(V0, F0, kind="nope")
    assert info.value.parameter == "kind" and "'voronoi'" in str(info.value)


#: string parameters that are free text, not options
FREE_TEXT = {"label", "title", "default_field"}
KNOWN_OPTION_FAILURES: set[tuple[str, str]] = set()


@pytest.mark.parametrize("name", _names("VF", "LF"))
def test_unknown_option_values_name_the_parameter(name):
    params = inspect.signature(FNS[name]).parameters
    options = [p for p, v in params.items()
               if v.kind is v.KEYWORD_ONLY and isinstance(v.default, str) and p not in FREE_TEXT]
    for opt in options:
        if (name, opt) in KNOWN_OPTION_FAILURES:
            continue
        args, kw = H.EXTRAS.get(name, lambda n: ((), {}))(N0)
        kw[opt] = "no-such-option"
        a, b = (V0, F0) if KINDS[name] == "VF" else (L0, F0)
        extra = {"n_vertices": N0} if KINDS[name] == "LF" else {}
        o = H.guarded(lambda: FNS[name](a, b, *args, **kw, **extra), seconds=20)  # noqa: B023
        assert o.status == "ddg", f"{opt}: {H.describe(o)}"
        assert isinstance(o.exc, ParameterError) and opt in str(o.exc), f"{opt}: {o.exc}"


# -- 2. degenerate but valid input: finite, one row per vertex --------------------------


def degenerate_variants():
    """(label, V, F) of the degenerate faces of issue 8 (on face 3 of the icosphere)."""
    a, b, c = F0[3]
    out = []
    W = V0.copy()
    W[a] = W[b]
    out.append(("coincident", W, F0))
    W = V0.copy()
    W[a] = W[b] + 1e-13 * (W[c] - W[b])
    out.append(("needle", W, F0))
    W = V0.copy()
    W[a] = 0.5 * (W[b] + W[c])
    out.append(("cap", W, F0))
    W = V0.copy()
    W[a] = W[b] = W[c]
    out.append(("collapse", W, F0))
    out.append(("repeated vertex", V0, np.vstack([F0, [[a, a, b]]])))
    Vg, Fg = ddg.grid(4, 4)
    Vg = Vg.copy()
    Vg[5] = 0.5 * (Vg[4] + Vg[6])
    out.append(("flat collinear", Vg, Fg))
    return out


DEGENERATE = degenerate_variants()

#: (function, variant) pairs that fail today, reported to the owners (see report);
#: kept out so the suite stays green, and re-run by hand
KNOWN_DEGENERATE_FAILURES: set[tuple[str, str]] = set()


def _degenerate_call(name, V, F, tmp_path):
    fn, kind = FNS[name], KINDS[name]
    n = len(V)
    if name == "explicit_smoothing":  # a stable step for this geometry
        dt = 0.5 * ddg.explicit_time_step_limit(V, F)
        return lambda: fn(V, F, dt=dt)
    if kind == "LF":
        return lambda: H.call(name, fn, kind, ddg.face_edge_lengths(V, F), F, n=n)
    if kind == "F":
        return lambda: H.call(name, fn, kind, F, n=n)
    return lambda: H.call(name, fn, kind, V, F, tmp_path=tmp_path)


#: checks whose job is to report degeneracy or non-manifoldness
CHECKS = {"check_immersion", "check_triangle_inequality", "check_manifold"}


@pytest.mark.parametrize("name", _names("VF", "LF"))
def test_degenerate_faces_give_finite_results(name, tmp_path, capfd):
    problems = []
    for label, V, F in DEGENERATE:
        if (name, label) in KNOWN_DEGENERATE_FAILURES:
            continue
        o = H.guarded(_degenerate_call(name, V, F, tmp_path), seconds=30)
        if o.status == "ddg":
            ok = (name in CHECKS and isinstance(o.exc, DegenerateError)) or (
                isinstance(o.exc, NonManifoldError) and label == "repeated vertex")
            if not ok:
                problems.append(f"[{label}] raised {type(o.exc).__name__}: {o.exc}")
            continue
        if o.status != "ok":
            problems.append(f"[{label}] {H.describe(o)}")
            continue
        if o.value is None and not name.startswith(("check_", "write_")):
            problems.append(f"[{label}] returned None")
        if not H.all_finite(o.value, allow_inf=name in H.MAY_BE_INF):
            problems.append(f"[{label}] non-finite output")
        if name in H.PER_VERTEX and H.first_rows(o.value) != len(V):
            problems.append(f"[{label}] {H.first_rows(o.value)} rows for {len(V)} vertices")
        if o.printed:
            problems.append(f"[{label}] printed {o.printed[:100]!r}")
    out, err = capfd.readouterr()
    assert not problems, "\n".join(problems)
    assert out == "" and err == ""


DEGENERATE_OPT = sorted(n for n in _names("VF", "LF")
                        if "degenerate" in inspect.signature(FNS[n]).parameters)


@pytest.mark.parametrize("name", DEGENERATE_OPT)
@pytest.mark.parametrize("label", ["coincident", "needle", "cap", "collapse", "repeated vertex"])
def test_degenerate_raise_names_a_degenerate_face(name, label):
    (_, V, F), = [d for d in DEGENERATE if d[0] == label]
    a, b, _c = F0[3]
    args, kw = H.EXTRAS.get(name, lambda n: ((), {}))(len(V))
    kw["degenerate"] = "raise"
    if KINDS[name] == "VF":
        o = H.guarded(lambda: FNS[name](V, F, *args, **kw), seconds=30)
    else:
        L = ddg.face_edge_lengths(V, F)
        o = H.guarded(lambda: FNS[name](L, F, *args, n_vertices=len(V), **kw), seconds=30)
    assert o.status == "ddg" and isinstance(o.exc, DegenerateError), H.describe(o)
    f = o.exc.face
    assert f is not None and re.search(rf"face {f}\b", str(o.exc)), str(o.exc)
    # the named face really is degenerate: it holds two of the moved corners
    # (or repeats a vertex)
    corners = set(F[f].tolist())
    assert len(corners & {a, b, _c}) >= 2 or len(corners) < 3, F[f]


@pytest.mark.parametrize("name", DEGENERATE_OPT)
def test_degenerate_drop_gives_finite_results(name):
    for label in ("coincident", "collapse", "flat collinear"):
        (_, V, F), = [d for d in DEGENERATE if d[0] == label]
        args, kw = H.EXTRAS.get(name, lambda n: ((), {}))(len(V))
        kw["degenerate"] = "drop"
        if KINDS[name] == "VF":
            o = H.guarded(lambda: FNS[name](V, F, *args, **kw), seconds=30)  # noqa: B023
        else:
            L = ddg.face_edge_lengths(V, F)
            o = H.guarded(lambda: FNS[name](L, F, *args, n_vertices=len(V), **kw), seconds=30)  # noqa: B023
        assert o.status == "ok", f"[{label}] {H.describe(o)}"
        assert H.all_finite(o.value), label


# -- 3. unreferenced vertices keep their rows and get documented values ----------------


V_EXTRA = np.vstack([V0, [[5.0, 5.0, 5.0], [-3.0, 0.0, 1.0]]])
EXTRA_ROWS = [N0, N0 + 1]


@pytest.mark.parametrize("name", [n for n in _names("VF", "F", "LF")
                                  if (n, "unreferenced") not in KNOWN_DEGENERATE_FAILURES])
def test_unreferenced_vertices_keep_their_rows(name, tmp_path):
    o = H.guarded(_degenerate_call(name, V_EXTRA, F0, tmp_path), seconds=30)
    assert o.status == "ok", H.describe(o)
    assert H.all_finite(o.value, allow_inf=name in H.MAY_BE_INF)
    if name in H.PER_VERTEX:
        assert H.first_rows(o.value) == len(V_EXTRA)


@pytest.mark.parametrize("fn, expected", [
    (lambda V, F: ddg.vertex_areas(V, F), 0.0),
    (lambda V, F: ddg.vertex_areas(V, F, kind="barycentric"), 0.0),
    (lambda V, F: ddg.angle_defect(V, F), 0.0),
    (lambda V, F: ddg.gaussian_curvature(V, F), 0.0),
    (lambda V, F: ddg.mean_curvature(V, F), 0.0),
    (lambda V, F: ddg.mean_curvature(V, F, method="dihedral"), 0.0),
    (lambda V, F: ddg.integrated_mean_curvature(V, F), 0.0),
    (lambda V, F: ddg.principal_curvatures(V, F).k1, 0.0),
    (lambda V, F: ddg.mass_matrix(V, F).diagonal(), 0.0),
    (lambda V, F: ddg.cotan_laplacian(V, F).toarray()[EXTRA_ROWS].ravel(), 0.0),
    (lambda V, F: ddg.boundary_geodesic_curvature(V, F), 0.0),
], ids=["vertex_areas", "barycentric", "angle_defect", "gaussian", "mean", "mean_dihedral",
        "integrated_mean", "k1", "mass", "W rows", "geodesic_curvature"])
def test_unreferenced_vertices_get_documented_values(fn, expected):
    out = np.asarray(fn(V_EXTRA, F0))
    extra = out if out.shape[0] != len(V_EXTRA) else out[EXTRA_ROWS]
    np.testing.assert_array_equal(extra, expected)


def test_unreferenced_vertex_may_be_nan_for_geometry():
    # only used vertices must be finite (as_mesh); the NaN row is never read
    V = np.vstack([V0, [[np.nan, np.nan, np.nan]]])
    for fn in (ddg.vertex_areas, ddg.gaussian_curvature, ddg.mean_curvature,
               ddg.vertex_normals, ddg.cotan_laplacian, ddg.angle_defect):
        out = fn(V, F0)
        assert H.all_finite(out) and H.first_rows(out) == len(V)


def test_nothing_is_renumbered():
    # an unreferenced vertex in the middle keeps every index where it was
    V = np.vstack([V0[:5], [[9.0, 9.0, 9.0]], V0[5:]])
    F = np.where(F0 >= 5, F0 + 1, F0)
    A = ddg.vertex_areas(V, F)
    np.testing.assert_allclose(np.delete(A, 5), ddg.vertex_areas(V0, F0), rtol=1e-14)
    assert A[5] == 0.0


# -- 4. non-manifold input: works where the maths allows, else names the element -------


def nonmanifold_meshes():
    """An edge in three faces (a 'fin') and a bowtie vertex (two fans at one point)."""
    Vg, Fg = ddg.grid(3, 3)
    n = len(Vg)
    fin_V = np.vstack([Vg, [[0.5, 0.5, 1.0]]])
    t = ddg.edge_topology(Fg, n_vertices=n)
    e = t.E[np.flatnonzero(t.edge_face_count == 2)[0]]  # an interior edge
    fin_F = np.vstack([Fg, [[e[0], e[1], n]]])
    Vb = np.vstack([Vg, Vg[1:] + [2.0, 2.0, 0.5]])
    shift = np.arange(n)
    shift[1:] = np.arange(n, 2 * n - 1)
    bow_F = np.vstack([Fg, shift[Fg]])  # vertex 0 is shared by two disks
    # the second disk is the first turned by 180 degrees about vertex 0 (the corner)
    Vb[n:] = Vg[0] - (Vg[1:] - Vg[0]) + [0.0, 0.0, 0.3]
    return [("fin", fin_V, fin_F), ("bowtie", Vb, bow_F)]


NONMANIFOLD = nonmanifold_meshes()

KNOWN_NONMANIFOLD_FAILURES: set[tuple[str, str]] = set()


@pytest.mark.parametrize("name", _names("VF", "F", "LF"))
def test_nonmanifold_works_or_names_the_element(name, tmp_path, capfd):
    problems = []
    for label, V, F in NONMANIFOLD:
        if (name, label) in KNOWN_NONMANIFOLD_FAILURES:
            continue
        o = H.guarded(_degenerate_call(name, V, F, tmp_path), seconds=30)
        if o.status == "ddg":
            e = o.exc
            if name in CHECKS:
                continue
            if not isinstance(e, NonManifoldError):
                problems.append(f"[{label}] {type(e).__name__} (not NonManifoldError): {e}")
            elif e.edge is None and e.vertex is None:
                problems.append(f"[{label}] NonManifoldError without .edge/.vertex: {e}")
            elif not re.search(rf"(edge {e.edge}|vertex {e.vertex})\b", str(e)):
                problems.append(f"[{label}] message does not name the element: {e}")
            continue
        if o.status != "ok":
            problems.append(f"[{label}] {H.describe(o)}")
            continue
        if not H.all_finite(o.value, allow_inf=name in H.MAY_BE_INF):
            problems.append(f"[{label}] non-finite output")
        if name in H.PER_VERTEX and H.first_rows(o.value) != len(V):
            problems.append(f"[{label}] {H.first_rows(o.value)} rows for {len(V)} vertices")
    out, err = capfd.readouterr()
    assert not problems, "\n".join(problems)
    assert out == "" and err == ""


def test_check_manifold_names_the_edge_and_the_vertex():
    (_, V, F), (_, Vb, Fb) = NONMANIFOLD
    with pytest.raises(NonManifoldError) as info:
        ddg.check_manifold(F, n_vertices=len(V))
    assert info.value.edge is not None and f"edge {info.value.edge}" in str(info.value)
    with pytest.raises(NonManifoldError) as info:
        ddg.check_manifold(Fb, n_vertices=len(Vb))
    assert info.value.vertex == 0 and "vertex 0" in str(info.value)


# -- 5. the other public callables: hand-written bad calls ------------------------------


OTHER_BAD = [
    ("indicator_function", lambda: ddg.indicator_function(5, [7]), r"\b7\b"),
    ("indicator_function", lambda: ddg.indicator_function(-1, [0]), r"n_vertices"),
    ("indicator_function", lambda: ddg.indicator_function(5, [-1]), r"-1"),
    ("random_function", lambda: ddg.random_function(-3), r"n_vertices"),
    ("triangulate_polygons", lambda: ddg.triangulate_polygons([[0, 1, 2, 9]], n_vertices=4),
     r"\b9\b"),
    ("triangulate_polygons", lambda: ddg.triangulate_polygons([[0, 1]], n_vertices=4),
     r"polygon 0|face 0"),
    ("triangulate_polygons", lambda: ddg.triangulate_polygons([[0, 1, -2]], n_vertices=4),
     r"-2"),
    ("apply_colormap", lambda: ddg.apply_colormap([0.0, 1.0], cmap="nope"), r"cmap"),
    ("colormap_table", lambda: ddg.colormap_table("viridis", n=0), r"\bn\b"),
    ("icosphere", lambda: ddg.icosphere(radius=-1.0), r"radius"),
    ("icosphere", lambda: ddg.icosphere(subdivisions=-1), r"subdivisions"),
    ("icosphere", lambda: ddg.icosphere(radius=np.nan), r"radius"),
    ("torus", lambda: ddg.torus(n_major=2), r"n_major"),
    ("grid", lambda: ddg.grid(1, 5), r"nx"),
    ("circle", lambda: ddg.circle(2), r"\bk\b"),
    ("helix", lambda: ddg.helix(k=10, radius=np.inf), r"radius"),
    ("reconstruct_plane_curve", lambda: ddg.reconstruct_plane_curve([1.0, -1.0], [0.0, 0.0]),
     r"length|lengths"),
    ("reconstruct_plane_curve", lambda: ddg.reconstruct_plane_curve([1.0, 1.0], [np.nan, 0]),
     r"curvature"),
    ("SPDSolver", lambda: ddg.SPDSolver(np.array([[1.0, 2.0], [0.0, 1.0]])), r"symmetric|M"),
    ("SPDSolver", lambda: ddg.SPDSolver(np.ones((2, 3))), r"square|shape|M"),
    ("SPDSolver", lambda: ddg.SPDSolver(np.array([[1.0, np.nan], [np.nan, 1.0]])),
     r"finite|M|NaN|nan"),
    ("DirichletSPDSolver", lambda: ddg.DirichletSPDSolver(np.eye(3), [5]), r"\b5\b"),
    ("delta_function", lambda: ddg.delta_function(V0, F0, [N0]), rf"\b{N0}\b"),
    ("dijkstra_distance", lambda: ddg.dijkstra_distance(V0, F0, [N0]), rf"\b{N0}\b"),
    ("dijkstra_distance", lambda: ddg.dijkstra_distance(V0, F0, []), r"sources"),
    ("heat_method_distance", lambda: ddg.heat_method_distance(V0, F0, [-1]), r"-1"),
    ("fast_marching_distance", lambda: ddg.fast_marching_distance(V0, F0, [1.5]), r"sources"),
    ("heat_diffusion", lambda: ddg.heat_diffusion(V0, F0, np.zeros(N0 - 1), t=0.1), r"u0"),
    ("heat_diffusion", lambda: ddg.heat_diffusion(V0, F0, np.zeros(N0), t=-1.0), r"\bt\b"),
    ("laplacian_eigenpairs", lambda: ddg.laplacian_eigenpairs(V0, F0, 0), r"\bk\b"),
    ("laplacian_eigenpairs", lambda: ddg.laplacian_eigenpairs(V0, F0, 10_000), r"\bk\b"),
    ("implicit_smoothing", lambda: ddg.implicit_smoothing(V0, F0, dt=np.nan), r"dt"),
    ("implicit_smoothing", lambda: ddg.implicit_smoothing(V0, F0, dt=1e-3, steps=-1), r"steps"),
    ("smooth_curve", lambda: ddg.smooth_curve(P0, dt=0.0), r"dt"),
    ("resample_arclength", lambda: ddg.resample_arclength(P0, 1), r"\bk\b"),
    ("mesh_summary", lambda: ddg.mesh_summary(V0, F0, spectrum=-1), r"spectrum"),
]


@pytest.mark.parametrize("name, thunk, names", OTHER_BAD,
                         ids=[f"{n}-{i}" for i, (n, _, _) in enumerate(OTHER_BAD)])
def test_other_callables_reject_bad_arguments(name, thunk, names):
    o = H.guarded(thunk, seconds=20)
    assert o.status == "ddg", H.describe(o)
    assert re.search(names, str(o.exc)), str(o.exc)
    assert not o.printed


def test_every_error_is_a_value_error():
    for cls in (DDGError, ParameterError, MeshError, DegenerateError, NonManifoldError,
                ddg.FileFormatError, ddg.CurveError):
        assert issubclass(cls, ValueError)


# -- 6. solver methods and the remaining helpers ------------------------------------------


METHOD_BAD = [
    ("HeatMethodDistanceSolver.distance", lambda: ddg.HeatMethodDistanceSolver(V0, F0)
     .distance([N0]), rf"\b{N0}\b"),
    ("HeatMethodDistanceSolver.distance", lambda: ddg.HeatMethodDistanceSolver(V0, F0)
     .distance([np.nan]), r"sources"),
    ("FastMarchingDistanceSolver.distance", lambda: ddg.FastMarchingDistanceSolver(V0, F0)
     .distance([-1]), r"-1"),
    ("HeatSolver.step", lambda: ddg.HeatSolver(V0, F0, dt=0.1).step(np.zeros(N0 - 1)), r"`u`"),
    ("HeatSolver.step", lambda: ddg.HeatSolver(V0, F0, dt=0.1).step(np.full(N0, np.nan)),
     r"vertex 0\b"),
    ("HeatSolver.step", lambda: ddg.HeatSolver(V0, F0, dt=0.1).step(np.zeros(N0), steps=-1),
     r"steps"),
    ("HeatSolver.run", lambda: ddg.HeatSolver(V0, F0, dt=0.1).run(np.zeros(N0), 0.5), r"steps"),
    ("ImplicitSmoothingSolver.step", lambda: ddg.ImplicitSmoothingSolver(V0, F0, dt=0.1)
     .step(V0[:-1]), r"`U`"),
    ("ImplicitSmoothingSolver.step", lambda: ddg.ImplicitSmoothingSolver(V0, F0, dt=0.1)
     .step("abc"), r"`U`"),
    ("FairingSolver.solve", lambda: ddg.FairingSolver(V0, F0, weight=1.0)
     .solve(np.full((N0, 3), np.nan)), r"vertex 0\b"),
    ("LaplacianEigensolver.eigenpairs", lambda: ddg.LaplacianEigensolver(V0, F0).eigenpairs(0),
     r"\bk\b"),
    ("LaplacianEigensolver.eigenpairs", lambda: ddg.LaplacianEigensolver(V0, F0)
     .eigenpairs(N0 + 1), r"\bk\b"),
    ("LaplacianEigensolver.coefficients", lambda: ddg.LaplacianEigensolver(V0, F0)
     .coefficients(np.zeros(3), 3), r"`U`"),
    ("LaplacianEigensolver.heat_kernel_signature", lambda: ddg.LaplacianEigensolver(V0, F0)
     .heat_kernel_signature([-1.0], k=3), r"times"),
    ("LaplacianEigensolver.filter", lambda: ddg.LaplacianEigensolver(V0, F0)
     .filter(np.zeros(N0), lambda lam: np.full(lam.shape, np.nan), k=3), r"response"),
    ("CurveSmoother.step", lambda: ddg.CurveSmoother(P0, dt=1e-3).step(P0[:-1]), r"`X`"),
    ("SPDSolver.solve", lambda: ddg.SPDSolver(np.eye(3)).solve(np.zeros(2)), r"`b`"),
    ("SPDSolver.solve", lambda: ddg.SPDSolver(np.eye(3)).solve(np.full(3, np.nan)),
     r"vertex 0\b"),
    ("DirichletSPDSolver.solve", lambda: ddg.DirichletSPDSolver(np.eye(3), [0])
     .solve(np.zeros(3), [1.0, 2.0]), r"fixed_values"),
    ("geodesic_path", lambda: ddg.geodesic_path(V0, F0, np.linspace(0, 1, N0), N0),
     rf"\b{N0}\b"),
    ("geodesic_path", lambda: ddg.geodesic_path(V0, F0, np.full(N0, np.nan), 3), r"distance"),
    ("isolines", lambda: ddg.isolines(V0, F0, np.linspace(0, 1, N0), 0), r"levels"),
    ("isolines", lambda: ddg.isolines(V0, F0, np.linspace(0, 1, N0), [np.nan]), r"levels"),
    ("render_mesh", lambda: ddg.render_mesh(V0, F0, np.zeros(3), width=16, height=16),
     r"scalars"),
    ("render_mesh", lambda: ddg.render_mesh(V0, F0, np.full(N0, np.nan), width=16, height=16),
     r"vertex 0\b"),
    ("render_mesh", lambda: ddg.render_mesh(V0, F0, width=0, height=16), r"width"),
    ("save_png", lambda: ddg.save_png("never-written.png", np.zeros((2, 2, 7))), r"image"),
    ("view_rotation", lambda: ddg.view_rotation("sideways"), r"view"),
    ("heat_kernel_signature", lambda: ddg.heat_kernel_signature(V0, F0, [np.nan], k=3),
     r"times"),
    ("spectral_heat", lambda: ddg.spectral_heat(V0, F0, np.zeros(N0), times=[-1.0], k=3),
     r"times"),
    ("reconstruct_space_curve", lambda: ddg.reconstruct_space_curve([1.0] * 5, [0.1] * 3,
                                                                    [0.0] * 5), r"curvatures"),
    ("convergence_study", lambda: ddg.convergence_study("nope"), r"quantity"),
    ("verify", lambda: ddg.verify(quantities=["nope"]), r"quantities"),
    ("random_function", lambda: ddg.random_function(5, columns=-1), r"columns"),
    ("indicator_function", lambda: ddg.indicator_function(5.0, [0]), r"n_vertices"),
    ("delta_function", lambda: ddg.delta_function(V0, F0, []), r"vertices"),
]


@pytest.mark.parametrize("name, thunk, names", METHOD_BAD,
                         ids=[f"{n}-{i}" for i, (n, _, _) in enumerate(METHOD_BAD)])
def test_solver_methods_and_helpers_reject_bad_arguments(name, thunk, names):
    o = H.guarded(thunk, seconds=20)
    assert o.status == "ddg", H.describe(o)
    assert re.search(names, str(o.exc)), str(o.exc)
    assert not o.printed


def test_unreachable_distance_is_the_one_documented_inf():
    # two components and an unreferenced vertex: +inf exactly there, finite elsewhere
    V = np.vstack([V0, V0 + 5.0, [[9.0, 9.0, 9.0]]])
    F = np.vstack([F0, F0 + N0])
    for fn in (ddg.dijkstra_distance, ddg.fast_marching_distance, ddg.heat_method_distance):
        d = fn(V, F, [0])
        assert np.isfinite(d[:N0]).all() and (d[:N0] >= 0).all()
        assert np.isposinf(d[N0:]).all(), fn.__name__


# -- 7. intrinsic functions on lengths that break the triangle inequality ---------------


def _bad_lengths():
    out = {}
    for label, row in (("violation", [1.0, 0.1, 0.1]), ("zero lengths", [0.0, 0.0, 0.0]),
                       ("tiny edge", [1e-300, 1.0, 1.0])):
        M = L0.copy()
        M[3] = row
        out[label] = M
    return out


BAD_LENGTHS = _bad_lengths()


@pytest.mark.parametrize("name", _names("LF"))
def test_intrinsic_functions_mollify_or_name_the_face(name):
    fn = FNS[name]
    for label, M in BAD_LENGTHS.items():
        o = H.guarded(lambda: H.call(name, fn, "LF", M, F0, n=N0), seconds=30)  # noqa: B023
        if name.startswith("check_") or (
            label == "violation" and "degenerate" in inspect.signature(fn).parameters
        ):
            # a gross violation is not a metric: refused, naming the face (not mollified)
            assert o.status == "ddg" and o.exc.face == 3, f"[{label}] {H.describe(o)}"
            continue
        assert o.status == "ok", f"[{label}] {H.describe(o)}"
        assert H.all_finite(o.value), label
        if "degenerate" in inspect.signature(fn).parameters and label != "tiny edge":
            o = H.guarded(lambda: fn(M, F0, n_vertices=N0, degenerate="raise"),  # noqa: B023
                          seconds=30)
            assert o.status == "ddg" and isinstance(o.exc, DegenerateError), H.describe(o)
            assert o.exc.face == 3 and "face 3" in str(o.exc)


# -- 8. equivalent inputs give identical results; inputs are never modified ---------------


def _flatten(value):
    """Every array-like leaf of a result, for exact comparison."""
    import scipy.sparse as sp

    if isinstance(value, np.ndarray):
        return [value]
    if sp.issparse(value):
        return [value.toarray()]
    if isinstance(value, tuple | list):
        return [x for v in value for x in _flatten(v)]
    if isinstance(value, dict):
        return [x for v in value.values() for x in _flatten(v)]
    if hasattr(value, "__dataclass_fields__"):
        return [x for f in value.__dataclass_fields__ for x in _flatten(getattr(value, f))]
    return [np.asarray(value)] if isinstance(value, int | float | bool | np.generic) else []


def _input_variants():
    big = np.zeros((2 * N0, 6))
    big[::2, ::2] = V0
    Fbig = np.zeros((2 * len(F0), 3), dtype=np.int64)
    Fbig[::2] = F0
    Vro, Fro = V0.copy(), F0.copy()
    Vro.flags.writeable = Fro.flags.writeable = False
    return {
        "F int32": (V0, F0.astype(np.int32)), "F uint16": (V0, F0.astype(np.uint16)),
        "F uint64": (V0, F0.astype(np.uint64)), "F whole floats": (V0, F0.astype(float)),
        "lists": (V0.tolist(), F0.tolist()),
        "Fortran order": (np.asfortranarray(V0), np.asfortranarray(F0)),
        "strided views": (big[::2, ::2], Fbig[::2]), "read-only": (Vro, Fro),
    }


INPUT_VARIANTS = _input_variants()


def _equivalent_call(name, a, b, tmp_path):
    fn, kind = FNS[name], KINDS[name]
    if kind == "F":
        return lambda: H.call(name, fn, kind, b, n=N0)
    if kind == "LF":  # the lengths in the same layout as the vertex variant
        L = np.asarray(a, dtype=float)
        L = ddg.face_edge_lengths(L, F0) if L.shape == V0.shape else L
        return lambda: H.call(name, fn, kind, L, b, n=N0)
    return lambda: H.call(name, fn, kind, a, b, tmp_path=tmp_path)


@pytest.mark.parametrize("name", _names("VF", "F", "LF"))
def test_equivalent_inputs_give_identical_results(name, tmp_path):
    Vc, Fc = V0.copy(), F0.copy()
    base = H.guarded(_equivalent_call(name, Vc, Fc, tmp_path), seconds=30)
    assert base.status == "ok", H.describe(base)
    np.testing.assert_array_equal(Vc, V0)  # never modified in place
    np.testing.assert_array_equal(Fc, F0)
    want = _flatten(base.value)
    for label, (a, b) in INPUT_VARIANTS.items():
        o = H.guarded(_equivalent_call(name, a, b, tmp_path), seconds=30)
        assert o.status == "ok", f"[{label}] {H.describe(o)}"
        got = _flatten(o.value)
        assert len(got) == len(want), label
        for x, y in zip(got, want, strict=True):
            np.testing.assert_array_equal(x, y, err_msg=label)


# -- 9. absurd vertex counts ------------------------------------------------------------


@pytest.mark.parametrize("name", _names("F", "LF"))
def test_absurd_n_vertices_names_the_parameter(name):
    first = L0 if KINDS[name] == "LF" else F0
    for n in (2**48 + 1, 2**62, 2**63 - 1):
        o = H.guarded(lambda: H.call(name, FNS[name], KINDS[name], first, F0, n=n),  # noqa: B023
                      seconds=20, max_bytes=64 * 2**20)
        assert o.status == "ddg" and o.exc.parameter == "n_vertices", H.describe(o)


@pytest.mark.parametrize("n", [2**32 + 7, 4 * 10**9])
def test_edge_keys_do_not_overflow_for_large_vertex_counts(n):
    # edge keys use max(F) + 1, not n: the same topology for any n > max(F)
    want = ddg.edge_topology(F0, n_vertices=N0)
    got = ddg.edge_topology(F0, n_vertices=n)
    for x, y in zip(got, want, strict=True):
        np.testing.assert_array_equal(x, y)
    assert ddg.is_oriented(F0, n_vertices=n) and ddg.is_manifold(F0, n_vertices=n)
    np.testing.assert_array_equal(ddg.halfedges(F0, n_vertices=n).twin,
                                  ddg.halfedges(F0, n_vertices=N0).twin)


# -- 10. the compiled kernels (meshes of 20k faces or more) ------------------------------


#: slow or quadratic on 20k faces, and covered on small meshes above
BIG_SKIP = {"render_mesh", "render_fields", "viewer_html", "l0_denoise", "bilateral_denoise",
            "spectral_heat", "heat_kernel_signature", "is_embedded", "self_intersections",
            "mesh_summary"}


@pytest.mark.slow
def test_large_meshes_take_the_same_care():
    # icosphere(1, 5) has 20480 faces, so the compiled kernels run
    Vb, Fb = ddg.icosphere(1.0, 5)
    a, b, _ = Fb[3]
    W = Vb.copy()
    W[a] = W[b]
    bad_index = Fb.copy()
    bad_index[7, 1] = len(Vb)
    Vnan = Vb.copy()
    Vnan[Fb[9, 2]] = np.nan
    good = [("coincident", W, Fb), ("duplicate", Vb, np.vstack([Fb, Fb[:5]])),
            ("unreferenced", np.vstack([Vb, [[5.0, 5.0, 5.0]]]), Fb)]
    bad = [("bad index", Vb, bad_index, r"face 7\b"), ("nan", Vnan, Fb, rf"\b{Fb[9, 2]}\b")]
    problems = []
    for name in _names("VF", "F"):
        if name in BIG_SKIP:
            continue
        fn, kind = FNS[name], KINDS[name]
        for label, V, F in good:
            if name == "explicit_smoothing":
                o = H.guarded(lambda: fn(V, F, dt=1e-12, allow_unstable=True),  # noqa: B023
                              seconds=60)
            else:
                o = H.guarded(_degenerate_call(name, V, F, None), seconds=60)
            if o.status == "ddg":
                ok = name in CHECKS or (isinstance(o.exc, NonManifoldError)
                                        and label == "duplicate")
                if not ok:
                    problems.append(f"{name} [{label}] {H.describe(o)}")
            elif o.status != "ok":
                problems.append(f"{name} [{label}] {H.describe(o)}")
            elif not H.all_finite(o.value, allow_inf=name in H.MAY_BE_INF):
                problems.append(f"{name} [{label}] non-finite output")
            elif name in H.PER_VERTEX and H.first_rows(o.value) != len(V):
                problems.append(f"{name} [{label}] wrong row count")
        for label, V, F, pattern in bad:
            if kind == "F" and label == "nan":
                continue
            if kind == "F":
                thunk = lambda: H.call(name, fn, kind, F, n=len(V))  # noqa: B023, E731
            else:
                thunk = lambda: H.call(name, fn, kind, V, F)  # noqa: B023, E731
            o = H.guarded(thunk, seconds=60)
            if o.status != "ddg" or not re.search(pattern, str(o.exc)):
                problems.append(f"{name} [{label}] {H.describe(o)}")
    assert not problems, "\n".join(problems)
