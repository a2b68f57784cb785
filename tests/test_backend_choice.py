"""Which factorisation backend ddgkit's one-off functions take (ddgkit.solvers notes).

Solver objects are built to be reused and keep cholespy (fastest solves); functions
whose every factorisation serves a few solves take cvxopt (fastest factorisation) and
reuse its ordering across matrices of one pattern. Results agree to rounding.
"""

from __future__ import annotations

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit import solvers
from ddgkit.geodesics import HeatMethodDistanceSolver, heat_method_distance


def test_cvxopt_is_installed():
    # a core dependency (pyproject.toml): the tests below need it, and fail if it is missing
    import cvxopt.cholmod

    assert callable(cvxopt.cholmod.numeric)


@pytest.fixture
def factor_log(monkeypatch):
    """Records (backend, ordering given?) of every factorisation."""
    log: list[tuple[str, bool]] = []
    real = solvers._Factor.__init__

    def spy(self, M, backend, ordering, probe=True, **kw):
        log.append((backend, ordering is not None))
        real(self, M, backend, ordering, probe, **kw)

    monkeypatch.setattr(solvers._Factor, "__init__", spy)
    return log


def test_heat_method_one_off_uses_cvxopt_and_reuses_the_ordering_for_w(factor_log):
    V, F = ddg.load_spot()
    d = heat_method_distance(V, F, 3)
    # A + tW analysed once; W (pinned, same pattern) factorised with that ordering
    assert factor_log == [("cvxopt", False), ("cvxopt", True)]
    factor_log.clear()
    # the solver object takes cvxopt too (faster below about 100 queries)
    s = HeatMethodDistanceSolver(V, F)
    assert factor_log == [("cvxopt", False), ("cvxopt", True)] and s.backend == "cvxopt"
    np.testing.assert_array_equal(s.distance(3), d)
    factor_log.clear()
    c = HeatMethodDistanceSolver(V, F, backend="cholmod")  # for many queries
    assert [b for b, _ in factor_log] == ["cholmod", "cholmod"] and c.backend == "cholmod"
    np.testing.assert_allclose(c.distance(3), d, rtol=0, atol=1e-12 * d.max())


def test_mean_curvature_flow_reuses_the_first_ordering(factor_log):
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    U = ddg.mean_curvature_flow(V, F, dt=1e-3, steps=4)
    assert factor_log == [("cvxopt", False)] + [("cvxopt", True)] * 3
    ref = ddg.mean_curvature_flow(V, F, dt=1e-3, steps=4, backend="superlu")
    np.testing.assert_allclose(U, ref, rtol=0, atol=1e-12)
    # the flow is right: a sphere shrinks as r^2 = 1 - 4 t (backward Euler lags O(dt))
    r = np.linalg.norm(U, axis=1).mean()
    assert abs(r - np.sqrt(1 - 4 * 4e-3)) < 2e-3


def test_one_off_smoothing_picks_by_the_number_of_solves(factor_log):
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    few = ddg.implicit_smoothing(V, F, dt=1e-2, steps=3)
    many = ddg.implicit_smoothing(V, F, dt=1e-2, steps=solvers.FEW_SOLVES + 1)
    assert [b for b, _ in factor_log] == ["cvxopt", "cholmod"]
    s = ddg.ImplicitSmoothingSolver(V, F, dt=1e-2)
    np.testing.assert_allclose(few, s.step(s.V, steps=3), rtol=0, atol=1e-13)
    np.testing.assert_array_equal(many, s.step(s.V, steps=solvers.FEW_SOLVES + 1))


def test_one_off_fairing_and_heat_diffusion_use_cvxopt(factor_log):
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    U = ddg.fairing(V, F, weight=10.0)
    ref = ddg.FairingSolver(V, F, weight=10.0, backend="superlu").solve(V)
    np.testing.assert_allclose(U, ref, rtol=0, atol=1e-12)
    region = V[:, 2] > 0.5
    Uc = ddg.constrained_fairing(V, F, region=region)
    np.testing.assert_array_equal(Uc[~region], V[~region])
    u0 = ddg.delta_function(V, F, 0)
    series = ddg.heat_diffusion(V, F, u0, t=0.1, steps=4)
    ref_s = ddg.HeatSolver(V, F, dt=0.025, backend="superlu").run(u0, 4)
    np.testing.assert_allclose(series, ref_s, rtol=0, atol=1e-12 * np.abs(ref_s).max())
    assert [b for b, _ in factor_log][:1] == ["cvxopt"]
    assert {b for b, _ in factor_log[1:2]} == {"superlu"}
    assert all(b == "cvxopt" for b, _ in factor_log if b != "superlu")


def test_l0_denoise_reuses_one_ordering(factor_log):
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    V = V + 0.01 * np.random.default_rng(0).standard_normal(V.shape)
    U = ddg.l0_denoise(V, F)
    backends = {b for b, _ in factor_log}
    assert backends == {"cvxopt"} and factor_log[0] == ("cvxopt", False)
    assert all(given for _, given in factor_log[1:]) and len(factor_log) > 10
    ref = ddg.l0_denoise(V, F, backend="superlu")
    np.testing.assert_allclose(U, ref, rtol=0, atol=1e-10)
