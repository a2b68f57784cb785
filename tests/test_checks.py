"""Tests for ddgkit.mesh.checks: manifold and orientation (SCOPE S3).

Immersion and embedding are tested in ``test_embedding.py``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.errors import MeshError, NonManifoldError
from ddgkit.mesh.checks import (
    Orientation,
    check_manifold,
    is_manifold,
    is_orientable,
    is_oriented,
    orient,
)
from ddgkit.shapes import cylinder, grid, icosphere, torus

TETRA = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
MOEBIUS = np.array([[i, (i + 1) % 5, (i + 2) % 5] for i in range(5)])
BOWTIE = np.array([[0, 1, 2], [0, 3, 4]])
THREE_ON_EDGE = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])


def concat(*meshes):
    Vs, Fs, off = [], [], 0
    for V, F in meshes:
        Vs.append(V)
        Fs.append(F + off)
        off += len(V)
    return np.vstack(Vs), np.vstack(Fs)


def canonical(F):
    """Rows rotated so the smallest index comes first (orientation kept)."""
    F = np.asarray(F)
    k = np.argmin(F, axis=1)
    return np.stack([F[np.arange(len(F)), (k + j) % 3] for j in range(3)], 1)


# -- check_manifold / is_manifold ---------------------------------------------------


def test_every_shape_is_manifold(mesh):
    V, F = mesh
    check_manifold(F, n_vertices=len(V))
    assert is_manifold(F, n_vertices=len(V))


@pytest.mark.parametrize(
    "F",
    [[[0, 1, 2]], [[0, 1, 2], [0, 2, 3]], TETRA, MOEBIUS],
    ids=["triangle", "two", "tetrahedron", "moebius"],
)
def test_small_manifolds(F):
    check_manifold(F, n_vertices=6)  # unused vertices are allowed
    assert is_manifold(F, n_vertices=6)


def test_three_faces_on_an_edge_names_the_edge():
    msg = r"edge 0 \[0, 1\] is shared by 3 faces \[0, 1, 2\]"
    with pytest.raises(NonManifoldError, match=msg) as ei:
        check_manifold(THREE_ON_EDGE, n_vertices=5)
    assert ei.value.edge == 0
    assert not is_manifold(THREE_ON_EDGE, n_vertices=5)


def test_bowtie_names_the_vertex():
    with pytest.raises(NonManifoldError, match=r"vertex 0 is non-manifold \(a bowtie\)") as ei:
        check_manifold(BOWTIE, n_vertices=5)
    assert ei.value.vertex == 0 and ei.value.edge is None
    assert not is_manifold(BOWTIE, n_vertices=5)


def test_two_spheres_glued_at_a_vertex_are_a_bowtie():
    V, F = icosphere(subdivisions=1)
    G = F + len(V)
    G[G == len(V) + 5] = 3  # identify vertex 5 of the copy with vertex 3
    F2 = np.vstack([F, G])
    with pytest.raises(NonManifoldError, match=r"vertex 3 ") as ei:
        check_manifold(F2, n_vertices=2 * len(V))
    assert ei.value.vertex == 3


def test_two_disks_glued_at_a_boundary_vertex_are_a_bowtie():
    # half-disk fans that meet in a single boundary vertex (vertex 2)
    F = [[0, 1, 2], [1, 3, 2], [2, 4, 5], [2, 5, 6]]
    with pytest.raises(NonManifoldError, match="vertex 2 ") as ei:
        check_manifold(F, n_vertices=7)
    assert ei.value.vertex == 2


def test_repeated_vertex_names_the_face():
    with pytest.raises(NonManifoldError, match=r"face 1 \[3, 3, 1\] uses vertex 3 twice") as ei:
        check_manifold([[0, 1, 2], [3, 3, 1]], n_vertices=4)
    assert ei.value.face == 1


def test_malformed_input_is_a_mesh_error_not_a_bool():
    with pytest.raises(MeshError, match=r"face 0 .*vertex 5"):
        is_manifold([[0, 1, 5]], n_vertices=3)


# -- orientation ---------------------------------------------------------------


def test_shapes_are_oriented_and_orientable(mesh):
    V, F = mesh
    n = len(V)
    assert is_oriented(F, n_vertices=n) and is_orientable(F, n_vertices=n)
    res = orient(F, n_vertices=n)
    assert isinstance(res, Orientation)
    assert res.flipped.size == 0 and np.array_equal(res.F, F)


def test_one_flipped_face_is_detected():
    F = [[0, 1, 2], [0, 3, 2]]  # both traverse 2 -> 0
    assert not is_oriented(F, n_vertices=4)
    assert is_orientable(F, n_vertices=4)


def test_moebius_is_not_orientable():
    assert not is_oriented(MOEBIUS, n_vertices=5)
    assert not is_orientable(MOEBIUS, n_vertices=5)
    with pytest.raises(NonManifoldError, match=r"not orientable.*edge \d+ \[\d, \d\]") as ei:
        orient(MOEBIUS, n_vertices=5)
    e = ei.value.edge
    assert e is not None and 0 <= e < 10


def test_non_manifold_edge_blocks_orientation():
    assert not is_oriented(THREE_ON_EDGE, n_vertices=5)
    assert not is_orientable(THREE_ON_EDGE, n_vertices=5)
    with pytest.raises(NonManifoldError, match=r"edge 0 ") as ei:
        orient(THREE_ON_EDGE, n_vertices=5)
    assert ei.value.edge == 0


@pytest.mark.parametrize("flip", [[7], [0], [3, 17, 100, 101, 150]])
def test_orient_repairs_exactly_the_flipped_faces_of_a_sphere(flip):
    V, F = icosphere(subdivisions=2)
    bad = F.copy()
    bad[flip] = bad[flip][:, ::-1]
    assert not is_oriented(bad, n_vertices=len(V))
    res = orient(bad, n_vertices=len(V))
    assert res.flipped.tolist() == sorted(flip)
    assert np.array_equal(canonical(res.F), canonical(F))
    assert is_oriented(res.F, n_vertices=len(V))


def test_orient_flips_the_minority_side():
    # flipping 60 % of a torus: orient flips the other 40 % back
    V, F = torus(n_major=10, n_minor=5)
    m = len(F)
    rng = np.random.default_rng(0)
    chosen = np.sort(rng.choice(m, size=int(0.6 * m), replace=False))
    bad = F.copy()
    bad[chosen] = bad[chosen][:, [0, 2, 1]]
    res = orient(bad, n_vertices=len(V))
    assert res.flipped.tolist() == np.setdiff1d(np.arange(m), chosen).tolist()
    assert is_oriented(res.F, n_vertices=len(V))


def test_orient_handles_each_piece_independently():
    V, F = concat(icosphere(subdivisions=1), grid(4, 4), torus(n_major=6, n_minor=3))
    bad = F.copy()
    flip = [5, 80 + 3, 80 + 18 + 10]  # one face in each piece
    bad[flip] = bad[flip][:, [0, 2, 1]]
    res = orient(bad, n_vertices=len(V))
    assert res.flipped.tolist() == flip
    assert np.array_equal(res.F, F)


def test_orient_by_hand_tie_keeps_the_lowest_face():
    res = orient([[0, 1, 2], [0, 3, 2]], n_vertices=4)  # one of two must flip
    assert res.flipped.tolist() == [1]
    assert res.F.tolist() == [[0, 1, 2], [0, 2, 3]]


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_orient_undoes_random_flips(seed):
    V, F = cylinder(n_around=8, n_height=4)
    rng = np.random.default_rng(seed)
    k = int(rng.integers(0, len(F) // 2))  # strictly fewer than half
    chosen = np.sort(rng.choice(len(F), size=k, replace=False))
    bad = F.copy()
    bad[chosen] = bad[chosen][:, [0, 2, 1]]
    res = orient(bad, n_vertices=len(V))
    assert res.flipped.tolist() == chosen.tolist()
    assert np.array_equal(res.F, F)
