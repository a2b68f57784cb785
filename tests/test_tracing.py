"""Geodesic tracing: straightest geodesics, the exponential map (SCOPE V3)."""

from __future__ import annotations

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import MeshError, ParameterError
from ddgkit.shapes import grid, icosphere


def polyline_length(P):
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())


def test_straight_line_on_a_flat_grid():
    V, F = grid(11, 11, jitter=0.2)
    tr = ddg.GeodesicTracer(V, F)
    f = 57
    b = np.array([0.2, 0.3, 0.5])
    x = b @ V[F[f]]
    d = np.array([0.25, 0.1, 0.0])
    t = tr.trace(f, d, barycentric=b)
    np.testing.assert_allclose(t.end_point, x + d, atol=1e-12)
    assert not t.hit_boundary and t.length == pytest.approx(np.linalg.norm(d), rel=1e-14)
    # every point on the segment, and the barycentric points reproduce the points
    s = (t.points - x) @ d / (d @ d)
    np.testing.assert_allclose(t.points, x + s[:, None] * d, atol=1e-12)
    np.testing.assert_allclose(np.einsum("ki,kij->kj", t.barycentric, V[F[t.faces]]),
                               t.points, atol=1e-15)
    assert np.all(np.diff(s) >= -1e-15) and len(t.points) > 3
    np.testing.assert_allclose(t.end_barycentric @ V[F[t.end_face]], t.end_point, atol=1e-15)


def test_stops_at_the_boundary():
    V, F = grid(11, 11)
    t = ddg.trace_geodesic(V, F, 0, [2.0, 0.5, 0.0], barycentric=[1, 0, 0])
    assert t.hit_boundary
    # the line y = x / 4 from the origin leaves the unit square at x = 1
    np.testing.assert_allclose(t.end_point, [1.0, 0.25, 0.0], atol=1e-12)
    assert t.length == pytest.approx(np.hypot(1.0, 0.25), rel=1e-12)


@pytest.mark.parametrize("angle", [0.0, 0.7, 2.0, 4.5])
def test_great_circles_on_the_sphere(angle):
    V, F = icosphere(radius=1.0, subdivisions=4)
    tr = ddg.GeodesicTracer(V, F)
    B = tr.bases
    u = np.cos(angle) * B.e1[0] + np.sin(angle) * B.e2[0]
    for d in (0.5, 1.5, 3.0):
        t = tr.trace(0, d * u)
        exact = np.cos(d) * V[0] + np.sin(d) * u
        # the polyhedral geodesic stays within the discretisation error of the circle
        assert np.linalg.norm(t.end_point - exact) < 5e-3 * max(d, 1)
        assert polyline_length(t.points) == pytest.approx(d, rel=1e-12)  # straight per face
        # and on the plane of the great circle (to the mesh's distance from the sphere)
        nrm = np.cross(V[0], u)
        assert np.abs(t.points @ nrm).max() < 6e-3 * max(d, 1)  # 0.0148 at d = 3


def test_error_decreases_under_refinement():
    err = []
    for k in (2, 3, 4):
        V, F = icosphere(radius=1.0, subdivisions=k)
        tr = ddg.GeodesicTracer(V, F)
        u = tr.bases.e1[0]
        t = tr.trace(0, 2.0 * u)
        err.append(np.linalg.norm(t.end_point - (np.cos(2.0) * V[0] + np.sin(2.0) * u)))
    assert err[0] > err[1] > err[2] and err[2] < 3e-3


def test_complex_direction_uses_the_tangent_basis():
    V, F = grid(11, 11)
    tr = ddg.GeodesicTracer(V, F)
    c = 60  # the centre
    B = tr.bases
    for z in (0.3 + 0j, 0.2j, 0.25 * np.exp(2.5j)):
        t = tr.trace(c, z)
        want = V[c] + z.real * B.e1[c] + z.imag * B.e2[c]
        np.testing.assert_allclose(t.end_point, want, atol=1e-12)
        t3 = tr.trace(c, z.real * B.e1[c] + z.imag * B.e2[c])
        np.testing.assert_allclose(t3.end_point, want, atol=1e-12)


def test_rigid_motion_moves_the_path():
    V, F = ddg.load_spot()
    rng = np.random.default_rng(4)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    V2 = 2.0 * V @ Q.T + [1.0, -2.0, 0.5]
    f = 1000
    P = V[F[f]]
    d = (P[1] - P[0]) * 3.0
    a = ddg.trace_geodesic(V, F, f, d, barycentric=[0.3, 0.3, 0.4])
    b = ddg.trace_geodesic(V2, F, f, 2.0 * d @ Q.T, barycentric=[0.3, 0.3, 0.4])
    np.testing.assert_array_equal(a.faces, b.faces)
    np.testing.assert_allclose(b.points, 2.0 * a.points @ Q.T + [1.0, -2.0, 0.5], atol=1e-9)


@pytest.mark.crosscheck
def test_matches_potpourri3d_geodesic_tracer():
    pp3d = pytest.importorskip("potpourri3d")
    V, F = ddg.load_spot()
    ours, theirs = ddg.GeodesicTracer(V, F), pp3d.GeodesicTracer(V, F)
    rng = np.random.default_rng(0)
    for f in rng.integers(0, len(F), 20):
        b = rng.dirichlet([1, 1, 1])
        P = V[F[f]]
        n = np.cross(P[1] - P[0], P[2] - P[0])
        n /= np.linalg.norm(n)
        d = rng.normal(size=3)
        d -= (d @ n) * n
        d *= rng.uniform(0.1, 1.0) / np.linalg.norm(d)
        a = ours.trace(int(f), d, barycentric=b)
        p = theirs.trace_geodesic_from_face(int(f), b, d)
        assert a.points.shape == p.shape
        np.testing.assert_allclose(a.points, p, atol=1e-9)  # measured <= 7e-13


def test_errors_name_the_culprit():
    V, F = grid(5, 5)
    tr = ddg.GeodesicTracer(V, F)
    with pytest.raises(ParameterError, match="`start` holds vertex 25, outside"):
        tr.trace(25, 1j)
    with pytest.raises(ParameterError, match="`start` holds face 32, outside"):
        tr.trace(32, [1.0, 0, 0], barycentric=[1, 0, 0])
    with pytest.raises(ParameterError, match="`barycentric` must be 3 non-negative"):
        tr.trace(3, [1.0, 0, 0], barycentric=[0.5, 0.6, -0.1])
    with pytest.raises(ParameterError, match="not in the plane of face 3"):
        tr.trace(3, [1.0, 0, 1.0], barycentric=[1, 0, 0])
    with pytest.raises(ParameterError, match="points out of the surface at boundary vertex 0"):
        tr.trace(0, -1j)
    with pytest.raises(ParameterError, match=r"`direction` .* not tangent"):
        tr.trace(12, [0.0, 0.0, 1.0])
    with pytest.raises(ParameterError, match="`direction` must be a complex number"):
        tr.trace(12, [1.0, 0.0])
    with pytest.raises(MeshError):
        ddg.trace_geodesic(V, [[0, 1, 99]], 0, 1j)
