"""Tests for ddgkit._validate: every branch raises a ddgkit error naming the element."""

import numpy as np
import pytest

from ddgkit._validate import (
    as_count,
    as_faces,
    as_indices,
    as_lengths,
    as_mesh,
    as_nonnegative,
    as_option,
    as_polyline,
    as_positive,
    as_vertex_values,
    as_vertices,
)
from ddgkit.errors import CurveError, DDGError, MeshError, ParameterError

# -- as_vertices ----------------------------------------------------------------

def test_vertices_from_list_of_ints_become_float64_c_contiguous():
    V = as_vertices([[0, 0, 0], [1, 2, 3]])
    assert V.dtype == np.float64 and V.flags.c_contiguous
    np.testing.assert_array_equal(V, [[0, 0, 0], [1, 2, 3]])


def test_vertices_are_copied_not_aliased():
    V0 = np.zeros((2, 3))
    V = as_vertices(V0)
    V[0, 0] = 5
    assert V0[0, 0] == 0


def test_vertices_2d_padded_with_zero_z():
    np.testing.assert_array_equal(as_vertices([[1, 2]]), [[1, 2, 0]])


def test_vertices_2d_rejected_when_not_allowed():
    with pytest.raises(MeshError, match=r"\(n, 3\)"):
        as_vertices([[1, 2]], pad_2d=False)


@pytest.mark.parametrize("bad", [[1, 2, 3], [[1, 2, 3, 4]], np.zeros((2, 3, 1))])
def test_vertices_wrong_shape(bad):
    with pytest.raises(MeshError, match="shape"):
        as_vertices(bad)


def test_vertices_ragged_rows():
    with pytest.raises(MeshError, match="rectangular"):
        as_vertices([[0, 0, 0], [1, 2]])


def test_vertices_non_numeric():
    with pytest.raises(MeshError, match="numeric"):
        as_vertices([["a", "b", "c"]])


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_vertices_non_finite_row_named(value):
    V = np.zeros((5, 3))
    V[3, 1] = value
    with pytest.raises(MeshError, match=r"row 3 is not finite") as info:
        as_vertices(V)
    assert info.value.vertex == 3


# -- as_faces -------------------------------------------------------------------

@pytest.mark.parametrize("dtype", [np.int8, np.uint8, np.int16, np.uint16, np.int32,
                                   np.uint32, np.int64, np.uint64, np.float32, np.float64])
def test_faces_accept_any_integer_dtype_and_whole_floats(dtype):
    F = as_faces(np.array([[0, 1, 2], [2, 1, 3]], dtype=dtype), n_vertices=4)
    assert F.dtype == np.int64 and F.flags.c_contiguous
    np.testing.assert_array_equal(F, [[0, 1, 2], [2, 1, 3]])


def test_faces_out_of_range_names_face_and_vertex():
    with pytest.raises(MeshError, match=r"face 1 refers to vertex 7, but `V` has 3") as info:
        as_faces([[0, 1, 2], [0, 2, 7]], n_vertices=3)
    assert (info.value.face, info.value.vertex) == (1, 7)


def test_faces_index_equal_to_n_is_rejected():
    with pytest.raises(MeshError, match=r"face 0 refers to vertex 3"):
        as_faces([[0, 1, 3]], n_vertices=3)


def test_faces_negative_index_rejected_not_wrapped():
    with pytest.raises(MeshError, match=r"face 0 refers to vertex -1.*negative") as info:
        as_faces([[0, 1, -1]], n_vertices=3)
    assert info.value.vertex == -1


def test_faces_huge_uint64_rejected():
    F = np.array([[0, 1, 2**63 + 5]], dtype=np.uint64)
    with pytest.raises(MeshError, match=r"face 0 refers to vertex 9223372036854775813"):
        as_faces(F, n_vertices=3)


def test_faces_non_integral_float_named():
    with pytest.raises(MeshError, match=r"face 1 holds 2.5"):
        as_faces([[0, 1, 2], [0, 1, 2.5]], n_vertices=3)


def test_faces_nan_named():
    with pytest.raises(MeshError, match=r"face 0 holds nan"):
        as_faces([[0, 1, np.nan]], n_vertices=3)


def test_faces_quads_get_a_hint():
    with pytest.raises(MeshError, match=r"quads.*triangulate"):
        as_faces([[0, 1, 2, 3]], n_vertices=4)


def test_faces_polygons_get_a_hint():
    with pytest.raises(MeshError, match=r"polygons.*triangulate=True"):
        as_faces([[0, 1, 2, 3, 4]], n_vertices=5)


def test_faces_single_flat_triangle_gets_a_hint():
    with pytest.raises(MeshError, match=r"\[\[i, j, k\]\]"):
        as_faces([0, 1, 2], n_vertices=3)


def test_faces_bool_rejected():
    with pytest.raises(MeshError, match="integer"):
        as_faces(np.ones((1, 3), dtype=bool), n_vertices=3)


@pytest.mark.parametrize("empty", [[], np.zeros((0, 3), dtype=np.int32)])
def test_faces_empty_is_zero_faces(empty):
    assert as_faces(empty, n_vertices=0).shape == (0, 3)


def test_faces_n_vertices_is_required_and_never_inferred():
    with pytest.raises(TypeError):
        as_faces([[0, 1, 2]])  # type: ignore[call-arg]
    with pytest.raises(ParameterError, match="n_vertices"):
        as_faces([[0, 1, 2]], n_vertices=-1)


# -- as_mesh --------------------------------------------------------------------

def test_mesh_allows_nan_in_unreferenced_vertex():
    V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [np.nan, 0, 0]]
    Vv, F = as_mesh(V, [[0, 1, 2]])
    assert Vv.shape == (4, 3) and np.isnan(Vv[3, 0])


def test_mesh_rejects_nan_in_used_vertex_naming_vertex_and_face():
    V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [np.nan, 0, 0]]
    with pytest.raises(MeshError, match=r"row 3 .*face 1 uses it") as info:
        as_mesh(V, [[0, 1, 2], [0, 2, 3]])
    assert (info.value.vertex, info.value.face) == (3, 1)


# -- polylines, lengths, indices, values, options, scalars ------------------------

def test_polyline_ok_and_errors():
    assert as_polyline([[0, 0], [1, 0]], closed=False).shape == (2, 2)
    with pytest.raises(CurveError, match="at least 3"):
        as_polyline([[0, 0], [1, 0]], closed=True)
    with pytest.raises(CurveError, match=r"point 1 is not finite") as info:
        as_polyline([[0, 0], [np.inf, 0], [1, 1]], closed=False)
    assert info.value.index == 1
    with pytest.raises(CurveError, match="shape"):
        as_polyline([[0, 0, 0, 0]] * 3, closed=False)
    with pytest.raises(ParameterError, match="closed"):
        as_polyline([[0, 0], [1, 0]], closed="yes")  # type: ignore[arg-type]


def test_lengths_shape_and_sign():
    with pytest.raises(MeshError, match="shape"):
        as_lengths([[1, 1]], [[0, 1, 2]], 3)
    with pytest.raises(MeshError, match=r"face 1 are invalid") as info:
        as_lengths([[1, 1, 1], [1, -1, 1]], [[0, 1, 2], [0, 1, 2]], 3)
    assert info.value.face == 1


def test_indices():
    np.testing.assert_array_equal(as_indices([3, 0], 4), [3, 0])
    with pytest.raises(ParameterError, match=r"`sources` holds vertex 4, outside \[0, 4\)") as info:
        as_indices([0, 4], 4, name="sources")
    assert info.value.parameter == "sources" and info.value.vertex == 4
    with pytest.raises(ParameterError, match="vertex -1"):
        as_indices(-1, 4)
    with pytest.raises(ParameterError, match="empty"):
        as_indices([], 4)
    with pytest.raises(ParameterError, match="integers"):
        as_indices([0.5], 4)


def test_vertex_values():
    with pytest.raises(ParameterError, match="3 rows"):
        as_vertex_values([1, 2], 3)
    with pytest.raises(ParameterError, match="vertex 1 is not finite"):
        as_vertex_values([1, np.nan, 2], 3)


def test_option_lists_the_choices():
    with pytest.raises(ParameterError, match=r"'voronoi', 'barycentric'.*'cotan'") as info:
        as_option("cotan", ("voronoi", "barycentric"), "kind")
    assert info.value.parameter == "kind"


@pytest.mark.parametrize("bad", [0, -1, np.nan, np.inf, "x", None, True])
def test_positive_rejects(bad):
    with pytest.raises(ParameterError, match="`dt`"):
        as_positive(bad, "dt")


def test_nonnegative_and_count():
    assert as_nonnegative(0, "w") == 0.0
    with pytest.raises(ParameterError, match="non-negative"):
        as_nonnegative(-1e-9, "w")
    assert as_count(np.int32(4), "k") == 4
    for bad in (1.0, True, "3"):
        with pytest.raises(ParameterError, match="integer"):
            as_count(bad, "k")
    with pytest.raises(ParameterError, match="at least 1"):
        as_count(0, "k", minimum=1)


def test_every_error_is_a_value_error():
    for cls in (MeshError, CurveError, ParameterError):
        assert issubclass(cls, DDGError) and issubclass(cls, ValueError)


def test_column_extremes_are_numpys_axis0_reductions():
    from ddgkit._frame import column_extremes

    rng = np.random.default_rng(2)
    X = rng.standard_normal((1000, 3)) * 10.0 ** rng.integers(-300, 300, (1000, 3))
    X[5, 1] = -0.0
    X[7, 2] = 5e-324  # subnormal
    for A in (X, X[:, :2], X[::3], X[:1]):
        lo, hi = column_extremes(A)
        np.testing.assert_array_equal(lo, A.min(axis=0))
        np.testing.assert_array_equal(hi, A.max(axis=0))
    Y = X.copy()
    Y[10, 0] = np.nan
    lo, hi = column_extremes(Y)
    assert np.isnan(lo[0]) and np.isnan(hi[0]) and np.isfinite(lo[1:]).all()
    with pytest.raises(ValueError):
        column_extremes(np.zeros((0, 3)))


# --- validating once: as_frozen_mesh ---------------------------------------


def test_frozen_mesh_is_read_only_and_recognised():
    from ddgkit._validate import as_frozen_mesh, as_mesh

    V0 = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
    F0 = [[0, 1, 2], [1, 3, 2]]
    V, F = as_frozen_mesh(V0, F0)
    assert V.dtype == np.float64 and F.dtype == np.int64
    assert not V.flags.writeable and not F.flags.writeable
    with pytest.raises(ValueError):
        V.flags.writeable = True  # a view of a read-only base
    Vv, Ff = as_mesh(V, F)
    assert Ff is F  # unchecked pass-through
    assert Vv is not V and Vv.flags.writeable  # callers still get a fresh V
    np.testing.assert_array_equal(Vv, V)
    assert as_faces(F, 4) is F and as_faces(F, 10) is F
    with pytest.raises(MeshError, match="vertex 3"):
        as_faces(F, 3)  # a smaller n is checked as usual
    again = as_frozen_mesh(V, F)
    assert again[0] is V and again[1] is F


def test_frozen_mesh_copies_are_validated_as_usual():
    from ddgkit._validate import as_frozen_mesh, as_mesh

    V, F = as_frozen_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    with pytest.raises(MeshError, match="vertex 5"):
        as_mesh(V, F.copy() + np.array([0, 0, 3]))
    bad = V.copy()
    bad[0, 0] = np.nan
    with pytest.raises(MeshError, match="not finite"):
        as_mesh(bad, F)


def test_frozen_mesh_with_a_non_finite_unused_row_is_checked_every_time():
    from ddgkit._validate import _frozen_fact, as_frozen_mesh, as_mesh

    V, F = as_frozen_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [np.inf, 0, 0]], [[0, 1, 2]])
    assert not V.flags.writeable and _frozen_fact(V) is None
    with pytest.raises(MeshError, match="row 3"):
        as_vertices(V)  # finiteness of every row was never established
    Vv, _ = as_mesh(V, F)
    assert np.isinf(Vv[3, 0])


def test_frozen_entries_leave_with_their_arrays():
    import gc

    from ddgkit._validate import _FROZEN, as_frozen_mesh

    before = len(_FROZEN)
    V, F = as_frozen_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    assert len(_FROZEN) == before + 2
    del V, F
    gc.collect()
    assert len(_FROZEN) == before
