"""Tests for ddgkit.shapes: sizes, closed-form geometry and orientation."""

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import ParameterError


def _face_normals_unnormalised(V, F):
    return np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])


@pytest.mark.parametrize("s", [0, 1, 2, 3])
def test_icosphere_counts_and_radius(s):
    V, F = ddg.icosphere(radius=2.5, subdivisions=s)
    assert V.shape == (10 * 4**s + 2, 3) and F.shape == (20 * 4**s, 3)
    np.testing.assert_allclose(np.linalg.norm(V, axis=1), 2.5, rtol=1e-14)
    # chi = n - e + m = 2
    assert len(V) - len(ddg.edges(F, n_vertices=len(V))) + len(F) == 2


@pytest.mark.parametrize("shape", ["icosphere", "uv_sphere"])
def test_spheres_face_outward(shape):
    V, F = getattr(ddg, shape)()
    n = _face_normals_unnormalised(V, F)
    assert np.all(np.einsum("ij,ij->i", n, V[F].mean(axis=1)) > 0)


def test_uv_sphere_counts():
    V, F = ddg.uv_sphere(radius=1.0, n_lat=5, n_lon=7)
    assert V.shape == (4 * 7 + 2, 3) and F.shape == (2 * 7 * 4, 3)
    assert len(V) - len(ddg.edges(F, n_vertices=len(V))) + len(F) == 2


def test_torus_faces_outward_and_chi_zero():
    R, r = 2.0, 0.5
    V, F = ddg.torus(major=R, minor=r, n_major=20, n_minor=10)
    c = V[F].mean(axis=1)
    ring = c.copy()
    ring[:, 2] = 0
    ring *= R / np.linalg.norm(ring, axis=1, keepdims=True)
    n = _face_normals_unnormalised(V, F)
    assert np.all(np.einsum("ij,ij->i", n, c - ring) > 0)
    assert len(V) - len(ddg.edges(F, n_vertices=len(V))) + len(F) == 0
    # every vertex is at distance r from the core circle
    rho = np.hypot(V[:, 0], V[:, 1])
    np.testing.assert_allclose(np.hypot(rho - R, V[:, 2]), r, rtol=1e-13)


def test_grid_and_disk_are_flat_with_up_normals():
    for V, F in (ddg.grid(6, 5, jitter=0.4, seed=3), ddg.disk(n_rings=4, jitter=0.3)):
        assert np.all(V[:, 2] == 0)
        assert np.all(_face_normals_unnormalised(V, F)[:, 2] > 0)
        assert len(V) - len(ddg.edges(F, n_vertices=len(V))) + len(F) == 1


def test_grid_jitter_keeps_boundary():
    V0, _ = ddg.grid(5, 5)
    V1, _ = ddg.grid(5, 5, jitter=0.3, seed=0)
    on_boundary = (V0[:, 0] == 0) | (V0[:, 0] == 1) | (V0[:, 1] == 0) | (V0[:, 1] == 1)
    np.testing.assert_array_equal(V0[on_boundary], V1[on_boundary])
    assert np.abs(V0[~on_boundary] - V1[~on_boundary]).max() > 0


def test_cylinder_radius_outward_and_chi():
    V, F = ddg.cylinder(radius=0.7, height=3.0, n_around=12, n_height=5)
    np.testing.assert_allclose(np.hypot(V[:, 0], V[:, 1]), 0.7, rtol=1e-14)
    c = V[F].mean(axis=1)
    c[:, 2] = 0
    assert np.all(np.einsum("ij,ij->i", _face_normals_unnormalised(V, F), c) > 0)
    assert len(V) - len(ddg.edges(F, n_vertices=len(V))) + len(F) == 0


def test_curves():
    P = ddg.circle(8, radius=3.0)
    np.testing.assert_allclose(np.linalg.norm(P, axis=1), 3.0)
    cw = ddg.circle(8, clockwise=True)
    assert cw[1, 1] < 0
    E = ddg.ellipse(16, 3.0, 1.0)
    np.testing.assert_allclose((E[:, 0] / 3) ** 2 + E[:, 1] ** 2, 1.0)
    H = ddg.helix(50, radius=2.0, pitch=0.3, turns=1.5)
    np.testing.assert_allclose(np.hypot(H[:, 0], H[:, 1]), 2.0)
    assert H[-1, 2] == pytest.approx(0.3 * 2 * np.pi * 1.5)
    assert ddg.trefoil(30).shape == (30, 3)


@pytest.mark.parametrize(
    "call",
    [
        lambda: ddg.icosphere(radius=0),
        lambda: ddg.icosphere(subdivisions=-1),
        lambda: ddg.torus(major=1.0, minor=1.0),
        lambda: ddg.grid(1, 5),
        lambda: ddg.grid(5, 5, jitter=0.6),
        lambda: ddg.circle(2),
        lambda: ddg.helix(10, turns=0),
    ],
)
def test_bad_parameters_raise(call):
    with pytest.raises(ParameterError):
        call()


# -- counts and closed forms the docstrings promise -----------------------------------


def test_counts_of_torus_cylinder_grid_and_disk():
    V, F = ddg.torus(n_major=7, n_minor=5)
    assert V.shape == (35, 3) and F.shape == (70, 3)
    V, F = ddg.cylinder(n_around=9, n_height=4)
    assert V.shape == (36, 3) and F.shape == (2 * 9 * 3, 3)
    assert len(ddg.boundary_edges(F, n_vertices=len(V))) == 2 * 9  # two rims
    V, F = ddg.grid(4, 6, size=(3.0, 5.0))
    assert V.shape == (24, 3) and F.shape == (2 * 3 * 5, 3)
    assert V[:, 0].max() == 3.0 and V[:, 1].max() == 5.0
    assert ddg.total_area(V, F) == pytest.approx(15.0, rel=1e-14)  # flat: exact
    for nr in (1, 3):
        V, F = ddg.disk(radius=2.0, n_rings=nr)
        assert V.shape == (1 + 3 * nr * (nr + 1), 3)
        # the rim is the outer ring of 6 nr points on the circle of radius 2
        rim = np.unique(ddg.edges(F, n_vertices=len(V))[ddg.boundary_edges(F, n_vertices=len(V))])
        assert rim.size == 6 * nr
        np.testing.assert_allclose(np.hypot(V[rim, 0], V[rim, 1]), 2.0, rtol=1e-14)


def test_uv_sphere_vertices_on_the_sphere_and_poles():
    V, F = ddg.uv_sphere(radius=1.5, n_lat=6, n_lon=10)
    np.testing.assert_allclose(np.linalg.norm(V, axis=1), 1.5, rtol=1e-14)
    assert np.isin([[0, 0, 1.5]], V).all() and np.isin([[0, 0, -1.5]], V).all()
    # every pole has valence n_lon
    deg = np.bincount(ddg.edges(F, n_vertices=len(V)).ravel(), minlength=len(V))
    assert sorted(deg)[-2:] == [10, 10]


def _circumcurvature(P):
    # 1 / circumradius of consecutive triples: 4 area / (|a| |b| |c|)
    a, b = P[1:-1] - P[:-2], P[2:] - P[1:-1]
    c = P[2:] - P[:-2]
    area2 = np.linalg.norm(np.cross(a, b), axis=1)
    return (
        2
        * area2
        / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1) * np.linalg.norm(c, axis=1))
    )


@pytest.mark.parametrize("r, c", [(2.0, 0.3), (1.0, -0.5), (0.5, 1.0)])
def test_helix_curvature_closed_form(r, c):
    # the circle through three nearby samples converges to the osculating circle
    # (error O(h^2)); equally spaced samples of a helix all give the same value
    P = ddg.helix(2001, radius=r, pitch=c, turns=1.0)
    kappa = _circumcurvature(P)
    np.testing.assert_allclose(kappa, r / (r * r + c * c), rtol=1e-5)
    # handedness: consecutive binormals turn about the tangent with the sign of c
    B0 = np.cross(P[1] - P[0], P[2] - P[1])
    B1 = np.cross(P[2] - P[1], P[3] - P[2])
    assert np.sign(np.cross(B0, B1) @ (P[2] - P[1])) == np.sign(c)


def test_ellipse_curvature_closed_form():
    a, b, k = 3.0, 1.0, 4000
    P = ddg.ellipse(k, a, b)
    Pc = np.hstack([np.vstack([P[-1:], P, P[:1]]), np.zeros((k + 2, 1))])  # closed: wrap
    t = 2 * np.pi * np.arange(k) / k
    exact = a * b / (a * a * np.sin(t) ** 2 + b * b * np.cos(t) ** 2) ** 1.5
    np.testing.assert_allclose(_circumcurvature(Pc), exact, rtol=1e-4)


def test_trefoil_is_knotted_by_fary_milnor():
    # total curvature of a closed polygon = sum of its exterior angles; a knotted
    # polygon has more than 4 pi (Milnor), and the inscribed polygon's total is at
    # most the smooth curve's
    P = ddg.trefoil(400)
    e = np.roll(P, -1, axis=0) - P
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    turn = np.arccos(np.clip(np.einsum("ij,ij->i", e, np.roll(e, -1, axis=0)), -1, 1))
    assert 4 * np.pi < turn.sum() < 6 * np.pi
