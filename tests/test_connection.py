"""Vertex tangent spaces, the discrete Levi-Civita connection and its Laplacian (SCOPE V1)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import MeshError, NonManifoldError, ParameterError
from ddgkit.shapes import grid, icosphere, torus

NEXT = np.array([1, 2, 0])


def wrap(x):
    """Angles into (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(x), 2 * np.pi)


def flat_torus(nx=8, ny=6, jitter=0.0):
    """A periodic planar grid (a flat torus, given by lengths) and each vertex's grid position."""
    rng = np.random.default_rng(1)
    P = np.stack(np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij"), -1).reshape(-1, 2)
    P = P + jitter * rng.uniform(-1, 1, P.shape)
    idx = np.arange(nx * ny).reshape(nx, ny)
    F, D = [], []  # faces and their corner offsets (unwrapped positions)
    for a in range(nx):
        for b in range(ny):
            v00, v10 = idx[a, b], idx[(a + 1) % nx, b]
            v01, v11 = idx[a, (b + 1) % ny], idx[(a + 1) % nx, (b + 1) % ny]
            for tri, off in (((v00, v10, v11), ((0, 0), (1, 0), (1, 1))),
                             ((v00, v11, v01), ((0, 0), (1, 1), (0, 1)))):
                F.append(tri)
                D.append([P[v] + [nx * (a + da >= nx), ny * (b + db >= ny)]
                          for v, (da, db) in zip(tri, off, strict=True)])
    F = np.array(F)
    D = np.array(D)  # (m, 3, 2)
    l = np.linalg.norm(D[:, [2, 0, 1]] - D[:, [1, 2, 0]], axis=2)  # opposite corner k
    return l, F, D


# -- 1. by hand ------------------------------------------------------------------------


def test_flat_square_centre_by_hand():
    # grid(3, 3): the centre has six corners (two of 90, four of 45 degrees), sum 2 pi
    V, F = grid(3, 3)
    ts = ddg.vertex_tangent_spaces(V, F)
    theta = ddg.corner_angles(V, F)
    assert ts.scale[4] == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(ts.corner_angles[F == 4], theta[F == 4], atol=1e-15)
    # the corner vertex 0 (a right angle) is rescaled by pi / (pi / 2) = 2
    assert ts.scale[0] == pytest.approx(2.0, rel=1e-14)
    assert ts.boundary.sum() == 8 and not ts.boundary[4]


def test_tetrahedron_angles_by_hand():
    F = [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]]
    ts = ddg.vertex_tangent_spaces_intrinsic(np.ones((4, 3)), F, n_vertices=4)
    np.testing.assert_allclose(ts.scale, 2.0, rtol=1e-14)  # 2 pi / pi
    # each vertex: edge angles 0, 120, 240 degrees
    for v in range(4):
        np.testing.assert_allclose(
            np.sort(np.degrees(ts.angles[np.array(F) == v])), [0, 120, 240], atol=1e-12
        )


def test_reference_corner_is_documented_choice():
    V, F = icosphere(subdivisions=1)
    ts = ddg.vertex_tangent_spaces(V, F)
    # interior vertex: its lowest corner 3 f + k, and the angle there is 0
    corners = np.full(len(V), -1)
    for c in range(3 * len(F))[::-1]:
        corners[F.ravel()[c]] = c
    np.testing.assert_array_equal(ts.reference, corners)
    assert np.all(ts.angles.ravel()[ts.reference] == 0.0)
    # boundary vertex: its boundary edge with the face to the left
    V, F = grid(4, 3)
    ts = ddg.vertex_tangent_spaces(V, F)
    for v in np.flatnonzero(ts.boundary):
        f, k = divmod(int(ts.reference[v]), 3)
        a, b = F[f, k], F[f, (k + 1) % 3]
        assert sum(set(t) >= {a, b} for t in map(tuple, F)) == 1  # a boundary edge


# -- 3. identities -------------------------------------------------------------------------


MESHES = {
    "icosphere": icosphere(subdivisions=2),
    "torus": torus(major=2.0, minor=0.7, n_major=16, n_minor=8),
    "grid": grid(6, 5, jitter=0.2),
    "spot": ddg.load_spot() if hasattr(ddg, "load_spot") else icosphere(subdivisions=3),
}


@pytest.mark.parametrize("name", list(MESHES))
def test_angles_sum_to_a_full_turn(name):
    V, F = MESHES[name]
    ts = ddg.vertex_tangent_spaces(V, F)
    tot = np.bincount(F.ravel(), ts.corner_angles.ravel(), minlength=len(V))
    np.testing.assert_allclose(tot, np.where(ts.boundary, np.pi, 2 * np.pi), rtol=1e-13)


@pytest.mark.parametrize("name", list(MESHES))
def test_transport_is_antisymmetric_and_takes_the_edge_to_the_edge(name):
    V, F = MESHES[name]
    ts = ddg.vertex_tangent_spaces(V, F)
    # rho_ij = phi_ji + pi - phi_ij: the direction of i->j at i becomes the
    # continuation of i->j at j (the direction of j->i plus pi)
    key = {}
    for f in range(len(F)):
        for k in range(3):
            key[(F[f, k], F[f, (k + 1) % 3])] = (f, k)
    worst = 0.0
    for (i, j), (f, k) in key.items():
        if (j, i) in key:
            g, q = key[(j, i)]
            worst = max(worst, abs(wrap(ts.transport[f, k] + ts.transport[g, q])))
            worst = max(worst, abs(wrap(ts.angles[g, q] + np.pi - ts.angles[f, k]
                                        - ts.transport[f, k])))
    assert worst < 1e-12


@pytest.mark.parametrize("name", list(MESHES))
def test_face_holonomy_is_the_rescaling_of_its_corners(name):
    V, F = MESHES[name]
    ts = ddg.vertex_tangent_spaces(V, F)
    theta = ddg.corner_angles(V, F)
    hol = ts.transport.sum(axis=1)
    assert np.abs(wrap(hol - (ts.corner_angles - theta).sum(axis=1))).max() < 1e-12
    # summed over all faces: 2 pi chi (discrete Gauss-Bonnet), exactly before wrapping
    chi = ddg.euler_characteristic(F, n_vertices=len(V))
    total = (ts.corner_angles - theta).sum()
    assert total == pytest.approx(2 * np.pi * chi, abs=1e-10)


@pytest.mark.parametrize("name", ["icosphere", "torus", "spot"])
def test_one_ring_holonomy_is_the_angle_defect_plus_the_ring_rescaling(name):
    # transport around the link of vertex i (through its faces) = sum of the face
    # holonomies of its star: the corners at i contribute exactly its angle defect,
    # the ring's own corners their rescaling (theta~ - theta)
    V, F = MESHES[name]
    ts = ddg.vertex_tangent_spaces(V, F)
    theta = ddg.corner_angles(V, F)
    defect = ddg.angle_defect(V, F)
    for i in range(0, len(V), max(1, len(V) // 40)):
        fs, ks = np.nonzero(F == i)
        # the link edge of face f is F[f,k+1] -> F[f,k+2]: transport at corner k+1
        link = ts.transport[fs, (ks + 1) % 3].sum()
        ring = sum((ts.corner_angles[f] - theta[f]).sum() for f in fs)
        at_i = (ts.corner_angles[fs, ks] - theta[fs, ks]).sum()
        assert abs(wrap(link - ring)) < 1e-11
        assert at_i == pytest.approx(defect[i], abs=1e-12)


@pytest.mark.parametrize("z0", [0.3, 0.0, -0.5])
def test_holonomy_of_a_loop_on_the_sphere_is_the_enclosed_area(z0):
    # Gauss-Bonnet: transport around the boundary of the cap z > z0 of the unit sphere
    # rotates by the cap's area 2 pi (1 - z0) (mod 2 pi), to the discretisation error
    V, F = icosphere(radius=1.0, subdivisions=5)
    ts = ddg.vertex_tangent_spaces(V, F)
    inside = V[F].mean(axis=1)[:, 2] > z0
    # boundary sides of the cap: sides of inside faces whose other face is outside
    key = {(F[f, k], F[f, (k + 1) % 3]): f for f in range(len(F)) for k in range(3)}
    total = 0.0
    for f in np.flatnonzero(inside):
        for k in range(3):
            if not inside[key[(F[f, (k + 1) % 3], F[f, k])]]:
                total += ts.transport[f, k]
    # the cap of faces is jagged: its area is that of its faces, scaled to the sphere
    A = ddg.face_areas(V, F)
    area = 4 * np.pi * A[inside].sum() / A.sum()
    assert abs(area - 2 * np.pi * (1 - z0)) < 0.05
    assert abs(wrap(total - area)) < 1e-3 * area


def test_flat_torus_has_trivial_transport_in_a_global_frame():
    # on a flat torus each vertex basis is a rotation of one global frame:
    # rho_ij = alpha_i - alpha_j with alpha the global angle of i's reference edge
    l, F, D = flat_torus(jitter=0.2)
    n = F.max() + 1
    ts = ddg.vertex_tangent_spaces_intrinsic(l, F, n_vertices=n)
    np.testing.assert_allclose(ts.scale, 1.0, rtol=1e-13)
    e = D[:, NEXT] - D  # (m, 3, 2) edge F[f,k] -> F[f,k+1]
    glob = np.arctan2(e[..., 1], e[..., 0])
    f, k = np.divmod(ts.reference, 3)
    alpha = glob[f, k]
    # the intrinsic angle of every edge is its global angle minus alpha at its tail
    assert np.abs(wrap(ts.angles - (glob - alpha[F]))).max() < 1e-12
    assert np.abs(wrap(ts.transport - (alpha[F] - alpha[F[:, NEXT]]))).max() < 1e-12
    # and the connection Laplacian is W in that gauge: D^H L D = W
    L = ddg.connection_laplacian_intrinsic(l, F, n_vertices=n)
    W = ddg.cotan_laplacian_intrinsic(l, F, n_vertices=n)
    Dg = sp.diags_array(np.exp(-1j * alpha), dtype=np.complex128)
    assert abs(Dg.conj().T @ L @ Dg - W).max() < 1e-13 * abs(W).max()


def test_equals_W_when_every_transport_is_the_identity():
    # a flat grid whose vertex bases all point along +x: build it by checking the
    # interior edges of grid(), where the reference edges of the lowest corners
    # point along +x or the diagonal; in the gauge of alpha, W and L agree
    V, F = grid(7, 6, jitter=0.15)
    ts = ddg.vertex_tangent_spaces(V, F)
    e = V[F[:, NEXT]] - V[F]
    glob = np.arctan2(e[..., 1], e[..., 0])
    f, k = np.divmod(ts.reference, 3)
    alpha = glob[f, k]
    inner = ~ts.boundary
    both = inner[F] & inner[F[:, NEXT]]
    rho = wrap(ts.transport - (alpha[F] - alpha[F[:, NEXT]]))
    assert np.abs(rho[both]).max() < 1e-12
    L = ddg.connection_laplacian(V, F)
    W = ddg.cotan_laplacian(V, F)
    Dg = sp.diags_array(np.exp(-1j * alpha), dtype=np.complex128)
    G = (Dg.conj().T @ L @ Dg - W).toarray()
    idx = np.flatnonzero(inner)
    assert np.abs(G[np.ix_(idx, idx)]).max() < 1e-13 * abs(W).max()


@pytest.mark.parametrize("name", list(MESHES))
def test_connection_laplacian_is_hermitian_with_the_cotan_weights(name):
    V, F = MESHES[name]
    L = ddg.connection_laplacian(V, F)
    W = ddg.cotan_laplacian(V, F)
    assert isinstance(L, sp.csr_array) and L.dtype == np.complex128
    assert abs(L - L.conj().T).max() == 0.0
    assert abs(abs(L) - abs(W)).max() < 1e-13 * abs(W).max()  # same weights, unit phases
    np.testing.assert_allclose(L.diagonal().real, W.diagonal(), rtol=1e-14)


@pytest.mark.parametrize("name", ["icosphere", "torus"])
def test_connection_laplacian_is_psd(name):
    V, F = MESHES[name]
    lam = np.linalg.eigvalsh(ddg.connection_laplacian(V, F).toarray())
    assert lam.min() >= -1e-10
    # a closed curved surface has no parallel field: no zero eigenvalue on the sphere
    if name == "icosphere":
        assert lam.min() > 1e-2


def test_connection_laplacian_on_a_flat_torus_has_constant_kernel():
    l, F, _ = flat_torus()
    lam = np.linalg.eigvalsh(
        ddg.connection_laplacian_intrinsic(l, F, n_vertices=F.max() + 1).toarray()
    )
    assert abs(lam[0]) < 1e-12 and lam[1] > 1e-3  # one parallel field (times C)


# -- 4. invariance -------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_unchanged_by_rigid_motion_and_scaling(seed, scale):
    V, F = MESHES["torus"]
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1  # a rotation: a reflection reverses the orientation
    V1 = scale * V @ Q.T + rng.normal(size=3)
    a, b = ddg.vertex_tangent_spaces(V, F), ddg.vertex_tangent_spaces(V1, F)
    assert np.abs(wrap(a.transport - b.transport)).max() < 1e-9
    L0, L1 = ddg.connection_laplacian(V, F), ddg.connection_laplacian(V1, F)
    assert abs(L0 - L1).max() < 1e-9 * abs(L0).max()
    B0, B1 = ddg.vertex_tangent_bases(V, F), ddg.vertex_tangent_bases(V1, F)
    np.testing.assert_allclose(B1.e1, B0.e1 @ Q.T, atol=1e-9)
    np.testing.assert_allclose(B1.e2, B0.e2 @ Q.T, atol=1e-9)


# -- 3D bases ----------------------------------------------------------------------------


def test_bases_are_orthonormal_and_match_angle_zero():
    V, F = MESHES["spot"]
    B = ddg.vertex_tangent_bases(V, F)
    for a, b, want in ((B.e1, B.e1, 1), (B.e2, B.e2, 1), (B.normals, B.normals, 1),
                       (B.e1, B.e2, 0), (B.e1, B.normals, 0), (B.e2, B.normals, 0)):
        np.testing.assert_allclose(np.einsum("ij,ij->i", a, b), want, atol=1e-12)
    np.testing.assert_allclose(np.cross(B.normals, B.e1), B.e2, atol=1e-15)
    # reference edge projects onto e1 with a positive length
    ts = ddg.vertex_tangent_spaces(V, F)
    f, k = np.divmod(ts.reference, 3)
    d = V[F[f, (k + 1) % 3]] - V[F[f, k]]
    assert np.all(np.einsum("ij,ij->i", d, B.e1) > 0)
    assert np.abs(np.einsum("ij,ij->i", d, B.e2)).max() < 1e-12


def test_complex_round_trip_and_flat_edge_angles():
    V, F = grid(6, 5, jitter=0.2)
    B = ddg.vertex_tangent_bases(V, F)
    rng = np.random.default_rng(0)
    z = rng.normal(size=len(V)) + 1j * rng.normal(size=len(V))
    X = ddg.complex_to_tangent_vectors(V, F, z)
    np.testing.assert_allclose(ddg.tangent_vectors_to_complex(V, F, X), z, atol=1e-14)
    np.testing.assert_allclose(np.einsum("ij,ij->i", X, B.normals), 0, atol=1e-14)
    # on a flat mesh, interior vertices: the intrinsic angle of an edge is its angle in 3D
    ts = ddg.vertex_tangent_spaces(V, F)
    e = V[F[:, NEXT]] - V[F]
    zc = np.einsum("fkj,fkj->fk", e, B.e1[F]) + 1j * np.einsum("fkj,fkj->fk", e, B.e2[F])
    inner = ~ts.boundary[F]
    assert np.abs(wrap(np.angle(zc) - ts.angles)[inner]).max() < 1e-12


# -- 6. errors ---------------------------------------------------------------------------


def test_non_manifold_vertex_is_named():
    # two tetrahedra sharing only vertex 0: its corners form two fans
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1],
                  [-1, 0, 0], [0, -1, 0], [0, 0, -1]], dtype=float)
    T = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
    F = T + [[0, a + 3, b + 3] for a, b in ((2, 1), (1, 3), (3, 2))] + [[4, 6, 5]]
    with pytest.raises(NonManifoldError, match=r"vertex 0\b"):
        ddg.vertex_tangent_spaces(V, F)
    with pytest.raises(NonManifoldError, match=r"vertex 0\b"):
        ddg.connection_laplacian(V, F)


def test_inconsistent_orientation_is_named():
    V, F = grid(3, 3)
    F = F.copy()
    F[0] = F[0, [0, 2, 1]]
    with pytest.raises(NonManifoldError, match=r"vertex \d+: its faces do not form"):
        ddg.vertex_tangent_spaces(V, F)


def test_bad_input_is_named():
    V, F = grid(3, 3)
    with pytest.raises(MeshError, match="face 0"):
        ddg.connection_laplacian(V, [[0, 1, 99]])
    with pytest.raises(ParameterError, match=r"`X` row 4 \(at vertex 4\) is not tangent"):
        X = np.zeros((9, 3))
        X[4] = [1.0, 0.0, 0.1]
        ddg.tangent_vectors_to_complex(V, F, X)
    with pytest.raises(ParameterError, match=r"`X` must be real with shape \(9, 3\)"):
        ddg.tangent_vectors_to_complex(V, F, np.zeros((8, 3)))
    with pytest.raises(ParameterError, match="`z` must be 9 complex numbers"):
        ddg.complex_to_tangent_vectors(V, F, np.zeros(3))
    with pytest.raises(ParameterError, match="`z` entry 2 is not finite"):
        ddg.complex_to_tangent_vectors(V, F, np.array([0, 0, np.nan, 0, 0, 0, 0, 0, 0]))
