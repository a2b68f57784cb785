"""Tests for ddgkit.backward_euler, the one implicit step under heat, smoothing and MCF."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

import ddgkit as ddg
from ddgkit.backward_euler import BackwardEulerStepper
from ddgkit.errors import ParameterError


def _mesh():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    return V * (1.0 + 0.1 * np.sin(3 * V[:, :1])), F


def test_a_step_solves_the_backward_euler_system():
    V, F = _mesh()
    W, a = ddg.laplacian_operators(V, F)
    st = BackwardEulerStepper(W, a, dt=1e-2)
    for u in (V[:, 2].copy(), V.copy()):
        u1 = st.step(u)
        rhs = a * u if u.ndim == 1 else a[:, None] * u
        # the plain formulation: (A + dt W) u1 = A u0
        K = sp.diags_array(a) + 1e-2 * W
        assert np.abs(K @ u1 - rhs).max() <= 1e-13 * np.abs(rhs).max()
    # A u is conserved on a closed mesh (W 1 = 0)
    u = V[:, 0] ** 2
    assert abs(a @ st.step(u, 5) - a @ u) <= 1e-13 * abs(a @ u)


def test_heat_smoothing_and_flow_share_the_stepper():
    V, F = _mesh()
    h = ddg.HeatDiffusionSolver(V, F, dt=1e-2)
    s = ddg.ImplicitSmoothingSolver(V, F, dt=1e-2)
    assert type(h.stepper) is type(s.stepper) is BackwardEulerStepper
    assert np.array_equal(h.step(V, 3), s.step(V, 3))
    # one flow step with the operators of V is one smoothing step
    assert np.array_equal(ddg.mean_curvature_flow(V, F, dt=1e-2, backend="cholmod"),
                          ddg.ImplicitSmoothingSolver(V, F, dt=1e-2, backend="cholmod").step(V))


def test_the_mass_may_be_a_matrix_or_its_diagonal():
    V, F = _mesh()
    W, a = ddg.laplacian_operators(V, F)
    one = BackwardEulerStepper(W, a, dt=0.1).step(V)
    two = BackwardEulerStepper(W, sp.diags_array(a, format="csr"), dt=0.1).step(V)
    assert np.array_equal(one, two)


def test_bad_operators_and_fields_are_refused_and_named():
    V, F = _mesh()
    W, a = ddg.laplacian_operators(V, F)
    with pytest.raises(ParameterError, match="negative diagonal") as info:
        BackwardEulerStepper(-W, a, dt=0.1)
    assert info.value.parameter == "W"
    with pytest.raises(ParameterError, match="lumped"):
        BackwardEulerStepper(W, ddg.mass_matrix(V, F, kind="consistent"), dt=0.1)
    with pytest.raises(ParameterError, match="positive finite"):
        BackwardEulerStepper(W, -a, dt=0.1)
    with pytest.raises(ParameterError, match=r"\(162,\)"):
        BackwardEulerStepper(W, a[:-1], dt=0.1)
    with pytest.raises(ParameterError, match="dt"):
        BackwardEulerStepper(W, a, dt=0.0)
    st = BackwardEulerStepper(W, a, dt=0.1)
    with pytest.raises(ParameterError, match="162 rows"):
        st.step(V[:-1])
    u = V[:, 0].copy()
    u[7] = np.nan
    with pytest.raises(ParameterError, match="`f` at vertex 7 is not finite"):
        st.step(u, name="f")
    W, a = ddg.laplacian_operators(V * 100.0, F)  # vertex areas above 1
    u[7] = 1e308
    with pytest.raises(ParameterError, match="`u` is too large: A u overflows"):
        BackwardEulerStepper(W, a, dt=0.1).step(u)


def test_laplacian_operators_give_unused_vertices_unit_mass():
    V, F = ddg.grid(3, 3)
    V = np.vstack([V, [[5.0, 5.0, 5.0]]])  # used by no face
    for kind in ("cotan", "uniform"):
        W, a = ddg.laplacian_operators(V, F, laplacian=kind)
        assert a[-1] == 1.0 and W[[len(V) - 1]].nnz == 0
        assert abs(W @ np.ones(len(V))).max() <= 1e-12
    W, a = ddg.laplacian_operators(V, F, laplacian="uniform")
    assert np.array_equal(a[:-1], W.diagonal()[:-1])


def test_one_off_functions_choose_by_the_number_of_solves():
    from ddgkit.solvers import FEW_SOLVES, choose_backend

    assert FEW_SOLVES == 100
    assert choose_backend("auto", few_solves=1 <= FEW_SOLVES) == "cvxopt"
    assert choose_backend("auto", few_solves=101 <= FEW_SOLVES) == "cholmod"
    assert choose_backend("superlu", few_solves=True) == "superlu"


def test_old_names_are_aliases():
    import ddgkit.heat
    import ddgkit.smoothing
    import ddgkit.spectral
    from ddgkit.geometry.volume import enclosed_volume

    assert ddg.HeatSolver is ddg.HeatDiffusionSolver
    assert ddg.LaplacianEigensolver is ddg.LaplacianEigenpairsSolver
    assert ddg.enclosed_volume is ddgkit.smoothing.enclosed_volume is enclosed_volume
    assert ddgkit.heat.spectral_heat is ddgkit.spectral.spectral_heat is ddg.spectral_heat
