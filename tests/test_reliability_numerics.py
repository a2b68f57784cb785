"""Reliability, round two (issue 23 items 3, 5, 7, 8, 9, 10): the numerical core.

* item 3: every public callable on an empty mesh (``(0, 3)`` vertices and
  faces) returns an empty result or raises a ddgkit error;
* item 5: the default mollification returns the ``degenerate="raise"``
  answer on every mesh ``"raise"`` accepts, and mends a degenerate face at
  its own scale;
* item 7: numeric parameters refuse strings, boolean parameters anything but
  ``bool`` / ``numpy.bool_``, over the whole ``(V, F)`` / ``(F, n)`` /
  ``(lengths, F, n)`` / polyline API;
* item 8: geodesic distances at coordinates near the float64 limit;
* item 9: vertex normals of rounding noise are zero for every weighting;
* item 10: the solver objects pickle and deep-copy, and the copies give the
  same answers.

Each reproduction of the issue is a regression test here; the hypothesis
tests draw the mesh families (thin tubes, anisotropic grids, folded faces)
that broke.
"""

from __future__ import annotations

import copy
import inspect
import pickle

import _fuzz_helpers as H
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DegenerateError, MeshError, NonManifoldError, ParameterError

FNS = H.public_callables()
KINDS = {name: H.kind_of(name, fn) for name, fn in FNS.items()}
V0, F0 = H.base_mesh()
N0 = len(V0)
L0 = ddg.face_edge_lengths(V0, F0)
P0 = ddg.helix(20)


def _settings(n: int):
    return settings(max_examples=n, derandomize=True, database=None, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


# -- item 5: mollification leaves what "raise" accepts alone ----------------------------


def _tube(r: float):
    return ddg.cylinder(r, 1.0, 16, 40)


@pytest.mark.parametrize("r, expected", [(1e-8, 1.0014887740098877), (1e-9, 1.0)])
def test_thin_tube_mean_curvature_is_that_of_raise(r, expected):
    # issue 23 item 5: 16 x 40 vertices, radius r, length 1; with the old uniform
    # mollification (eps = 1e-6 of the mean edge, added to every edge) the median of
    # 2 r H was 0.052 at r = 1e-8 and 0.0005 at r = 1e-9
    V, F = _tube(r)
    H_raise = ddg.mean_curvature(V, F, degenerate="raise")
    H_default = ddg.mean_curvature(V, F)
    np.testing.assert_array_equal(H_default, H_raise)
    assert np.median(H_default * 2 * r) == pytest.approx(expected, rel=1e-9)


def _outputs(V, F, policy):
    L = ddg.face_edge_lengths(V, F)
    n = len(V)
    return {
        "face_areas": ddg.face_areas(V, F, degenerate=policy),
        "vertex_areas": ddg.vertex_areas(V, F, degenerate=policy),
        "corner_angles": ddg.corner_angles(V, F, degenerate=policy),
        "cotangents": ddg.corner_cotangents(V, F, degenerate=policy),
        "cotan_laplacian": ddg.cotan_laplacian(V, F, degenerate=policy).toarray(),
        "mass": ddg.mass_matrix(V, F, degenerate=policy).diagonal(),
        "angle_defect": ddg.angle_defect(V, F, degenerate=policy),
        "mean_curvature": ddg.mean_curvature(V, F, degenerate=policy),
        "gaussian_curvature": ddg.gaussian_curvature(V, F, degenerate=policy),
        "hodge1": ddg.hodge1(V, F, degenerate=policy).diagonal(),
        "cotan_intrinsic": ddg.cotan_laplacian_intrinsic(L, F, n_vertices=n,
                                                         degenerate=policy).toarray(),
        "areas_intrinsic": ddg.face_areas_intrinsic(L, F, n_vertices=n, degenerate=policy),
    }


def _close_or_equal(a, b, rtol=1e-9):
    scale = float(np.abs(b).max()) if np.size(b) else 0.0
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * scale)


@_settings(60)
@given(family=st.sampled_from(["tube", "grid", "torus", "sphere"]),
       log_scale=st.floats(-12, 0), log_size=st.floats(-200, 200), seed=st.integers(0, 99))
def test_mollify_returns_the_raise_answer_whenever_raise_accepts(family, log_scale, log_size,
                                                                 seed):
    # thin and anisotropic meshes at any size: wherever "raise" accepts the mesh,
    # the default policy is the raise answer (to 1e-9 relative; bitwise in practice)
    rng = np.random.default_rng(seed)
    s = 10.0 ** log_scale
    if family == "tube":
        V, F = ddg.cylinder(s, 1.0, int(rng.integers(3, 20)), int(rng.integers(2, 30)))
    elif family == "grid":
        V, F = ddg.grid(int(rng.integers(2, 12)), int(rng.integers(2, 12)), jitter=0.3,
                        seed=seed)
        V = np.asarray(V) * [1.0, s, 1.0]
    elif family == "torus":
        V, F = ddg.torus(1.0, 0.5 * max(s, 1e-9), int(rng.integers(3, 12)), int(rng.integers(3, 8)))
    else:
        V, F = ddg.icosphere(1.0, int(rng.integers(0, 3)))
        V = np.asarray(V) * [1.0, 1.0, s]
    V = np.asarray(V, dtype=float) * 10.0 ** log_size
    try:
        ref = _outputs(V, F, "raise")
    except DegenerateError:
        return  # "raise" refuses: mollification may act
    except MeshError as e:  # areas overflow float64 at the extreme sizes: both refuse
        assert "overflow" in str(e)
        return
    got = _outputs(V, F, "mollify")
    for key in ref:
        _close_or_equal(got[key], ref[key])


def test_mollification_mends_a_sliver_at_its_own_scale():
    # a unit icosphere beside a tiny separate one (edges ~1e-7) holding one flat face:
    # the tiny sphere's mended face gets 1e-6 of its own longest side, and the big
    # sphere (no shared edge) is bitwise unchanged
    V1, F1 = ddg.icosphere(1.0, 1)
    V2, F2 = ddg.icosphere(1e-7, 1)
    V2 = np.asarray(V2).copy()
    a, b, c = F2[3]
    V2[a] = 0.5 * (V2[b] + V2[c])  # a flat cap
    V = np.vstack([V1, V2 + 5.0])
    F = np.vstack([F1, np.asarray(F2) + len(V1)])
    L = ddg.face_edge_lengths(V, F)
    Lm, delta = ddg.mollify_lengths(L, F, n_vertices=len(V))
    f = len(F1) + 3
    longest = L[f].max()
    slack = (L[f].sum() - 2 * L[f]).min()
    assert delta == pytest.approx(1e-6 * longest - slack, rel=1e-6)
    assert delta < 1e-12  # at the tiny sphere's scale, not the mean edge's (~0.3)
    np.testing.assert_array_equal(Lm[: len(F1)], L[: len(F1)])
    lm = Lm[f]
    assert (lm.sum() - 2 * lm).min() == pytest.approx(1e-6 * longest, rel=1e-6)
    # only edges of the mended face moved; its neighbours share exactly one of them
    moved = (Lm != L).any(axis=1)
    assert moved[f] and moved.sum() == 4
    A = ddg.face_areas(V, F)
    np.testing.assert_array_equal(A[: len(F1)], ddg.face_areas(V1, F1, degenerate="raise"))
    assert np.isfinite(ddg.cotan_laplacian(V, F).data).all()


def test_mollified_cluster_shares_one_increment():
    # two flat faces sharing an edge form one cluster: every edge of both gets the
    # larger face's increment, so the shared edge keeps one length
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1e-30, 0], [0, 1, 0]])
    F = np.array([[0, 1, 3], [1, 2, 3], [0, 3, 4]])
    L = ddg.face_edge_lengths(V, F)
    Lm, delta = ddg.mollify_lengths(L, F, n_vertices=5)
    d0 = 1e-6 * L[0].max() - (L[0].sum() - 2 * L[0]).min()
    d1 = 1e-6 * L[1].max() - (L[1].sum() - 2 * L[1]).min()
    assert delta == pytest.approx(max(d0, d1), rel=1e-9)
    np.testing.assert_allclose(Lm[:2], L[:2] + delta, rtol=1e-15)
    e = ddg.face_edges(F, n_vertices=5)
    per_edge = {}
    for f in range(3):
        for k in range(3):
            per_edge.setdefault(int(e[f, k]), set()).add(float(Lm[f, k]))
    assert all(len(v) == 1 for v in per_edge.values())  # still a metric


def test_a_spoiled_neighbour_joins_the_cluster():
    # a flat face whose shared edge is also the long side of a thin (valid) cap: the
    # increment would break the cap's triangle inequality, so the cap is mended too
    V = np.array([[0.0, 0, 0], [2, 0, 0], [1, 0, 0], [1, -1e-5, 0]])
    F = np.array([[0, 1, 2], [1, 0, 3]])
    ddg.face_areas(V, F[1:], degenerate="raise")  # the cap alone is accepted
    L = ddg.face_edge_lengths(V, F)
    Lm, delta = ddg.mollify_lengths(L, F, n_vertices=4)
    assert ((Lm.sum(axis=1, keepdims=True) - 2 * Lm) > 0).all()
    np.testing.assert_allclose(Lm, L + delta, rtol=1e-15)  # both faces: one cluster
    A = ddg.face_areas(V, F)
    assert np.isfinite(A).all() and (A > 0).all()


def test_a_degenerate_face_on_a_thin_tube_stays_local(monkeypatch):
    # one coincident pair on the r = 1e-8 tube: the lengthened short edges spoil their
    # thin neighbours, so the cluster grows along the ring (16 rounds here), but the
    # rest of the tube keeps the raise answer
    import ddgkit.geometry.metric as metric

    V, F = _tube(1e-8)
    clean = ddg.mean_curvature(V, F, degenerate="raise")
    V = np.asarray(V).copy()
    a, b, _ = F[100]
    V[a] = V[b]
    H_m = ddg.mean_curvature(V, F)
    assert np.isfinite(H_m).all()
    same = np.isclose(H_m, clean, rtol=1e-9, atol=0)
    assert same.mean() > 0.8
    assert np.median(H_m * 2e-8) == pytest.approx(1.0014887740098877, rel=1e-9)
    # past the round limit: one increment for every edge (Sharp and Crane's form)
    monkeypatch.setattr(metric, "_MEND_ROUNDS", 1)
    L = ddg.face_edge_lengths(V, F)
    Lm, delta = ddg.mollify_lengths(L, F, n_vertices=len(V))
    np.testing.assert_allclose(Lm, L + delta, rtol=1e-15, atol=1e-30)
    assert delta > 0 and ((Lm.sum(axis=1, keepdims=True) - 2 * Lm) > 0).all()


# -- item 7: loose parameters ------------------------------------------------------------


def _param_cases():
    """(function, parameter, bad value) for every numeric and boolean keyword."""
    out = []
    for name in sorted(FNS):
        kind = KINDS[name]
        if kind not in ("VF", "F", "LF", "P"):
            continue
        sig = inspect.signature(FNS[name]).parameters
        _, kw = H.EXTRAS.get(name, lambda n: ((), {}))(N0)
        for p, v in sig.items():
            if v.kind is not v.KEYWORD_ONLY and p not in kw:
                continue
            default = kw.get(p, v.default)
            if isinstance(default, bool | np.bool_):
                out += [(name, p, "no"), (name, p, 1)]
                if "None" not in str(v.annotation):
                    out.append((name, p, None))
            elif isinstance(default, int | float):
                out.append((name, p, str(default)))
    return out


PARAM_CASES = _param_cases()


def test_the_parameter_walk_finds_the_parameters():
    names = {(n, p) for n, p, _ in PARAM_CASES}
    assert len(names) >= 60
    for must in [("heat_diffusion", "t"), ("implicit_smoothing", "dt"),
                 ("heat_method_distance", "robust"), ("hodge0", "inverse"),
                 ("explicit_smoothing", "preserve_volume"), ("render_mesh", "wireframe")]:
        assert must in names


def _call_with(name, p, value):
    fn, kind = FNS[name], KINDS[name]
    args, kw = H.EXTRAS.get(name, lambda n: ((), {}))(N0 if kind != "P" else len(P0))
    kw = {**kw, p: value}
    if kind == "VF":
        return lambda: fn(V0, F0, *args, **kw)
    if kind == "F":
        return lambda: fn(F0, *args, n_vertices=N0, **kw)
    if kind == "LF":
        return lambda: fn(L0, F0, *args, n_vertices=N0, **kw)
    return lambda: fn(P0, *args, **kw)


@pytest.mark.parametrize("name, param, value", PARAM_CASES,
                         ids=[f"{n}-{p}-{v!r}" for n, p, v in PARAM_CASES])
def test_loose_parameters_are_refused(name, param, value):
    o = H.guarded(_call_with(name, param, value), seconds=30)
    assert o.status == "ddg", H.describe(o)
    assert isinstance(o.exc, ParameterError) and param in str(o.exc), str(o.exc)


@pytest.mark.parametrize("thunk, param", [
    (lambda: ddg.heat_diffusion(V0, F0, np.ones(N0), t="1"), "t"),
    (lambda: ddg.implicit_smoothing(V0, F0, dt="0.1"), "dt"),
    (lambda: ddg.dijkstra_distance(V0, F0, [0], limit="1"), "limit"),
    (lambda: ddg.heat_method_distance(V0, F0, [0], robust="no"), "robust"),
    (lambda: ddg.HeatSolver(V0, F0, dt="0.1"), "dt"),
    (lambda: ddg.spectral_heat(V0, F0, np.ones(N0), times=["0.1"], k=3), "times"),
    (lambda: ddg.isolines(V0, F0, V0[:, 0], ["0.5"]), "levels"),
    (lambda: ddg.DirichletSPDSolver(np.eye(3), [0]).solve(np.zeros(3), ["1"]), "fixed_values"),
    (lambda: ddg.ImplicitSmoothingSolver(V0, F0, dt=0.1).step(V0, preserve_volume="no"),
     "preserve_volume"),
])
def test_issue_reproductions_of_loose_parameters(thunk, param):
    with pytest.raises(ParameterError, match=param):
        thunk()


@pytest.mark.parametrize("value", [True, False, np.True_, np.False_])
def test_real_bools_are_accepted(value):
    d = ddg.heat_method_distance(V0, F0, [0], robust=value)
    assert d.shape == (N0,) and np.isfinite(d).all()
    H2 = ddg.hodge0(V0, F0, inverse=value).diagonal()
    A = ddg.vertex_areas(V0, F0)
    np.testing.assert_allclose(H2, 1 / A if value else A, rtol=1e-12)


@pytest.mark.parametrize("value", [0.1, 1, np.float32(0.1), np.int64(1), np.array(0.1)])
def test_real_numbers_of_any_type_are_accepted(value):
    U = ddg.heat_diffusion(V0, F0, np.ones(N0), t=value)
    np.testing.assert_allclose(U, 1.0, rtol=1e-9)


# -- item 9: normals from rounding noise -------------------------------------------------

WEIGHTINGS = ["area", "vector_area", "angle", "uniform"]


@pytest.mark.parametrize("weighting", WEIGHTINGS + ["mean_curvature"])
def test_a_triangle_with_both_orientations_has_no_vertex_normal(weighting):
    # issue 23 item 9: the two cross products cancel to ~3e-17; "area" used to
    # normalise that into a unit vector (libigl gets the opposite sign)
    rng = np.random.default_rng(1)
    V = rng.normal(size=(3, 3))
    F = np.array([[0, 1, 2], [1, 0, 2]])
    N = ddg.vertex_normals(V, F, weighting=weighting)
    if weighting == "mean_curvature":
        # W V of the doubled triangle is in its plane (a real direction), not noise
        n_f = ddg.face_normals(V, F[:1])[0]
        assert np.abs(N @ n_f).max() < 1e-12
    else:
        np.testing.assert_array_equal(N, 0.0)


@_settings(200)
@given(seed=st.integers(0, 10**6), log_size=st.floats(-250, 250),
       weighting=st.sampled_from(WEIGHTINGS))
def test_cancelling_stars_give_zero_normals_and_others_unit_ones(seed, log_size, weighting):
    # a random closed-ish soup: each face of a small sphere also present reversed at
    # some of its vertices' other faces; vertices whose faces all come in opposite
    # pairs have zero normals, the others unit normals, at every scale
    rng = np.random.default_rng(seed)
    V, F = ddg.icosphere(1.0, 1)
    V = (np.asarray(V) + rng.normal(scale=0.05, size=V.shape)) * 10.0 ** log_size
    F = np.asarray(F)
    pick = rng.random(len(F)) < 0.5
    rev = F[pick][:, [1, 0, 2]]
    FF = np.vstack([F, rev])
    N = ddg.vertex_normals(V, FF, weighting=weighting)
    paired = np.ones(len(V), dtype=bool)
    for f in np.flatnonzero(~pick):
        paired[F[f]] = False
    nrm = np.linalg.norm(N, axis=1)
    np.testing.assert_array_equal(nrm[paired], 0.0)
    np.testing.assert_allclose(nrm[~paired], 1.0, rtol=1e-12)


def test_a_nearly_cancelling_star_keeps_its_direction():
    # a thin fin (two faces at a 1e-6 angle from opposite): a real direction,
    # far above the 1e-12 threshold
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 1e-6]])
    F = np.array([[0, 1, 2], [1, 0, 3]])
    for w in WEIGHTINGS:
        N = ddg.vertex_normals(V, F, weighting=w)
        np.testing.assert_allclose(np.linalg.norm(N[:2], axis=1), 1.0, rtol=1e-12)


# -- item 8: distances near the float64 limit ---------------------------------------------

DISTANCES = [ddg.fast_marching_distance, ddg.dijkstra_distance, ddg.heat_method_distance]


@pytest.mark.parametrize("fn", DISTANCES, ids=lambda f: f.__name__)
@pytest.mark.parametrize("s", [1e308, 1.2e308, -1e308])
def test_distances_at_1e308_are_the_scaled_distances(fn, s):
    # issue 23 item 8: fast marching returned all NaN and Dijkstra NaN / inf at
    # coordinates near 1e308 (the unit frame's scale 2 * 2**1023 was inf)
    V, F = ddg.grid(6, 6, jitter=0.2, seed=1)  # extent 1: every distance < 1.5 * |s|
    ref = fn(V, F, [0])
    d = fn(np.asarray(V) * s, F, [0])
    assert np.isfinite(d).all()
    np.testing.assert_allclose(d / abs(s), ref, rtol=1e-13, atol=1e-14)


@pytest.mark.parametrize("fn", DISTANCES, ids=lambda f: f.__name__)
def test_distances_beyond_float64_raise_a_mesh_error(fn):
    V, F = ddg.icosphere(1.0, 2)  # half the circumference: 3.14 * 1.7e308 overflows
    with pytest.raises(MeshError, match=r"overflow float64 \(at vertex \d+\)") as info:
        fn(np.asarray(V) * 1.7e308, F, [0])
    v = info.value.vertex
    assert ddg.dijkstra_distance(V, F, [0])[v] > np.finfo(float).max / 1.7e308  # overflows


def test_unreachable_vertices_stay_inf_after_scaling():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5], [6, 5, 5], [5, 6, 5]]) * 1e300
    F = [[0, 1, 2], [3, 4, 5]]
    for fn in DISTANCES:
        d = fn(V, F, [0])
        assert np.isinf(d[3:]).all() and np.isfinite(d[:3]).all(), fn.__name__


# -- item 10: solvers pickle and deep-copy ------------------------------------------------

BACKENDS = ["superlu", "cvxopt"] + (["cholmod"] if ddg.cholmod_available() else [])
VS, FS = ddg.icosphere(1.0, 2)
NS = len(VS)
_W = ddg.cotan_laplacian(VS, FS)
_A = ddg.vertex_areas(VS, FS)
_P = ddg.circle(30)

#: class -> (constructor(backend), query(solver)); every public class holding a factorisation
SOLVERS = {
    "SPDSolver": (lambda b: ddg.SPDSolver(_W + ddg.mass_matrix(VS, FS), backend=b),
                  lambda s: s.solve(VS)),
    "SPDSolver-constant": (lambda b: ddg.SPDSolver(_W, nullspace="constant", weights=_A,
                                                   backend=b),
                           lambda s: s.solve(VS - VS.mean(axis=0))),
    "DirichletSPDSolver": (lambda b: ddg.DirichletSPDSolver(_W, [0, 5], backend=b),
                           lambda s: s.solve(np.zeros(NS), [1.0, 2.0])),
    "BackwardEulerStepper": (lambda b: ddg.BackwardEulerStepper(_W, _A, dt=0.1, backend=b),
                             lambda s: s.step(VS[:, 0], steps=2)),
    "HeatSolver": (lambda b: ddg.HeatSolver(VS, FS, dt=0.1, backend=b),
                   lambda s: s.step(VS[:, 0])),
    "HeatDiffusionSolver": (lambda b: ddg.HeatDiffusionSolver(VS, FS, dt=0.1, backend=b),
                            lambda s: s.step(VS[:, 2])),
    "ImplicitSmoothingSolver": (lambda b: ddg.ImplicitSmoothingSolver(VS, FS, dt=0.1,
                                                                      backend=b),
                                lambda s: s.step(VS, steps=2)),
    "FairingSolver": (lambda b: ddg.FairingSolver(VS, FS, weight=1.0, backend=b),
                      lambda s: s.solve(VS)),
    "LaplacianEigensolver": (lambda b: ddg.LaplacianEigensolver(VS, FS, backend=b),
                             lambda s: s.eigenpairs(5).values),
    "LaplacianEigenpairsSolver": (lambda b: ddg.LaplacianEigenpairsSolver(VS, FS, backend=b),
                                  lambda s: s.filter(VS[:, 0], lambda lam: 1 / (1 + lam), k=6)),
    "HeatMethodDistanceSolver": (lambda b: ddg.HeatMethodDistanceSolver(VS, FS, backend=b),
                                 lambda s: s.distance([0, 7])),
    "HeatMethodDistanceSolver-plain": (
        lambda b: ddg.HeatMethodDistanceSolver(VS, FS, robust=False, boundary="dirichlet",
                                               backend=b),
        lambda s: s.distance([3])),
    "FastMarchingDistanceSolver": (lambda b: ddg.FastMarchingDistanceSolver(VS, FS),
                                   lambda s: s.distance([0])),
    "CurveSmoother": (lambda b: ddg.CurveSmoother(_P, dt=1e-3, closed=True),
                      lambda s: s.step(_P, steps=3)),
    "Mesh": (lambda b: ddg.Mesh(VS, FS), lambda s: s.cotan_laplacian.toarray()),
}
SOLVER_CASES = [(c, b) for c in SOLVERS for b in BACKENDS
                if b == BACKENDS[0] or c not in ("FastMarchingDistanceSolver", "CurveSmoother",
                                                 "Mesh")]


def _same(a, b):
    a, b = np.asarray(a), np.asarray(b)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * float(np.abs(b).max()))


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
@pytest.mark.parametrize("cls, backend", SOLVER_CASES, ids=[f"{c}-{b}" for c, b in SOLVER_CASES])
def test_solvers_pickle_and_copy_and_give_the_same_answers(cls, backend, how):
    # issue 23 item 10: pickle and deepcopy failed with bare cholespy / cvxopt / SuperLU
    # errors; now the matrices travel and the copy factorises again on load
    make, query = SOLVERS[cls]
    s = make(backend)
    ref = query(s)
    t = pickle.loads(pickle.dumps(s)) if how == "pickle" else copy.deepcopy(s)
    assert type(t) is type(s)
    _same(query(t), ref)
    _same(query(s), ref)  # the original still works
    if hasattr(s, "backend") and isinstance(s.backend, str):
        assert t.backend == s.backend


def test_an_unpickled_solver_is_independent_of_the_original():
    s = ddg.SPDSolver(_W + ddg.mass_matrix(VS, FS), backend="superlu")
    t = pickle.loads(pickle.dumps(s))
    assert t._factor is not s._factor
    with pytest.raises(ValueError):
        t.M.data[0] = 1.0  # the matrix stays read-only
    del s
    assert np.isfinite(t.solve(VS)).all()


def _random_solver(cls, V, F, backend):
    """(solver, query) of class ``cls`` built on the mesh ``(V, F)``."""
    import scipy.sparse as sp

    W = ddg.cotan_laplacian(V, F)
    a = ddg.vertex_areas(V, F)
    b = V[:, 0] - V[:, 0].mean()
    table = {
        "SPDSolver": (lambda: ddg.SPDSolver(W + sp.diags_array(a, format="csr"),
                                            backend=backend), lambda x: x.solve(b)),
        "SPDSolver-constant": (lambda: ddg.SPDSolver(W, nullspace="constant", backend=backend),
                               lambda x: x.solve(b)),
        "DirichletSPDSolver": (lambda: ddg.DirichletSPDSolver(W, [0], backend=backend),
                               lambda x: x.solve(b, [0.5])),
        "BackwardEulerStepper": (lambda: ddg.BackwardEulerStepper(W, a, dt=0.05,
                                                                  backend=backend),
                                 lambda x: x.step(b)),
        "HeatSolver": (lambda: ddg.HeatSolver(V, F, dt=0.1, backend=backend),
                       lambda x: x.step(b)),
        "HeatDiffusionSolver": (lambda: ddg.HeatDiffusionSolver(V, F, dt=0.1, backend=backend),
                                lambda x: x.step(b)),
        "ImplicitSmoothingSolver": (lambda: ddg.ImplicitSmoothingSolver(V, F, dt=0.1,
                                                                        backend=backend),
                                    lambda x: x.step(V)),
        "FairingSolver": (lambda: ddg.FairingSolver(V, F, weight=1.0, backend=backend),
                          lambda x: x.solve(V)),
        "LaplacianEigensolver": (lambda: ddg.LaplacianEigensolver(V, F, backend=backend),
                                 lambda x: x.eigenpairs(4).values),
        "LaplacianEigenpairsSolver": (lambda: ddg.LaplacianEigenpairsSolver(V, F,
                                                                            backend=backend),
                                      lambda x: x.eigenpairs(4).values),
        "HeatMethodDistanceSolver": (lambda: ddg.HeatMethodDistanceSolver(V, F, backend=backend),
                                     lambda x: x.distance([0])),
        "HeatMethodDistanceSolver-plain": (
            lambda: ddg.HeatMethodDistanceSolver(V, F, robust=False, backend=backend),
            lambda x: x.distance([0])),
        "FastMarchingDistanceSolver": (lambda: ddg.FastMarchingDistanceSolver(V, F),
                                       lambda x: x.distance([len(V) - 1])),
        "Mesh": (lambda: ddg.Mesh(V, F), lambda x: x.mean_curvature),
    }
    make, query = table[cls]
    return make(), query


@_settings(40)
@given(seed=st.integers(0, 10**6), cls=st.sampled_from(sorted(SOLVERS)),
       backend=st.sampled_from(BACKENDS))
def test_solvers_on_random_meshes_survive_pickling(seed, cls, backend):
    # random perturbed tori (and ellipses for the curve smoother): the copy's answers
    # equal the original's
    rng = np.random.default_rng(seed)
    if cls == "CurveSmoother":
        P = ddg.ellipse(int(rng.integers(8, 40)), 1.0 + rng.random(), 1.0)
        s = ddg.CurveSmoother(P, dt=1e-3, closed=True)
        _same(pickle.loads(pickle.dumps(s)).step(P), s.step(P))
        return
    V, F = ddg.torus(1.0, 0.3 + 0.3 * rng.random(), int(rng.integers(4, 12)),
                     int(rng.integers(3, 8)))
    V = np.asarray(V) * (1 + 0.05 * rng.normal(size=np.shape(V)))
    s, query = _random_solver(cls, V, F, backend)
    _same(query(pickle.loads(pickle.dumps(s))), query(s))


# -- item 3: empty meshes ----------------------------------------------------------------

EMPTY_V = np.zeros((0, 3))
EMPTY_F = np.zeros((0, 3), dtype=np.int64)
EMPTY_NAMES = sorted(n for n, k in KINDS.items() if k in ("VF", "F", "LF", "pathVF"))


@pytest.mark.parametrize("n_vertices", [0, 4])
@pytest.mark.parametrize("name", EMPTY_NAMES)
def test_empty_meshes_give_empty_results_or_ddg_errors(name, n_vertices, tmp_path):
    # issue 23 item 3: (0, 3) vertices and faces (and 4 vertices with no face) gave
    # bare numpy errors from solvers.py; now an empty (finite) result or a DDGError
    fn, kind = FNS[name], KINDS[name]
    V = np.zeros((n_vertices, 3))
    L = np.zeros((0, 3))
    if kind == "VF":
        th = lambda: H.call(name, fn, kind, V, EMPTY_F, n=n_vertices)  # noqa: E731
    elif kind == "F":
        th = lambda: H.call(name, fn, kind, EMPTY_F, n=n_vertices)  # noqa: E731
    elif kind == "LF":
        th = lambda: H.call(name, fn, kind, L, EMPTY_F, n=n_vertices)  # noqa: E731
    else:
        th = lambda: H.call(name, fn, kind, V, EMPTY_F, n=n_vertices, tmp_path=tmp_path)  # noqa: E731
    o = H.guarded(th, seconds=30)
    assert o.status in ("ok", "ddg"), H.describe(o)
    assert not o.printed
    if o.status == "ok":
        assert H.all_finite(o.value, allow_inf=name in H.MAY_BE_INF)
        if name in H.PER_VERTEX:
            assert H.first_rows(o.value) == n_vertices


@pytest.mark.parametrize("thunk, expected", [
    (lambda: ddg.heat_method_distance(np.zeros((4, 3)), EMPTY_F, [0]), [0, np.inf, np.inf,
                                                                         np.inf]),
    (lambda: ddg.implicit_smoothing(EMPTY_V, EMPTY_F, dt=0.1), np.zeros((0, 3))),
    (lambda: ddg.heat_diffusion(EMPTY_V, EMPTY_F, np.zeros(0), t=0.1), np.zeros((2, 0))),
    (lambda: ddg.fairing(EMPTY_V, EMPTY_F, weight=1.0), np.zeros((0, 3))),
    (lambda: ddg.heat_kernel_signature(EMPTY_V, EMPTY_F, [0.1, 1.0], k=3), np.zeros((0, 2))),
    (lambda: ddg.SPDSolver(np.zeros((0, 0))).solve(np.zeros(0)), np.zeros(0)),
])
def test_empty_mesh_reproductions(thunk, expected):
    np.testing.assert_array_equal(thunk(), expected)


@pytest.mark.parametrize("robust", [True, False])
@pytest.mark.parametrize("boundary", ["neumann", "dirichlet", "average"])
def test_heat_method_on_a_mesh_without_faces(robust, boundary):
    d = ddg.heat_method_distance(np.zeros((4, 3)), EMPTY_F, [0, 2], robust=robust,
                                 boundary=boundary)
    np.testing.assert_array_equal(d, [0.0, np.inf, 0.0, np.inf])


def test_empty_mesh_eigenpairs_name_k():
    with pytest.raises(ParameterError, match=r"`k` = 3 is larger than the number of vertices"):
        ddg.laplacian_eigenpairs(EMPTY_V, EMPTY_F, 3)
    with pytest.raises(ParameterError, match=r"sources"):
        ddg.heat_method_distance(EMPTY_V, EMPTY_F, [0])


@pytest.mark.parametrize("command", [
    ["geodesic"], ["spectrum"], ["curvature"], ["smooth"], ["smooth", "--method", "fairing"],
    ["smooth", "--method", "mcf"], ["heat"], ["info"],
])
def test_commands_on_an_empty_off_file(command, tmp_path):
    import subprocess
    import sys

    path = tmp_path / "e.off"
    path.write_text("OFF\n0 0 0\n")
    r = subprocess.run([sys.executable, "-W", "error", "-m", "ddgkit", command[0], str(path),
                        *command[1:]], capture_output=True, text=True, timeout=120)
    assert "Traceback" not in r.stderr, r.stderr
    if r.returncode == 0:
        assert r.stdout.strip()
    else:
        assert r.returncode == 1 and r.stderr.startswith(f"ddgkit {command[0]}: error:"), r.stderr


NEAR_MAX_FUNCS = {
    "fast_marching_distance": lambda V, F: ddg.fast_marching_distance(V, F, [0]),
    "dijkstra_distance": lambda V, F: ddg.dijkstra_distance(V, F, [0]),
    "heat_method_distance": lambda V, F: ddg.heat_method_distance(V, F, [0]),
    "HeatMethodDistanceSolver": lambda V, F: ddg.HeatMethodDistanceSolver(V, F).distance([0]),
    "cotan_laplacian": lambda V, F: ddg.cotan_laplacian(V, F),
    "corner_angles": lambda V, F: ddg.corner_angles(V, F),
    "vertex_normals": lambda V, F: ddg.vertex_normals(V, F),
    "angle_defect": lambda V, F: ddg.angle_defect(V, F),
    "edge_lengths": lambda V, F: ddg.edge_lengths(V, F),
    "face_areas": lambda V, F: ddg.face_areas(V, F),
    "mean_curvature": lambda V, F: ddg.mean_curvature(V, F),
    "bilateral_denoise": lambda V, F: ddg.bilateral_denoise(V, F, iterations=1),
    "l0_denoise": lambda V, F: ddg.l0_denoise(V, F, beta_max=1e-2),
}


@_settings(300)
@given(name=st.sampled_from(sorted(NEAR_MAX_FUNCS)),
       family=st.sampled_from(["icosphere", "grid", "torus", "soup"]),
       frac=st.floats(0.05, 1.0), seed=st.integers(0, 10**6))
def test_coordinates_near_the_float64_limit(name, family, frac, seed):
    # issue 23 item 8 as a fuzz: the largest coordinate is frac * 1.7e308; every
    # result is finite (+inf only for unreachable vertices) or a MeshError that says
    # what overflows (a side or a distance beyond float64)
    rng = np.random.default_rng(seed)
    if family == "icosphere":
        V, F = ddg.icosphere(1.0, int(rng.integers(0, 2)))
    elif family == "grid":
        V, F = ddg.grid(int(rng.integers(2, 6)), int(rng.integers(2, 6)), jitter=0.3, seed=seed)
    elif family == "torus":
        V, F = ddg.torus(1.0, 0.4, int(rng.integers(3, 7)), int(rng.integers(3, 6)))
    else:
        n = int(rng.integers(3, 12))
        V = rng.normal(size=(n, 3))
        F = np.array([rng.choice(n, 3, replace=False) for _ in range(int(rng.integers(1, 8)))])
    V = np.asarray(V, dtype=float)
    V = V / np.abs(V).max() * (frac * 1.7e308)
    o = H.guarded(lambda: NEAR_MAX_FUNCS[name](V, F), seconds=30)
    assert o.status in ("ok", "ddg"), H.describe(o)
    if o.status == "ddg":
        if name == "l0_denoise" and isinstance(o.exc, NonManifoldError):
            return  # a random soup: l0 needs a manifold mesh
        assert isinstance(o.exc, MeshError) and "float64" in str(o.exc), str(o.exc)
        return
    assert H.all_finite(o.value, allow_inf=name in H.MAY_BE_INF)
