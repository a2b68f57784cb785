"""Tests for ddgkit.curvature.jets (SCOPE K1): osculating jets."""

import numpy as np
import pytest
from _surfaces import dots, jittered_sphere, torus_truth

import ddgkit as ddg
from ddgkit.curvature.jets import CurvatureEstimate, jet_curvatures
from ddgkit.errors import MeshError, ParameterError

# -- closed forms ------------------------------------------------------------------------


@pytest.mark.parametrize("R", [0.5, 1.0, 3.0])
@pytest.mark.parametrize("degree", [2, 3, 4])
def test_sphere_sign_and_values(R, degree):
    V, F = ddg.icosphere(radius=R, subdivisions=4)
    c = jet_curvatures(V, F, degree=degree)
    assert isinstance(c, CurvatureEstimate)
    tol = {2: 8e-3, 3: 8e-3, 4: 4e-4}[degree]       # measured 7.6e-3, 7.6e-3, 2.9e-4
    np.testing.assert_allclose(c.mean * R, 1.0, atol=tol)        # H = +1/R, outward
    np.testing.assert_allclose(c.gaussian * R * R, 1.0, atol=2 * tol)
    assert np.all(c.k1 >= c.k2)
    np.testing.assert_allclose(0.5 * (c.k1 + c.k2), c.mean, rtol=1e-13)
    np.testing.assert_allclose(c.k1 * c.k2, c.gaussian, rtol=1e-12)
    # flipped orientation flips the sign of H, not of K
    c2 = jet_curvatures(V, F[:, ::-1], degree=degree)
    np.testing.assert_allclose(c2.mean, -c.mean, atol=1e-12)
    np.testing.assert_allclose(c2.gaussian, c.gaussian, atol=1e-12)


def test_matches_the_cotan_sign_convention():
    V, F = ddg.icosphere(radius=2.0, subdivisions=4)
    H = ddg.mean_curvature(V, F)
    c = jet_curvatures(V, F)
    assert np.all(np.sign(H) == np.sign(c.mean))
    np.testing.assert_allclose(c.mean, H, rtol=1e-2)


def test_cylinder_values_and_directions():
    r = 0.5
    V, F = ddg.cylinder(radius=r, height=2.0, n_around=64, n_height=33)
    inner = (V[:, 2] > 0.3) & (V[:, 2] < 1.7)
    for degree, tol in ((3, 1.2e-2), (4, 6e-4)):   # measured 1.1e-2, 4.6e-4
        c = jet_curvatures(V, F, degree=degree)
        np.testing.assert_allclose(c.k1[inner], 1 / r, rtol=tol)
        np.testing.assert_allclose(c.k2[inner], 0.0, atol=tol)
        np.testing.assert_allclose(c.gaussian[inner], 0.0, atol=tol / r)
        around = np.stack([-V[:, 1], V[:, 0], 0 * V[:, 0]], 1) / r
        assert np.all(np.abs(dots(c.dir1[inner], around[inner])) > 1 - 1e-6)
        assert np.all(np.abs(c.dir2[inner, 2]) > 1 - 1e-6)        # along the axis


def test_frame_is_orthonormal_and_outward():
    V, F, *_ = torus_truth(2.0, 0.7, 48, 24)
    c = jet_curvatures(V, F)
    for d in (c.dir1, c.dir2):
        np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-13)
    np.testing.assert_allclose(dots(c.dir1, c.dir2), 0.0, atol=1e-13)
    N = np.cross(c.dir1, c.dir2)
    assert dots(N, ddg.vertex_normals(V, F)).min() > 0.999


def test_plane_is_flat():
    V, F = ddg.disk(1.0, n_rings=8, jitter=0.3, seed=1)
    rng = np.random.default_rng(0)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    V = V @ Q.T + np.array([3.0, -1.0, 2.0])
    c = jet_curvatures(V, F, degree=4)
    for x in (c.k1, c.k2, c.mean, c.gaussian):
        np.testing.assert_allclose(x, 0.0, atol=1e-9)


@pytest.mark.parametrize("degree", [3, 4])
def test_torus_every_vertex(degree):
    R, r = 2.0, 0.7
    errs = []
    for nu, nv in ((48, 24), (96, 48)):
        V, F, k1, k2, t_tube, _ = torus_truth(R, r, nu, nv)
        c = jet_curvatures(V, F, degree=degree)
        K = k1 * k2
        H = 0.5 * (k1 + k2)
        errs.append(max(np.abs(c.k1 - k1).max(), np.abs(c.k2 - k2).max(),
                        np.abs(c.mean - H).max(), np.abs(c.gaussian - K).max()))
        # dir1 (k1 = 1/r) runs around the tube (measured 0.69 and 0.21 degrees at
        # degree 3, 1.8 and 0.17 at degree 4)
        assert np.degrees(np.arccos(np.abs(dots(c.dir1, t_tube)).min())) < 2.0
    # measured: degree 3 0.124, 0.030; degree 4 0.050, 2.6e-3
    assert errs[0] < {3: 0.13, 4: 0.055}[degree]
    order = np.log2(errs[0] / errs[1])
    assert order > {3: 1.8, 4: 3.5}[degree]


def test_rigid_motion_and_scaling():
    V, F, *_ = torus_truth(2.0, 0.7, 32, 16)
    rng = np.random.default_rng(3)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    s = 3.7
    c0 = jet_curvatures(V, F)
    c1 = jet_curvatures(s * V @ Q.T + rng.normal(size=3) * 10, F)
    np.testing.assert_allclose(c1.k1 * s, c0.k1, atol=1e-9)
    np.testing.assert_allclose(c1.k2 * s, c0.k2, atol=1e-9)
    np.testing.assert_allclose(c1.gaussian * s * s, c0.gaussian, atol=1e-9)
    ok = c0.k1 - c0.k2 > 1e-3  # directions are defined away from umbilics
    np.testing.assert_allclose(np.abs(dots(c1.dir1, c0.dir1 @ Q.T))[ok], 1.0, atol=1e-8)


@pytest.mark.parametrize("degree,order", [(2, 1.7), (3, 1.7), (4, 3.3)])
def test_converges_on_jittered_spheres(degree, order):
    # measured Linf errors: degree 2 and 3 about 3.7e-2, 9.5e-3, 2.5e-3 (order 2),
    # degree 4 6.7e-3, 4.5e-4, 3.3e-5 (order 4), at subdivisions 3, 4, 5
    errs = []
    for sub in (3, 4, 5):
        V, F, _ = jittered_sphere(sub, seed=sub)
        c = jet_curvatures(V, F, degree=degree)
        errs.append(max(np.abs(c.k1 - 1).max(), np.abs(c.k2 - 1).max()))
    p = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(p > order), (errs, p)


# -- bad input and fallbacks ---------------------------------------------------------------


def test_isolated_vertex_and_boundary_corners_never_nan():
    V, F = ddg.grid(6, 6)
    V = np.vstack([V, [[10.0, 10.0, 10.0]]])          # an isolated vertex
    V[:-1, 2] = 0.3 * V[:-1, 0] - 0.2 * V[:-1, 1]      # a tilted plane
    for degree in (2, 3, 4):
        c = jet_curvatures(V, F, degree=degree)
        for x in c:
            assert np.all(np.isfinite(x))
        assert c.k1[-1] == c.k2[-1] == 0.0
        # every grid vertex, corners (3 or 4 points in the 1-ring) included, is flat
        for x in (c.k1, c.k2, c.mean, c.gaussian):
            np.testing.assert_allclose(x[:-1], 0.0, atol=1e-9)
    V[:-1, 2] = 0.3 * V[:-1, 0] ** 2                    # a parabolic sheet
    c = jet_curvatures(V, F)
    for x in c:
        assert np.all(np.isfinite(x))
    exact = 0.6 / (1 + 0.36 * V[:-1, 0] ** 2) ** 1.5      # curvature of the parabola
    kmax = np.maximum(abs(c.k1), abs(c.k2))[:-1]
    assert np.abs(kmax - exact).max() < 0.05 and np.abs(c.gaussian[:-1]).max() < 1e-2


def test_tiny_components_fall_back_to_zero():
    # a lone triangle has 3 points: no degree-2 fit is possible anywhere
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5], [6, 5, 5], [5, 6, 5.5],
                  [6, 6, 5.2]])
    F = np.array([[0, 1, 2], [3, 4, 5], [4, 6, 5]])
    c = jet_curvatures(V, F)
    for x in c:
        assert np.all(np.isfinite(x))
    np.testing.assert_array_equal(c.k1, 0.0)
    np.testing.assert_array_equal(c.gaussian, 0.0)


def test_small_mesh_lowers_the_degree():
    # an icosahedron: 11 points in every 2-ring (12 in the 3- and 4-rings), fewer
    # than a degree-4 (23) or degree-3 (15) fit asks for, so degree 4 falls back to
    # degree 2 over the 2-ring
    V, F = ddg.icosphere(subdivisions=0)
    c4 = jet_curvatures(V, F, degree=4, rings=2)
    c2 = jet_curvatures(V, F, degree=2, rings=2)
    np.testing.assert_allclose(c4.k1, c2.k1, rtol=1e-12)
    assert np.all(np.isfinite(c4.k1)) and np.all(c4.mean > 0)


@pytest.mark.parametrize("kw", [{"degree": 1}, {"degree": 5}, {"degree": 2.5}, {"rings": 0}])
def test_bad_parameters(kw):
    V, F = ddg.icosphere(subdivisions=1)
    with pytest.raises(ParameterError):
        jet_curvatures(V, F, **kw)


def test_bad_mesh_names_the_face():
    with pytest.raises(MeshError, match="face 1"):
        jet_curvatures(np.eye(3), [[0, 1, 2], [0, 1, 7]])


# -- peer ------------------------------------------------------------------------------


@pytest.mark.crosscheck
def test_crosscheck_libigl_quadric_fit():
    igl = pytest.importorskip("igl")
    R, r = 2.0, 0.7
    V, F, k1, k2, *_ = torus_truth(R, r, 96, 48)
    pd1, pd2, pv1, pv2, _bad = igl.principal_curvature(V, F, radius=2)
    c = jet_curvatures(V, F, degree=2, rings=2)
    # the same estimator family (a quadric over the 2-ring): both near the truth, and
    # libigl's max/min curvatures (its sign: positive on the convex side too) agree
    e_igl = np.abs(pv1 - k1).max()
    e_jet = np.abs(c.k1 - k1).max()
    assert e_jet < 5e-2 and e_igl < 5e-2
    np.testing.assert_allclose(c.k1, pv1, atol=e_igl + e_jet)
    np.testing.assert_allclose(c.k2, pv2, atol=np.abs(pv2 - k2).max() + np.abs(c.k2 - k2).max())
    assert np.abs(dots(c.dir1, pd1)).min() > 0.99


# -- K4: the method= of the curvature functions --------------------------------------------


@pytest.mark.parametrize("method", ["jet", "normal_cycle"])
def test_method_routes_return_the_estimators(method):
    from ddgkit.curvature.normal_cycle import normal_cycle_curvatures

    V, F, *_ = torus_truth(2.0, 0.7, 32, 16)
    c = (jet_curvatures if method == "jet" else normal_cycle_curvatures)(V, F)
    pc = ddg.principal_curvatures(V, F, method=method)
    for a, b in zip(pc, (c.k1, c.k2, c.dir1, c.dir2), strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(ddg.mean_curvature(V, F, method=method), c.mean)
    np.testing.assert_array_equal(ddg.gaussian_curvature(V, F, method=method), c.gaussian)
    # and the Mesh view's functions take a mesh object too
    m = ddg.Mesh(V, F)
    np.testing.assert_array_equal(ddg.mean_curvature(m, method=method), c.mean)


def test_default_methods_unchanged():
    V, F, *_ = torus_truth(2.0, 0.7, 32, 16)
    np.testing.assert_array_equal(ddg.mean_curvature(V, F), ddg.mean_curvature(V, F,
                                                                                method="cotan"))
    np.testing.assert_array_equal(ddg.gaussian_curvature(V, F),
                                  ddg.gaussian_curvature(V, F, method="angle_defect"))
    a = ddg.principal_curvatures(V, F)
    b = ddg.principal_curvatures(V, F, method="mean_gaussian")
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("fn", ["mean_curvature", "gaussian_curvature", "principal_curvatures"])
def test_unknown_method_names_the_parameter(fn):
    V, F = ddg.icosphere(subdivisions=1)
    with pytest.raises(ParameterError, match="method"):
        getattr(ddg, fn)(V, F, method="quadric")


# -- K3: the verification lab's rows ----------------------------------------------------------


@pytest.mark.parametrize("quantity,surface,family,levels,order", [
    ("principal_jet", "sphere", "jittered", (2, 3, 4), 1.8),
    ("K_jet", "cylinder", "jittered", (1, 2, 3), 1.6),
    ("H_jet", "ellipsoid", "jittered", (2, 3, 4), 1.8),
    ("principal_jet4", "sphere", "regular", (2, 3, 4), 3.5),
    ("principal_directions_jet", "cylinder", "jittered", (1, 2, 3), 1.6),
])
def test_verify_rows_converge(quantity, surface, family, levels, order):
    from ddgkit.verify import convergence_study

    s = convergence_study(quantity, surface=surface, family=family, levels=levels)
    assert np.all(s.orders_l2 > order) and np.all(s.orders_linf > order), (s.l2, s.linf)


def test_verify_runs_the_k3_rows_beside_the_cotan_rows():
    from ddgkit.verify import DEFAULT_PLAN

    planned = {(q, s, f) for q, s, f, _ in DEFAULT_PLAN}
    for surface in ("sphere", "ellipsoid", "cylinder"):
        for method in ("jet", "normal_cycle", "igl"):
            assert (f"principal_{method}", surface, "jittered") in planned
    assert ("principal", "cylinder", "jittered") in planned


@pytest.mark.parametrize("s", [1e-150, 1e-20, 1e20, 1e150, 1e300, 1e308])
def test_extreme_scales_give_the_scaled_result(s):
    # fitted in a unit-size copy: no overflow in the powers of the coordinates
    V, F = ddg.icosphere(1.0, 2)
    V = V * np.array([1.0, 0.8, 1.3])
    c0 = jet_curvatures(V, F)
    c = jet_curvatures(V * s, F)
    np.testing.assert_allclose(c.k1 * s, c0.k1, rtol=1e-12)
    np.testing.assert_allclose(c.k2 * s, c0.k2, rtol=1e-12)
    np.testing.assert_allclose(np.abs(dots(c.dir1, c0.dir1)), 1.0, atol=1e-12)


def test_unrepresentable_gaussian_curvature_raises():
    V, F = ddg.icosphere(1.0, 2)
    with pytest.raises(MeshError, match="overflow"):
        jet_curvatures(V * 1e-300, F)        # K ~ 1e600


# -- the compiled fit against a plain loop (the oracle) ---------------------------------------


def _naive_jets(V, F, degree, rings):
    """Per-vertex np.linalg.lstsq over the k-ring, the Weingarten map by numpy.linalg.eig."""
    n = len(V)
    N = ddg.vertex_normals(V, F)
    E = ddg.edges(F, n_vertices=n)
    nbr = [{i} for i in range(n)]
    for a, b in E:
        nbr[a].add(b)
        nbr[b].add(a)
    ring = [set(x) for x in nbr]
    for _ in range(rings - 1):
        ring = [set().union(*(nbr[j] for j in r)) for r in ring]
    mons = [(i, s - i) for s in range(degree + 1) for i in range(s, -1, -1)]
    H, K = np.zeros(n), np.zeros(n)
    for i in range(n):
        nz = N[i]
        a = np.eye(3)[np.argmin(np.abs(nz))]
        u = np.cross(nz, a)
        u /= np.linalg.norm(u)
        v = np.cross(nz, u)
        D = V[sorted(ring[i])] - V[i]
        x, y, z = D @ u, D @ v, D @ nz
        M = np.stack([x**p * y**q for p, q in mons], 1)
        c = np.linalg.lstsq(M, z, rcond=None)[0]
        fx, fy, fxx, fxy, fyy = c[1], c[2], 2 * c[3], c[4], 2 * c[5]
        I1 = np.array([[1 + fx * fx, fx * fy], [fx * fy, 1 + fy * fy]])
        II = np.array([[fxx, fxy], [fxy, fyy]]) / np.sqrt(1 + fx * fx + fy * fy)
        S = -np.linalg.solve(I1, II)
        H[i], K[i] = 0.5 * np.trace(S), np.linalg.det(S)
    return H, K


@pytest.mark.parametrize("degree", [2, 3, 4])
def test_compiled_fit_matches_a_plain_loop(degree):
    V, F, *_ = torus_truth(2.0, 0.7, 24, 12)
    rng = np.random.default_rng(1)
    V = V + 0.01 * rng.normal(size=V.shape)             # irregular: no symmetric stencils
    rings = 2 if degree < 4 else 3
    H, K = _naive_jets(V, F, degree, rings)
    c = jet_curvatures(V, F, degree=degree, rings=rings)
    np.testing.assert_allclose(c.mean, H, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(c.gaussian, K, rtol=1e-8, atol=1e-8)


def test_verify_cli_plots_each_method_apart(tmp_path):
    from ddgkit.cli import main

    out = tmp_path / "v.md"
    assert main(["verify", "--quick", "--quantity", "principal_jet", "--quantity", "principal",
                 "--quantity", "K_normal_cycle", "-o", str(out)]) == 0
    text = out.read_text()
    assert "| principal_jet | cylinder | jittered |" in text
    assert "| principal | cylinder | jittered |" in text
    for group in ("curvature", "curvature_jet", "curvature_normal_cycle"):
        assert (tmp_path / f"v_convergence_{group}.png").exists()
    assert not (tmp_path / "v_convergence_curvature_igl.png").exists()


def test_report_shows_the_jets_beside_the_cotan_curvatures(tmp_path):
    from ddgkit.report import make_report

    V, F = ddg.icosphere(radius=2.0, subdivisions=3)
    rep = make_report(V, F, tmp_path, name="sphere r=2", n_eigen=2, width=200, height=90)
    names = {p.name for p in rep.files}
    for f in ("jet_gaussian_curvature", "jet_mean_curvature", "jet_k1", "jet_k2", "k1"):
        assert f"{f}.png" in names
    page = (tmp_path / "report.html").read_text()
    assert "Curvature from osculating jets" in page and 'src="jet_mean_curvature.png"' in page
    c = jet_curvatures(V, F)
    assert "jet_k1" in rep.fields and np.allclose(c.k1, 0.5, rtol=4e-2)   # measured 2.9e-2


# -- neighbourhoods by radius ---------------------------------------------------------------


def test_radius_neighbourhood_converges_like_the_rings():
    """radius = 2.5 h (a ball that shrinks with the mesh): second order at degree 3 on
    jittered spheres, as the 2-ring; a fixed radius levels off at its truncation error."""
    errs, fixed = [], []
    for sub in (4, 5, 6):
        V, F, h = jittered_sphere(sub, seed=sub)
        c = jet_curvatures(V, F, radius=2.5 * h)
        errs.append(max(np.abs(c.k1 - 1).max(), np.abs(c.k2 - 1).max()))
        f = jet_curvatures(V, F, radius=0.2)
        fixed.append(max(np.abs(f.k1 - 1).max(), np.abs(f.k2 - 1).max()))
    orders = np.log2(np.array(errs[:-1]) / errs[1:])
    assert (orders > 1.8).all(), (errs, orders)
    assert errs[-1] < 1e-3
    assert 5e-3 < fixed[-1] < 2e-2 and fixed[-1] > 0.8 * fixed[-2]  # no convergence


def test_radius_takes_only_the_sheet_connected_inside_the_ball():
    # two flat sheets 0.05 apart, not joined: a plain ball of radius 0.3 would mix them
    V1, F1 = ddg.grid(12, 12)
    V2 = V1 + [0.013, 0.021, 0.05]
    V, F = np.vstack([V1, V2]), np.vstack([F1, F1 + len(V1)])
    for degree in (2, 3, 4):
        c = jet_curvatures(V, F, degree=degree, radius=0.3)
        np.testing.assert_allclose(np.c_[c.k1, c.k2, c.mean, c.gaussian], 0.0, atol=1e-9)


def test_radius_scales_and_falls_back():
    V, F, h = jittered_sphere(4, seed=1)
    c = jet_curvatures(V, F, radius=2.5 * h)
    for s in (2.0**-400, 2.0**400):
        cs = jet_curvatures(V * s, F, radius=2.5 * h * s)
        np.testing.assert_allclose(cs.k1 * s, c.k1, rtol=1e-12)
        np.testing.assert_allclose(cs.gaussian * s * s, c.gaussian, rtol=1e-12)
    # a ball smaller than an edge holds the vertex alone, also 1.5 and 2.25 times
    # larger: no fit is possible, the documented fallback is 0 (never NaN)
    tiny = jet_curvatures(V, F, radius=0.05 * h)
    assert np.isfinite(tiny.k1).all() and (tiny.k1 == 0).all() and (tiny.gaussian == 0).all()
    # a ball holding the whole sphere fits one jet per vertex to all of it (finite)
    assert np.isfinite(jet_curvatures(V, F, radius=10.0).k1).all()


@pytest.mark.parametrize("kw", [{"radius": 0.0}, {"radius": -1.0}, {"radius": np.nan},
                                {"radius": np.inf}, {"radius": 0.1, "rings": 2}])
def test_bad_radius(kw):
    V, F = ddg.icosphere(1.0, 2)
    with pytest.raises(ParameterError, match="radius"):
        jet_curvatures(V, F, **kw)
