"""Tests for ddgkit.operators.mass: lumped and consistent mass matrices (S8, S15)."""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DegenerateError, MeshError, ParameterError
from ddgkit.operators import hodge0, mass_matrix, mass_matrix_intrinsic

KINDS = ["voronoi", "barycentric", "consistent"]


# -- 1. by hand ---------------------------------------------------------------


def test_consistent_mass_of_one_triangle():
    # int phi_i phi_j = A/12 (1 + delta_ij)
    V = [[0, 0, 0], [3, 0, 0], [0, 4, 0]]  # area 6
    M = mass_matrix(V, [[0, 1, 2]], kind="consistent").toarray()
    np.testing.assert_allclose(M, 0.5 * (np.ones((3, 3)) + np.eye(3)), rtol=1e-15)


def test_lumped_masses_by_hand():
    V = [[0, 0, 0], [2, 0, 0], [0, 2, 0]]
    np.testing.assert_allclose(mass_matrix(V, [[0, 1, 2]]).diagonal(), [1.0, 0.5, 0.5], rtol=1e-15)
    np.testing.assert_allclose(mass_matrix(V, [[0, 1, 2]], kind="barycentric").diagonal(), 2 / 3,
                               rtol=1e-15)


def test_consistent_mass_integrates_products_of_linear_functions_exactly():
    # u^T M v = int u v dA for piecewise-linear u, v; for u = v = x on the unit square, 1/3
    V, F = ddg.grid(5, 5, size=(1.0, 1.0), jitter=0.2, seed=0)
    x = V[:, 0]
    M = mass_matrix(V, F, kind="consistent")
    assert x @ M @ x == pytest.approx(1 / 3, rel=1e-12)
    assert np.ones(len(V)) @ M @ x == pytest.approx(0.5, rel=1e-12)


# -- 3. identities ----------------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
def test_total_mass_is_the_area_and_matrix_is_spd(mesh, kind):
    V, F = mesh
    M = mass_matrix(V, F, kind=kind)
    assert isinstance(M, sp.csr_array) and M.shape == (len(V), len(V))
    assert M.sum() == pytest.approx(ddg.total_area(V, F), rel=1e-13)
    assert abs(M - M.T).max() == 0
    if kind == "consistent":
        assert np.linalg.eigvalsh(M.toarray())[0] > 0
    else:
        assert M.nnz == len(V) and M.diagonal().min() > 0


@pytest.mark.parametrize("kind", KINDS)
def test_extrinsic_and_intrinsic_routes_agree(mesh, kind):
    V, F = mesh
    l = ddg.face_edge_lengths(V, F)
    M = mass_matrix(V, F, kind=kind)
    M2 = mass_matrix_intrinsic(l, F, n_vertices=len(V), kind=kind)
    assert abs(M - M2).max() <= 1e-13 * abs(M).max()


def test_lumped_mass_is_the_row_sum_of_the_consistent_one_for_barycentric(mesh):
    V, F = mesh
    Mc = mass_matrix(V, F, kind="consistent")
    np.testing.assert_allclose(Mc @ np.ones(len(V)),
                               mass_matrix(V, F, kind="barycentric").diagonal(), rtol=1e-13)


def test_voronoi_mass_is_hodge0(mesh):
    V, F = mesh
    assert abs(mass_matrix(V, F) - hodge0(V, F)).max() == 0


# -- 4. invariance --------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3),
       kind=st.sampled_from(KINDS))
def test_mass_scales_by_s_squared(seed, scale, kind):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    M0 = mass_matrix(V, F, kind=kind)
    M1 = mass_matrix(scale * V @ Q.T + rng.normal(size=3), F, kind=kind)
    assert abs(M1 - scale**2 * M0).max() <= 1e-11 * scale**2 * abs(M0).max()


# -- degenerate and errors ------------------------------------------------------------


def test_degenerate_policies():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    F = [[0, 1, 3], [0, 1, 2]]
    for kind in KINDS:
        assert np.isfinite(mass_matrix(V, F, kind=kind).data).all()
        with pytest.raises(DegenerateError, match="face 1 "):
            mass_matrix(V, F, kind=kind, degenerate="raise")
        M = mass_matrix(V, F, kind=kind, degenerate="drop")
        assert abs(M - mass_matrix(V, [[0, 1, 3]], kind=kind)).max() == 0


def test_unknown_kind_lists_the_choices():
    with pytest.raises(ParameterError, match=r"consistent"):
        mass_matrix(np.eye(3), [[0, 1, 2]], kind="lumped")


def test_errors_name_the_face():
    with pytest.raises(MeshError, match=r"face 0 .*vertex 4"):
        mass_matrix(np.eye(3), [[0, 4, 1]])
    with pytest.raises(MeshError, match=r"face 1"):
        mass_matrix_intrinsic([[1, 1, 1], [1, np.nan, 1]], [[0, 1, 2], [0, 2, 3]], n_vertices=4)
