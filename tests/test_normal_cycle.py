"""Tests for ddgkit.curvature.normal_cycle (SCOPE K2): normal-cycle curvature measures."""

import numpy as np
import pytest
from _surfaces import dots, jittered_sphere, torus_truth

import ddgkit as ddg
from ddgkit.curvature.jets import CurvatureEstimate
from ddgkit.curvature.normal_cycle import normal_cycle_curvatures
from ddgkit.errors import MeshError, NonManifoldError, ParameterError


def clipped_length_oracle(V, E, p, r):
    # plain loop over the edges of a small mesh: |e ∩ B(p, r)| by dense sampling
    t = np.linspace(0, 1, 20001)
    out = []
    for i, j in E:
        X = V[i] + t[:, None] * (V[j] - V[i])
        inside = np.linalg.norm(X - p, axis=1) < r
        out.append(inside.mean() * np.linalg.norm(V[j] - V[i]))
    return np.array(out)


# -- closed forms ------------------------------------------------------------------------


@pytest.mark.parametrize("R", [0.5, 1.0, 3.0])
@pytest.mark.parametrize("weight", ["smooth", "ball"])
def test_sphere_sign_and_values(R, weight):
    V, F = ddg.icosphere(radius=R, subdivisions=4)
    c = normal_cycle_curvatures(V, F, weight=weight)
    assert isinstance(c, CurvatureEstimate)
    # measured (default radius): smooth 7.0e-3 (H) and 1.4e-2 (K); ball 1.5e-2 and 2.9e-2
    tol = {"smooth": 1e-2, "ball": 2e-2}[weight]
    np.testing.assert_allclose(c.mean * R, 1.0, atol=tol)        # H = +1/R, outward
    np.testing.assert_allclose(c.gaussian * R * R, 1.0, atol=2 * tol)
    assert np.all(c.k1 >= c.k2)
    c2 = normal_cycle_curvatures(V, F[:, ::-1], weight=weight)
    np.testing.assert_allclose(c2.mean, -c.mean, atol=1e-12)
    np.testing.assert_allclose(c2.gaussian, c.gaussian, atol=1e-12)


def test_ball_tensor_by_hand():
    # one vertex, explicit radius: the tensor of the clipped edges against a loop oracle
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=8)
    r = 0.9
    p = V[5]
    t = ddg.edge_topology(F, n_vertices=len(V))
    beta = ddg.bending_angles(V, F)
    L = clipped_length_oracle(V, t.E, p, r)
    D = V[t.E[:, 1]] - V[t.E[:, 0]]
    ehat = D / np.linalg.norm(D, axis=1, keepdims=True)
    T = np.einsum("e,ei,ej->ij", beta * L, ehat, ehat)
    Af = ddg.face_areas(V, F)
    Ae = np.bincount(t.FE.ravel(), weights=np.repeat(Af / 3, 3), minlength=len(t.E))
    area = np.sum(Ae * L / np.linalg.norm(D, axis=1))
    N = ddg.vertex_normals(V, F)[5]
    P = np.eye(3) - np.outer(N, N)
    lam = np.sort(np.linalg.eigvalsh(P @ (T / area) @ P))      # 0 (normal) and k2, k1
    c = normal_cycle_curvatures(V, F, radius=r, weight="ball")
    # the ball here is connected through the vertices inside: every edge of the torus
    # near p is reached, so the sums agree with the oracle (to its sampling error)
    k = sorted([c.k2[5], c.k1[5]])
    small = np.argmin(np.abs(lam))
    lam = np.delete(lam, small)
    np.testing.assert_allclose(k, lam, rtol=2e-3)


def test_cylinder_values_and_swapped_directions():
    r = 0.5
    V, F = ddg.cylinder(radius=r, height=2.0, n_around=64, n_height=33)
    inner = (V[:, 2] > 0.5) & (V[:, 2] < 1.5)
    for weight, tol in (("smooth", 2e-3), ("ball", 2e-2)):     # measured 1.1e-3, 1.5e-2
        c = normal_cycle_curvatures(V, F, weight=weight)
        np.testing.assert_allclose(c.k1[inner], 1 / r, rtol=tol)
        np.testing.assert_allclose(c.k2[inner], 0.0, atol=1e-9)
        around = np.stack([-V[:, 1], V[:, 0], 0 * V[:, 0]], 1) / r
        # the edges that bend run along the axis: the tensor's big eigenvector is the
        # axis, and the maximum curvature belongs to the direction across it
        assert np.all(np.abs(dots(c.dir1[inner], around[inner])) > 1 - 1e-9)
        assert np.all(np.abs(c.dir2[inner, 2]) > 1 - 1e-9)


def test_frame_is_orthonormal_and_tangent():
    V, F, *_ = torus_truth(2.0, 0.7, 48, 24)
    c = normal_cycle_curvatures(V, F)
    N = ddg.vertex_normals(V, F)
    for d in (c.dir1, c.dir2):
        np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-13)
        np.testing.assert_allclose(dots(d, N), 0.0, atol=1e-13)
    np.testing.assert_allclose(np.cross(c.dir1, c.dir2), N, atol=1e-13)


def test_plane_is_flat():
    V, F = ddg.disk(1.0, n_rings=8, jitter=0.3, seed=1)
    c = normal_cycle_curvatures(V, F)
    for x in c[:2] + c[4:]:
        np.testing.assert_array_equal(x, 0.0)


def test_torus_every_vertex():
    R, r = 2.0, 0.7
    errs = []
    for nu, nv in ((48, 24), (96, 48), (192, 96)):
        V, F, k1, k2, t_tube, _ = torus_truth(R, r, nu, nv)
        c = normal_cycle_curvatures(V, F)
        errs.append(max(np.abs(c.k1 - k1).max(), np.abs(c.k2 - k2).max(),
                        np.abs(c.gaussian - k1 * k2).max()))
        assert np.degrees(np.arccos(np.abs(dots(c.dir1, t_tube)).min())) < 0.5
    # measured 0.133, 0.065, 0.032 (orders 1.04, 1.04) on this regular grid: first order,
    # the averaging error O(r^2) = O(h) of the default radius
    assert errs[0] < 0.15
    assert np.all(np.log2(np.array(errs[:-1]) / np.array(errs[1:])) > 0.9)


def test_rigid_motion_and_scaling():
    V, F, *_ = torus_truth(2.0, 0.7, 32, 16)
    rng = np.random.default_rng(3)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    s = 3.7
    c0 = normal_cycle_curvatures(V, F)
    c1 = normal_cycle_curvatures(s * V @ Q.T + rng.normal(size=3) * 10, F)
    np.testing.assert_allclose(c1.k1 * s, c0.k1, atol=1e-9)
    np.testing.assert_allclose(c1.k2 * s, c0.k2, atol=1e-9)
    ok = c0.k1 - c0.k2 > 1e-3
    np.testing.assert_allclose(np.abs(dots(c1.dir1, c0.dir1 @ Q.T))[ok], 1.0, atol=1e-8)
    # an explicit radius scales with the mesh too
    c2 = normal_cycle_curvatures(V, F, radius=0.5)
    c3 = normal_cycle_curvatures(s * V @ Q.T, F, radius=0.5 * s)
    np.testing.assert_allclose(c3.k1 * s, c2.k1, atol=1e-9)


def test_default_converges_on_jittered_spheres():
    # default r = 0.7 sqrt(h_v s): measured Linf 9.9e-2, 3.6e-2, 1.6e-2 (orders 1.5, 1.2) at
    # subdivisions 3 to 5; r = 3 h stays at 4.5e-2, 3.1e-2, 3.0e-2
    errs, errs_3h = [], []
    for sub in (3, 4, 5):
        V, F, h = jittered_sphere(sub, seed=sub)
        c = normal_cycle_curvatures(V, F)
        errs.append(max(np.abs(c.k1 - 1).max(), np.abs(c.k2 - 1).max()))
        c = normal_cycle_curvatures(V, F, radius=3 * h)
        errs_3h.append(max(np.abs(c.k1 - 1).max(), np.abs(c.k2 - 1).max()))
    p = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(p > 1.0), (errs, p)
    assert errs[-1] < 0.02
    assert errs_3h[-1] > 0.8 * errs_3h[-2] > 0.02      # the fixed multiple of h levels off


def test_default_radius_is_sqrt_of_h_times_s():
    # icosahedron: every edge has the same length h, so every vertex has r = 0.7 sqrt(h s),
    # s = sqrt(A / 4 pi); the default must equal that explicit radius, at any scale
    for scale in (1.0, 0.01, 250.0):
        V, F = ddg.icosphere(scale, 0)
        h = np.linalg.norm(V[F[0, 0]] - V[F[0, 1]])
        s = np.sqrt(ddg.face_areas(V, F).sum() / (4 * np.pi))
        c0 = normal_cycle_curvatures(V, F)
        c1 = normal_cycle_curvatures(V, F, radius=0.7 * np.sqrt(h * s))
        np.testing.assert_allclose(c0.k1, c1.k1, rtol=1e-12)
        np.testing.assert_allclose(c0.k2, c1.k2, rtol=1e-12)


def test_taper_does_nothing_on_closed_meshes():
    V, F, h = jittered_sphere(3, seed=1)
    a = normal_cycle_curvatures(V, F)
    b = normal_cycle_curvatures(V, F, boundary="cut")
    np.testing.assert_array_equal(a.k1, b.k1)
    np.testing.assert_array_equal(a.k2, b.k2)


def test_taper_makes_the_cylinder_converge_to_the_boundary():
    # the jittered cylinder of ddgkit verify, errors at every non-boundary vertex (as the cotan
    # rows): measured Linf 6.0e-2, 2.7e-2, 1.1e-2 at levels 2 to 4 (orders 1.2, 1.3); with the
    # ball only cut by the boundary the first interior row keeps 2-3 %: 3.5e-2, 2.9e-2, 2.9e-2
    from ddgkit.verify import convergence_study

    s = convergence_study("principal_normal_cycle", surface="cylinder", family="jittered",
                          levels=(2, 3, 4))
    assert np.all(s.orders_linf > 1.0) and np.all(s.orders_l2 > 1.2), s
    assert s.linf[-1] < 0.015
    import importlib

    verify_mod = importlib.import_module("ddgkit.verify")
    cut = []
    for lv in (2, 3, 4):
        cyl = verify_mod._cylinder("jittered", lv)
        c = normal_cycle_curvatures(cyl.V, cyl.F, boundary="cut")
        i = cyl.interior
        cut.append(max(np.abs(c.k1[i] - 1).max(), np.abs(c.k2[i]).max()))
    assert cut[-1] > 0.8 * cut[-2] > 0.02, cut


# -- bad input and fallbacks ---------------------------------------------------------------


def test_isolated_vertex_and_boundary_never_nan():
    V, F = ddg.grid(6, 6)
    V = np.vstack([V, [[10.0, 10.0, 10.0]]])
    V[:-1, 2] = 0.3 * V[:-1, 0] ** 2
    for weight in ("smooth", "ball"):
        for radius in (None, 1e-3, 0.3, 100.0):
            c = normal_cycle_curvatures(V, F, radius=radius, weight=weight)
            for x in c:
                assert np.all(np.isfinite(x))
            assert c.k1[-1] == c.k2[-1] == 0.0


def test_no_faces():
    c = normal_cycle_curvatures(np.zeros((3, 3)), np.zeros((0, 3), dtype=int))
    assert all(np.all(x == 0) for x in c)


@pytest.mark.parametrize("kw", [{"radius": 0.0}, {"radius": -1.0}, {"radius": np.nan},
                                {"weight": "gauss"}])
def test_bad_parameters(kw):
    V, F = ddg.icosphere(subdivisions=1)
    with pytest.raises(ParameterError):
        normal_cycle_curvatures(V, F, **kw)


def test_bad_mesh_names_the_element():
    with pytest.raises(MeshError, match="face 1"):
        normal_cycle_curvatures(np.eye(3), [[0, 1, 2], [0, 1, 7]])
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0, -1, 0]])
    with pytest.raises(NonManifoldError, match="edge"):
        normal_cycle_curvatures(V, [[0, 1, 2], [0, 1, 3], [0, 1, 4]])


@pytest.mark.crosscheck
def test_crosscheck_libigl_on_a_torus():
    igl = pytest.importorskip("igl")
    V, F, k1, k2, t_tube, _ = torus_truth(2.0, 0.7, 96, 48)
    pd1, pd2, pv1, pv2, _bad = igl.principal_curvature(V, F)
    c = normal_cycle_curvatures(V, F)
    e_igl = max(np.abs(pv1 - k1).max(), np.abs(pv2 - k2).max())
    e_nc = max(np.abs(c.k1 - k1).max(), np.abs(c.k2 - k2).max())
    # measured: ours 0.037, libigl's (5-ring quadric) 0.14
    assert e_nc < 0.045 and e_igl < 0.15
    np.testing.assert_allclose(c.k1, pv1, atol=e_igl + e_nc)
    np.testing.assert_allclose(c.k2, pv2, atol=e_igl + e_nc)
    assert np.abs(dots(c.dir1, pd1)).min() > 0.99


# -- K3: the verification lab's rows ----------------------------------------------------------


def test_verify_rows():
    from ddgkit.verify import convergence_study

    # the default: first order in L2 and Linf on the jittered sphere and ellipsoid
    # (measured H on the sphere 1.12, 1.17 / 0.94, 1.23; k1, k2 on the ellipsoid
    # 1.09, 1.07 / 0.71, 1.19)
    s = convergence_study("H_normal_cycle", surface="sphere", family="jittered",
                          levels=(3, 4, 5))
    assert np.all(s.orders_l2 > 1.0) and np.all(s.orders_linf > 0.85), s
    s = convergence_study("principal_normal_cycle", surface="ellipsoid", family="jittered",
                          levels=(3, 4, 5))
    assert np.all(s.orders_l2 > 0.9) and s.orders_linf[-1] > 0.9, s
    # r = 3 h: levels off on the jittered sphere (measured L2 8.7e-3, 4.4e-3, 3.6e-3)
    s = convergence_study("H_normal_cycle_3h", surface="sphere", family="jittered",
                          levels=(4, 5, 6))
    assert s.l2[-1] > 0.5 * s.l2[-2] and s.l2[-1] < 5e-3


@pytest.mark.crosscheck
def test_verify_igl_rows():
    pytest.importorskip("igl")
    from ddgkit.verify import convergence_study

    s = convergence_study("principal_igl", surface="sphere", family="jittered", levels=(2, 3, 4))
    assert np.all(s.orders_l2 > 1.8)


@pytest.mark.parametrize("s", [1e-150, 1e-20, 1e20, 1e150, 1e300, 1e308])
def test_extreme_scales_give_the_scaled_result(s):
    V, F = ddg.icosphere(1.0, 2)
    V = V * np.array([1.0, 0.8, 1.3])
    c0 = normal_cycle_curvatures(V, F)
    c = normal_cycle_curvatures(V * s, F)
    np.testing.assert_allclose(c.k1 * s, c0.k1, rtol=1e-12)
    np.testing.assert_allclose(c.k2 * s, c0.k2, rtol=1e-12)


def test_unrepresentable_gaussian_curvature_raises():
    V, F = ddg.icosphere(1.0, 2)
    with pytest.raises(MeshError, match="overflow"):
        normal_cycle_curvatures(V * 1e-300, F)        # K ~ 1e600
