"""Extreme coordinates give the same scale-invariant results (issue 8, item 3).

A mesh scaled by ``s`` from 1e-300 to 1e300, or translated by 1e8, must give
the angles, cotangents, normals and curvatures of a unit-size copy, times the
right power of ``s``: 0 for angles, cotangents, normals and ``W``, -1 for mean
curvature, -2 for Gaussian curvature, +2 for areas. Quantities whose scaled
value is not representable in float64 (an area of 1e600) are only checked to
stay finite where the function promises a finite value.

The translation test uses a mesh whose coordinates are multiples of 2^-20, so
``V + 1e8`` is exact and every edge vector is bitwise that of the original:
any difference then comes from a computation that is not done on differences.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg

V_UNIT, F = ddg.icosphere(1.0, 2)
V_UNIT = V_UNIT * np.array([1.0, 0.8, 1.3])  # an ellipsoid: curvatures vary
V_DYADIC = np.round(V_UNIT * 2**20) / 2**20

#: name -> (power of the scale, function of V)
QUANTITIES = {
    "corner_angles": (0, lambda V: ddg.corner_angles(V, F)),
    "corner_cotangents": (0, lambda V: ddg.corner_cotangents(V, F)),
    "face_normals": (0, lambda V: ddg.face_normals(V, F)),
    "vertex_normals_area": (0, lambda V: ddg.vertex_normals(V, F)),
    "vertex_normals_angle": (0, lambda V: ddg.vertex_normals(V, F, weighting="angle")),
    "dihedral_angles": (0, lambda V: ddg.dihedral_angles(V, F)),
    "bending_angles": (0, lambda V: ddg.bending_angles(V, F)),
    "angle_defect": (0, lambda V: ddg.angle_defect(V, F)),
    "cotan_laplacian": (0, lambda V: ddg.cotan_laplacian(V, F)),
    "hodge1": (0, lambda V: ddg.hodge1(V, F)),
    "intrinsic_delaunay_W": (0, lambda V: ddg.intrinsic_delaunay_laplacian(V, F).W),
    "uniform_laplacian": (0, lambda V: ddg.uniform_laplacian(F, n_vertices=len(V))),
    "edge_lengths": (1, lambda V: ddg.edge_lengths(V, F)),
    "face_edge_lengths": (1, lambda V: ddg.face_edge_lengths(V, F)),
    "integrated_mean_curvature": (1, lambda V: ddg.integrated_mean_curvature(V, F)),
    "dijkstra_distance": (1, lambda V: ddg.dijkstra_distance(V, F, [0])),
    "fast_marching_distance": (1, lambda V: ddg.fast_marching_distance(V, F, [0])),
    "heat_method_distance": (1, lambda V: ddg.heat_method_distance(V, F, [0])),
    "mean_curvature": (-1, lambda V: ddg.mean_curvature(V, F)),
    "mean_curvature_dihedral": (-1, lambda V: ddg.mean_curvature(V, F, method="dihedral")),
    "mean_curvature_normal": (-1, lambda V: ddg.mean_curvature_normal(V, F)),
    "principal_k1": (-1, lambda V: ddg.principal_curvatures(V, F).k1),
    "principal_k2": (-1, lambda V: ddg.principal_curvatures(V, F).k2),
    "gaussian_curvature": (-2, lambda V: ddg.gaussian_curvature(V, F)),
    "face_areas": (2, lambda V: ddg.face_areas(V, F)),
    "vertex_areas": (2, lambda V: ddg.vertex_areas(V, F)),
    "mass_matrix": (2, lambda V: ddg.mass_matrix(V, F)),
    "total_area": (2, lambda V: ddg.total_area(V, F)),
    "vertex_vector_areas": (2, lambda V: ddg.vertex_vector_areas(V, F)),
    "enclosed_volume": (3, lambda V: ddg.enclosed_volume(V, F)),
    # positions (issue 23 item 8: the denoisers now work in a unit-size frame)
    "bilateral_denoise": (1, lambda V: ddg.bilateral_denoise(V, F, iterations=1)),
    "l0_denoise": (1, lambda V: ddg.l0_denoise(V, F, beta_max=1e-2)),
}

SCALES = [1e-300, 1e-200, 1e-150, 1e-100, 1e-20, 1e20, 1e100, 1e150, 1e200, 1e300,
          1e307, 1e308]  # 1e307, 1e308: issue 23 item 8 (near the float64 limit)

#: (quantity, scale) pairs that fail today; reported to the owners (issue 8
#: report) with reproducers, and kept out of the run so the suite stays green
KNOWN_SCALE_FAILURES: set[tuple[str, float]] = set()

#: quantities taken from a result that also holds areas (the mass matrix): past
#: s ~ 1e154 those areas overflow, and the whole call raises rather than return inf
WITH_AREAS = {"intrinsic_delaunay_W"}


def _dense(x):
    if sp.issparse(x):
        return x.toarray()
    return np.asarray(x, dtype=float)


def _relerr(got, want) -> float:
    got, want = _dense(got), _dense(want)
    return float(np.abs(got - want).max() / np.abs(want).max())


BASE = {name: _dense(f(V_UNIT)) for name, (_, f) in QUANTITIES.items()}
BASE_DYADIC = {name: _dense(f(V_DYADIC)) for name, (_, f) in QUANTITIES.items()}


def _representable(name: str, s: float) -> bool:
    p = QUANTITIES[name][0]
    big = float(np.abs(BASE[name]).max())
    small = float(np.abs(BASE[name][BASE[name] != 0]).min())
    logs = np.log10(s) * p
    return np.log10(big) + logs < 300 and np.log10(small) + logs > -300


CASES = [(q, s) for q in QUANTITIES for s in SCALES
         if (q, s) not in KNOWN_SCALE_FAILURES]


@pytest.mark.parametrize("name, s", CASES, ids=[f"{q}-{s:g}" for q, s in CASES])
def test_scaled_copy_gives_the_scaled_result(name, s):
    p, f = QUANTITIES[name]
    if name == "enclosed_volume" and np.log10(abs(float(BASE[name]))) + 3 * np.log10(s) > 308.5:
        with pytest.raises(ddg.DDGError, match="exceeds the float64 range"):
            f(V_UNIT * s)
        return
    if name in WITH_AREAS and s > 1e155:
        with pytest.raises(ddg.DDGError, match="overflow float64"):
            f(V_UNIT * s)
        return
    if not _representable(name, s):
        # a result beyond float64 raises a DDGError naming the overflow, or stays
        # finite (values below the range round towards 0): never inf or NaN
        try:
            got = _dense(f(V_UNIT * s))
        except ddg.DDGError as exc:
            assert "overflow" in str(exc) or "float64" in str(exc), str(exc)
            return
        assert np.isfinite(got).all()
        return
    got = _dense(f(V_UNIT * s))
    # divide in two steps so s**p itself never overflows
    want = BASE[name]
    unscaled = got / s**np.sign(p) if p else got
    for _ in range(abs(p) - 1):
        unscaled = unscaled / s**np.sign(p)
    assert _relerr(unscaled, want) <= 1e-10


@pytest.mark.parametrize("s", [1e-300, 1e-150, 1.0, 1e150, 1e300])
def test_checks_are_scale_invariant(s):
    V = V_UNIT * s
    assert ddg.is_immersed(V, F) and ddg.is_embedded(V, F)
    assert ddg.self_intersections(V, F).shape == (0, 2)
    gb = ddg.gauss_bonnet(V, F)
    assert gb.euler_characteristic == 2 and abs(gb.defect_error) <= 1e-10


#: outputs that are positions move with the mesh: not translation-invariant
POSITIONS = {"bilateral_denoise", "l0_denoise"}
TRANSLATION_CASES = [q for q in QUANTITIES if q not in POSITIONS]


@pytest.mark.parametrize("name", TRANSLATION_CASES)
@pytest.mark.parametrize("shift", [1e8, -3e8, 2.0**26])
def test_translation_far_from_the_origin(name, shift):
    # exact: coordinates are multiples of 2^-20 and |shift| < 2^29, 49 bits in all
    V = V_DYADIC + shift
    np.testing.assert_array_equal(V - shift, V_DYADIC)
    got = QUANTITIES[name][1](V)
    assert _relerr(got, BASE_DYADIC[name]) <= 1e-10


@settings(max_examples=40, deadline=None, derandomize=True, database=None)
@given(log_s=st.floats(-250, 250), seed=st.integers(0, 2**32 - 1))
def test_random_rigid_motion_and_scale(log_s, seed):
    # angles and cotangents are invariant; K scales by 1/s^2 (checked as K * s * s)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    s = 10.0**log_s
    V = s * (V_UNIT @ Q.T) + s * rng.normal(size=3)
    np.testing.assert_allclose(ddg.corner_angles(V, F), BASE["corner_angles"],
                               rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(ddg.corner_cotangents(V, F), BASE["corner_cotangents"],
                               rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(ddg.angle_defect(V, F), BASE["angle_defect"], atol=1e-12)
    if abs(log_s) < 140:  # K itself representable
        K = ddg.gaussian_curvature(V, F) * s * s
        np.testing.assert_allclose(K, BASE["gaussian_curvature"], rtol=1e-9)


def test_tiny_and_huge_lengths_intrinsic():
    L = ddg.face_edge_lengths(V_UNIT, F)
    n = len(V_UNIT)
    base = ddg.corner_cotangents_intrinsic(L, F, n_vertices=n)
    for s in (1e-300, 1e300):
        got = ddg.corner_cotangents_intrinsic(L * s, F, n_vertices=n)
        assert _relerr(got, base) <= 1e-10
        got = ddg.angle_defect_intrinsic(L * s, F, n_vertices=n)
        assert _relerr(got, ddg.angle_defect_intrinsic(L, F, n_vertices=n)) <= 1e-10
