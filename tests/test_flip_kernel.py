"""The compiled intrinsic Delaunay flips (ddgkit._kernels.flips) against the NumPy rounds."""

import functools

import _numpy_routes
import numpy as np
import pytest
import scipy.sparse as sp

import ddgkit as ddg
from ddgkit.errors import ParameterError
from ddgkit.operators import intrinsic_delaunay, intrinsic_delaunay_laplacian
from ddgkit.operators.intrinsic_delaunay import DELAUNAY_TOL


@functools.cache
def meshes():
    # >= 20k faces, many non-Delaunay edges: a squashed icosphere (cascading flips)
    # and a jittered, stretched open grid (boundary edges for the tufted cover)
    V, F = ddg.icosphere(radius=1.0, subdivisions=5)
    Vg, Fg = ddg.grid(110, 110, jitter=0.3, seed=5)
    return {
        "ellipsoid": (V * [4.0, 1.0, 0.3], F),
        "stretched_grid": (Vg * [1.0, 0.2, 1.0], Fg),
    }


def both(monkeypatch, fn):
    """``(oracle, library)``: ``fn()`` on the NumPy rounds, then on the compiled flips."""
    with pytest.MonkeyPatch.context() as mp:
        _numpy_routes.install(mp)
        ref = fn()
    return ref, fn()


def off_diagonal(W):
    O = sp.csr_array(W - sp.diags_array(W.diagonal(), dtype=np.float64))
    O.eliminate_zeros()
    return O


@pytest.mark.parametrize("name", ["ellipsoid", "stretched_grid"])
@pytest.mark.parametrize("cover", ["none", "tufted"])
def test_same_laplacian_as_the_rounds(monkeypatch, name, cover):
    V, F = meshes()[name]
    assert len(F) >= 20_000
    (W0, A0), (W1, A1) = both(
        monkeypatch,
        lambda: intrinsic_delaunay_laplacian(V, F, mass="voronoi", cover=cover),
    )
    # the Delaunay Laplacian is unique; the flip order differs, so the lengths of the
    # final edges come out of different quads and differ in the last bits
    assert abs(W1 - W0).max() <= 1e-12 * abs(W0).max()
    assert A1.sum() == pytest.approx(A0.sum(), rel=1e-13)
    t0, t1 = both(monkeypatch, lambda: intrinsic_delaunay(V, F, cover=cover))
    # the flip counts depend on the order (measured: within 6 %)
    assert t1.n_flips > 1000 and t0.n_flips > 1000
    assert t1.F.shape == t0.F.shape
    np.testing.assert_allclose(
        ddg.face_areas_intrinsic(t1.lengths, t1.F, n_vertices=len(V)).sum(),
        ddg.face_areas_intrinsic(t0.lengths, t0.F, n_vertices=len(V)).sum(),
        rtol=1e-13,
    )


def test_weights_end_non_negative(monkeypatch):
    for V, F in meshes().values():
        W, A = intrinsic_delaunay_laplacian(V, F, cover="tufted")
        O = off_diagonal(W)
        assert O.data.max() <= DELAUNAY_TOL
        np.testing.assert_allclose(W @ np.ones(len(V)), 0.0, atol=1e-12 * abs(W).max())
        assert A.sum() == pytest.approx(ddg.total_area(V, F), rel=1e-12)


def test_small_mesh_by_hand_in_the_kernel(monkeypatch):
    # the one-flip example of intrinsic_delaunay's docstring
    V = [[0, 0, 0], [1, -0.2, 0], [2, 0, 0], [1, 0.2, 0]]
    tri = intrinsic_delaunay(V, [[0, 1, 2], [0, 2, 3]])
    assert tri.n_flips == 1
    assert tri.F.tolist() == [[1, 2, 3], [3, 0, 1]]
    assert tri.lengths[0, 1] == pytest.approx(0.4, rel=1e-14)


def test_flip_cap_raises(monkeypatch):
    # two faces whose shared edge is not Delaunay need one flip, and max_rounds=1 allows it
    Vq = [[0, 0, 0], [1, -0.2, 0], [2, 0, 0], [1, 0.2, 0]]
    assert intrinsic_delaunay(Vq, [[0, 1, 2], [0, 2, 3]], max_rounds=1).n_flips == 1
    # the squashed icosphere needs more than m / 2 flips (measured: about 22k for 20k faces)
    V, F = meshes()["ellipsoid"]
    assert intrinsic_delaunay(V, F).n_flips > len(F) // 2
    with pytest.raises(ParameterError, match="max_rounds=1 "):
        intrinsic_delaunay(V, F, max_rounds=1)
    with pytest.raises(ParameterError, match="max_rounds"):
        intrinsic_delaunay(V, F, max_rounds=0)


def test_signposts_agree_with_the_rounds(monkeypatch):
    # the robust vector heat bases come from the angles carried through the flips: the
    # NumPy rounds carry them through another flip order, and the connection Laplacian
    # turned into the input's bases is the same (not A: the mass of a vertex depends on
    # the diagonals the two orders leave in cocircular quads)
    V, F = meshes()["ellipsoid"]

    def run():
        s = ddg.VectorHeatSolver(V, F, robust=True)
        G = sp.diags_array(s._gauge)
        return G @ s.L @ G.conj(), s.n_flips

    (L0, k0), (L1, k1) = both(monkeypatch, run)
    assert k0 > 1000 and k1 > 1000
    assert abs(L1 - L0).max() <= 1e-12 * abs(L0).max()
