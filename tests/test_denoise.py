"""Tests for ddgkit.denoise (SCOPE A4, A5): bilateral and L0 denoising."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.denoise import L0Schedule, bilateral_denoise, l0_denoise
from ddgkit.errors import MeshError, ParameterError
from ddgkit.smoothing import fairing, implicit_smoothing


def cube(k=8):
    """Closed cube [-1, 1]^3, each side a k x k grid of squares split into triangles."""
    g = np.linspace(-1.0, 1.0, k + 1)
    a, b = np.meshgrid(g, g, indexing="ij")
    a, b = a.ravel(), b.ravel()
    idx = np.arange((k + 1) ** 2).reshape(k + 1, k + 1)
    q0, q1, q2, q3 = (
        idx[:-1, :-1].ravel(),
        idx[1:, :-1].ravel(),
        idx[1:, 1:].ravel(),
        idx[:-1, 1:].ravel(),
    )
    tri = np.concatenate([np.stack([q0, q1, q2], 1), np.stack([q0, q2, q3], 1)])
    Vs, Fs, off = [], [], 0
    one = np.ones_like(a)
    for axis in range(3):
        for s in (-1.0, 1.0):
            P = np.zeros((len(a), 3))
            P[:, axis] = s * one
            P[:, (axis + 1) % 3] = a
            P[:, (axis + 2) % 3] = b
            T = tri if s > 0 else tri[:, ::-1]
            Vs.append(P)
            Fs.append(T + off)
            off += len(P)
    V = np.concatenate(Vs)
    F = np.concatenate(Fs)
    key, inv = np.unique(np.round(V, 9), axis=0, return_inverse=True)
    return key, inv.ravel()[F]


def face_normals(V, F):
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    return N / np.linalg.norm(N, axis=1, keepdims=True)


def normal_error(U, V, F, mask=None):
    c = np.clip(np.einsum("ij,ij->i", face_normals(U, F), face_normals(V, F)), -1, 1)
    ang = np.degrees(np.arccos(c))
    return float(ang.mean() if mask is None else ang[mask].mean())


def sharp_face_mask(V, F):
    # faces with a vertex on a cube edge (two coordinates at +-1)
    on_edge = np.isclose(np.abs(V), 1.0).sum(axis=1) >= 2
    return on_edge[F].any(axis=1)


@pytest.fixture(scope="module")
def noisy_cube():
    V, F = cube(8)
    rng = np.random.default_rng(7)
    h = 2.0 / 8
    return V, F, V + 0.15 * h * rng.normal(size=V.shape), h


def test_cube_helper_is_closed_and_outward():
    V, F = cube(4)
    assert len(V) == 6 * 16 + 2  # V - E + F = 2
    assert ddg.boundary_edges(F, n_vertices=len(V)).size == 0
    from ddgkit.smoothing import enclosed_volume

    assert enclosed_volume(V, F) == pytest.approx(8.0, rel=1e-12)


# -- bilateral ----------------------------------------------------------------------------


def test_bilateral_reduces_noise_and_keeps_edges_better_than_smoothing(noisy_cube):
    V, F, N, h = noisy_cube
    sharp = sharp_face_mask(V, F)
    U = bilateral_denoise(N, F, iterations=3, rings=1, sigma_s=0.05 * h)
    S = implicit_smoothing(N, F, dt=0.2 * h * h, steps=3)
    assert normal_error(U, V, F) < 0.6 * normal_error(N, V, F)
    assert np.linalg.norm(U - V, axis=1).mean() < np.linalg.norm(N - V, axis=1).mean()
    assert normal_error(U, V, F, sharp) < 0.7 * normal_error(S, V, F, sharp)


def test_bilateral_moves_along_normals():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    N0 = V + 0.01 * np.random.default_rng(1).normal(size=V.shape)
    U = bilateral_denoise(N0, F, iterations=1)
    n = ddg.vertex_normals(N0, F, weighting="area")
    d = U - N0
    tangential = d - np.einsum("ij,ij->i", d, n)[:, None] * n
    assert np.abs(tangential).max() < 1e-15 + 1e-12 * np.abs(d).max()
    assert np.abs(d).max() > 1e-4


def test_bilateral_leaves_a_plane_alone():
    V, F = ddg.grid(7, 7, jitter=0.3, seed=3)
    np.testing.assert_allclose(bilateral_denoise(V, F, iterations=2), V, rtol=0, atol=1e-15)


def test_bilateral_commutes_with_rigid_motion_and_scale(rng):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    V = V + 0.02 * rng.normal(size=V.shape)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    s, t = 2.5, rng.normal(size=3)
    U0 = bilateral_denoise(V, F, iterations=2)
    U1 = bilateral_denoise(s * V @ Q.T + t, F, iterations=2)
    np.testing.assert_allclose(U1, s * U0 @ Q.T + t, atol=1e-12)


# -- L0 -------------------------------------------------------------------------------------


def test_l0_flattens_and_keeps_sharp_edges(noisy_cube):
    V, F, N, h = noisy_cube
    sharp = sharp_face_mask(V, F)
    U, sched = l0_denoise(N, F, return_schedule=True)
    Fa = fairing(N, F, weight=3.0 / h**4)
    assert isinstance(sched, L0Schedule) and sched.iterations == 40
    assert normal_error(U, V, F) < 0.5 * normal_error(N, V, F)
    assert np.linalg.norm(U - V, axis=1).mean() < np.linalg.norm(N - V, axis=1).mean()
    assert normal_error(U, V, F, sharp) < 0.6 * normal_error(Fa, V, F, sharp)


def test_l0_edge_operator_annihilates_planes_and_constants():
    from ddgkit.denoise import _edge_operator, _interior_edge_quads

    V, F = ddg.grid(6, 6, jitter=0.3, seed=2)
    Q = _interior_edge_quads(F, len(V))
    D = _edge_operator(V, Q, len(V))
    np.testing.assert_allclose(D @ V, 0.0, atol=1e-14)
    np.testing.assert_allclose(D @ np.ones(len(V)), 0.0, atol=1e-14)
    # and it sees a fold: lift one interior vertex
    W = V.copy()
    W[len(V) // 2, 2] = 0.1
    assert np.abs(_edge_operator(W, Q, len(V)) @ W).max() > 1e-3


def test_l0_keeps_a_plane_planar():
    V, F = ddg.grid(6, 6, jitter=0.2, seed=5)
    U = l0_denoise(V, F)
    np.testing.assert_array_equal(U[:, 2], 0.0)
    assert np.abs(U - V).max() < 0.05  # only a small in-plane drift


def test_l0_schedule_length():
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    _, s = l0_denoise(V, F, beta0=1.0, beta_max=8.0, mu=2.0, return_schedule=True)
    assert s.iterations == 4 and s.beta0 == 1.0 and s.mu == 2.0


def test_l0_rejects_nonmanifold_edge():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]])
    F = [[0, 1, 2], [1, 0, 3], [0, 1, 4]]
    with pytest.raises(MeshError, match="edge 0 is in 3 faces"):
        l0_denoise(V, F)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda V, F: bilateral_denoise(V, F, iterations=0), "iterations"),
        (lambda V, F: bilateral_denoise(V, F, rings=0), "rings"),
        (lambda V, F: bilateral_denoise(V, F, sigma_c=-1.0), "sigma_c"),
        (lambda V, F: bilateral_denoise(V, F, sigma_s=0.0), "sigma_s"),
        (lambda V, F: l0_denoise(V, F, lam=-1.0), "lam"),
        (lambda V, F: l0_denoise(V, F, mu=1.0), "mu"),
        (lambda V, F: l0_denoise(V, F, beta0=10.0, beta_max=1.0), "beta_max"),
        (lambda V, F: l0_denoise(V, F, alpha0=-1.0), "alpha0"),
    ],
)
def test_bad_arguments_name_the_parameter(call, name):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    with pytest.raises(ParameterError, match=f"`{name}`"):
        call(V, F)


# -- the shared fandisk, when present ----------------------------------------------------------


@pytest.mark.shared_meshes
def test_fandisk_feature_preservation(shared_meshes_dir):
    import importlib.util
    import sys
    from pathlib import Path

    path = shared_meshes_dir / "fandisk.obj"
    bench = Path(__file__).resolve().parents[1] / "benchmarks" / "denoise_fandisk.py"
    spec = importlib.util.spec_from_file_location("denoise_fandisk", bench)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["denoise_fandisk"] = mod
    spec.loader.exec_module(mod)
    V, F = mod.load_mesh(path)
    lbar = mod.mean_edge_length(V, F)
    sharp = mod.sharp_faces(V, F)
    N = mod.add_noise(V, F, sigma_rel=0.2, seed=0)
    e0 = mod.errors(N, V, F, sharp, lbar)
    es = mod.errors(implicit_smoothing(N, F, dt=0.2 * lbar**2, steps=3), V, F, sharp, lbar)
    eb = mod.errors(
        bilateral_denoise(N, F, iterations=5, rings=1, sigma_s=0.1 * lbar), V, F, sharp, lbar
    )
    assert eb["angle"] < 0.3 * e0["angle"]
    assert eb["dist"] < 0.7 * e0["dist"]
    assert eb["angle_sharp"] < 0.6 * es["angle_sharp"]  # measured 11.9 vs 22.5 degrees


# -- reviewer additions ------------------------------------------------------------------


def _bilateral_reference(V, F, sigma_c, sigma_s):
    """One pass of Fleishman et al.'s pseudocode, a plain loop over vertices."""
    n = len(V)
    nbrs = [set() for _ in range(n)]
    for f in F:
        for k in range(3):
            nbrs[f[k]].update({int(f[(k + 1) % 3]), int(f[(k + 2) % 3])})
    N = ddg.vertex_normals(V, F, weighting="area")
    out = V.copy()
    for i in range(n):
        total = norm = 0.0
        for j in nbrs[i]:
            t = np.linalg.norm(V[i] - V[j])
            if t >= 2 * sigma_c:
                continue
            h = N[i] @ (V[j] - V[i])
            wc = np.exp(-(t**2) / (2 * sigma_c**2))
            ws = np.exp(-(h**2) / (2 * sigma_s**2))
            total += wc * ws * h
            norm += wc * ws
        if norm > 0:
            out[i] = V[i] + N[i] * (total / norm)
    return out


def test_bilateral_matches_the_papers_pseudocode(rng):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    V = V + 0.03 * rng.normal(size=V.shape)
    for sc, ss in ((0.4, 0.02), (0.2, 0.5)):  # the second drops far neighbours
        np.testing.assert_allclose(
            bilateral_denoise(V, F, iterations=1, sigma_c=sc, sigma_s=ss),
            _bilateral_reference(V, F, sc, ss),
            rtol=0,
            atol=1e-14,
        )


def test_l0_edge_operator_on_a_symmetric_kite_by_hand():
    # p1 = (0,0,0), p3 = (2,0,0), p2 = (1,1,0) and p4 = (1, -cos a, sin a): equal
    # areas, so c2 = c4 = 1/2 and (paper's formula) c1 = c3 = -1/2, i.e.
    # D p = (p2 + p4)/2 - (p1 + p3)/2 = (0, 1 - cos a, sin a) / 2
    from ddgkit.denoise import _edge_operator, _interior_edge_quads

    for ang in (0.0, 0.3, 1.2):
        V = np.array([[0.0, 0, 0], [1, 1, 0], [2, 0, 0], [1, -np.cos(ang), np.sin(ang)]])
        F = np.array([[0, 2, 1], [0, 3, 2]])
        Q = _interior_edge_quads(F, 4)
        assert sorted(Q[0, [0, 2]].tolist()) == [0, 2]
        D = _edge_operator(V, Q, 4).toarray()[0]
        np.testing.assert_allclose(D[[1, 3]], 0.5, atol=1e-15)
        np.testing.assert_allclose(D[[0, 2]], -0.5, atol=1e-15)
        np.testing.assert_allclose(D @ V, [0, (1 - np.cos(ang)) / 2, np.sin(ang) / 2], atol=1e-15)


def test_l0_survives_a_needle_triangle(capfd):
    # regression: an edge of relative length 1e-13 gave D coefficients ~1e13 and
    # a numerically singular system (CHOLMOD refused it, printing a warning)
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    a, b, c = F[3]
    V = V.copy()
    V[a] = V[b] + 1e-13 * (V[c] - V[b])
    U = l0_denoise(V, F, beta_max=1e-1)
    assert np.isfinite(U).all() and U.shape == V.shape
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_l0_nonmanifold_is_a_nonmanifold_error():
    from ddgkit.errors import NonManifoldError

    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    a, b, _ = F[3]
    with pytest.raises(NonManifoldError, match=r"edge \d+ is in \d faces") as info:
        l0_denoise(V, np.vstack([F, [[a, a, b]]]))
    assert info.value.edge is not None


def test_paper_lambda_is_the_default(noisy_cube):
    from ddgkit.denoise import _paper_lambda

    V, F, N, h = noisy_cube
    _, s = l0_denoise(N, F, beta_max=1e-2, return_schedule=True)
    assert s.lam == pytest.approx(_paper_lambda(N, F), rel=1e-15)


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.floats(0.01, 100.0))
def test_l0_commutes_with_rigid_motion_and_scale(seed, scale):
    # D and R annihilate constants and are scale-free; the default lambda scales
    # with l^2 like the other terms, so the minimiser moves with the input
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    rng = np.random.default_rng(seed)
    V = V + 0.03 * rng.normal(size=V.shape)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    t = rng.normal(size=3)
    U0 = l0_denoise(V, F, beta_max=1.0)
    U1 = l0_denoise(scale * V @ Q.T + t, F, beta_max=1.0)
    np.testing.assert_allclose(U1, scale * U0 @ Q.T + t, atol=1e-9 * (scale + np.abs(t).max()))


@pytest.mark.parametrize("fn", [bilateral_denoise, l0_denoise])
def test_unused_rows_pass_through_unchanged_nan_included(fn):
    V, F = ddg.icosphere(1.0, 1)
    Vx = np.vstack([V, [np.nan, 5.0, np.inf], [7.0, 8.0, 9.0]])
    U = fn(Vx, F)
    assert U.shape == Vx.shape
    np.testing.assert_array_equal(U[-2:], Vx[-2:])  # NaN and inf in place
    assert np.isfinite(U[:-2]).all()
    np.testing.assert_allclose(U[:-2], fn(V, F), rtol=0, atol=1e-12)
