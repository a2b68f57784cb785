"""Input validation, run once at every public boundary (STYLE.md 4.3).

Validators accept array-likes, return fresh C-contiguous ``float64`` / ``int64``
arrays and raise a :mod:`ddgkit.errors` exception that names the first
offending element. Internal helpers (names starting with ``_``) trust their
inputs; public functions call these first. Never ``assert``.

The vertex count is always ``V.shape[0]`` (or an explicit ``n_vertices``); it
is never inferred from ``F``.

Mesh objects of other libraries. :func:`mesh_arrays` reads ``(V, F)`` out of
a :class:`ddgkit.Mesh`, a ``trimesh.Trimesh``, a ``meshio.Mesh`` (its
triangle cells) or a ``pyvista.PolyData`` of triangles, by duck typing
(none of them is imported), and :func:`mesh_function` lets a public function
taking ``V, F`` take such an object alone in their place (``F`` omitted).

Validating once. :func:`as_frozen_mesh` validates a mesh and returns
read-only arrays that the validators remember (by identity, for as long as
the arrays live): given exactly those arrays again, :func:`as_mesh`,
:func:`as_vertices` and :func:`as_faces` skip their checks, ``O(1)`` instead
of ``O(n + m)`` (a remembered ``V`` is still copied, so every caller keeps a
fresh array). :class:`ddgkit.Mesh` holds such arrays, so passing ``m.V`` and
``m.F`` to any public function validates nothing twice.
"""

from __future__ import annotations

import functools
import inspect
import numbers
import weakref
from collections.abc import Callable, Sequence
from typing import Any, ParamSpec, TypeVar

import numpy as np

from ._typing import ArrayLike, FloatArray, IndexArray
from .errors import CurveError, MeshError, ParameterError

__all__ = [
    "mesh_arrays",
    "mesh_function",
    "as_vertices",
    "as_faces",
    "as_mesh",
    "as_frozen_mesh",
    "as_polyline",
    "as_lengths",
    "as_indices",
    "as_vertex_values",
    "as_option",
    "as_positive",
    "as_nonnegative",
    "as_count",
    "as_real",
    "as_flag",
]

_INT64_MAX = np.iinfo(np.int64).max
#: no machine holds more vertices (2**48 rows of V are 6.8 PB); a larger
#: ``n_vertices`` is a mistake, and per-vertex arrays of that length would
#: overflow NumPy's size arithmetic instead of failing cleanly
_MAX_VERTICES = 2**48


#: arrays made by :func:`as_frozen_mesh`: id -> (weak reference, fact). The fact
#: is the bound ``max(F) + 1`` for a face array and -1 for a vertex array (all
#: rows finite). An entry leaves with its array (the weak reference's callback).
_FROZEN: dict[int, tuple[weakref.ref[np.ndarray], int]] = {}


def _frozen_fact(a: object) -> int | None:
    """The remembered fact of an :func:`as_frozen_mesh` array, or None for any other object."""
    rec = _FROZEN.get(id(a))
    if rec is None or rec[0]() is not a:
        return None
    return rec[1]


def _remember(a: np.ndarray, fact: int) -> np.ndarray:
    """A read-only view of the fresh array ``a`` (whose base is read-only too), remembered."""
    a.flags.writeable = False
    view = a.view()  # cannot be made writeable again: its base is read-only
    key = id(view)

    def forget(_: object) -> None:
        _FROZEN.pop(key, None)

    _FROZEN[key] = (weakref.ref(view, forget), fact)
    return view


def to_array(x: ArrayLike, name: str, error: type[Exception]) -> np.ndarray:
    """``np.asarray(x)``, refusing ragged or object input (a building block of the validators).

    Parameters
    ----------
    x : array_like
        Anything the caller received; nothing about its shape or dtype is checked
        beyond being a rectangular, non-object array.
    name : str
        The argument's name, for the message.
    error : type of Exception
        The error raised (``MeshError``, ``CurveError``, ``ParameterError``).

    Returns
    -------
    numpy.ndarray
        ``np.asarray(x)`` (no copy when ``x`` already is one), O(1) for an
        array, O(size) for a list.

    Raises
    ------
    error
        If ``x`` is ragged or holds objects.
    """
    try:
        a = np.asarray(x)
    except (ValueError, TypeError) as exc:  # ragged lists, odd objects
        raise error(f"`{name}` is not a rectangular numeric array ({exc})") from None
    if a.dtype == object:
        raise error(f"`{name}` is not a rectangular numeric array (ragged rows or objects)")
    return a


#: what is never a mesh object (the common case, decided by one isinstance test)
_PLAIN = (np.ndarray, list, tuple, int, float, np.generic, type(None))


def _is_array(x: object) -> bool:
    return isinstance(x, _PLAIN)


def mesh_arrays(obj: object) -> tuple[Any, Any] | None:
    """``(V, F)`` of a mesh object, read by duck typing; None for anything else.

    Recognised (in this order, without importing their libraries):

    * :class:`ddgkit.Mesh` (attributes ``V`` and ``F``): its validated arrays;
    * ``trimesh.Trimesh`` (``vertices``, ``faces``);
    * ``pyvista.PolyData`` (``points``, the flat ``faces`` array
      ``[3, i, j, k, 3, ...]`` and ``is_all_triangles``);
    * ``meshio.Mesh`` (``points``, ``cells``): the blocks of type
      ``"triangle"``, concatenated in order.

    Parameters
    ----------
    obj : object
        Anything.

    Returns
    -------
    (V, F) or None
        Array-likes (not yet validated), or None when ``obj`` is an array,
        a list or any object that is none of the above.

    Raises
    ------
    MeshError
        If a PolyData holds faces that are not triangles, or a meshio mesh
        has no triangle cells (the message names what it holds).

    Examples
    --------
    >>> class Trimeshlike:  # the attributes trimesh.Trimesh has
    ...     vertices = [[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]
    ...     faces = [[0, 1, 2]]
    >>> V, F = mesh_arrays(Trimeshlike())
    >>> F.tolist()
    [[0, 1, 2]]
    >>> mesh_arrays(np.zeros((3, 3))) is None
    True
    """
    if _is_array(obj):
        return None
    if hasattr(obj, "V") and hasattr(obj, "F"):  # ddgkit.Mesh
        return obj.V, obj.F
    if hasattr(obj, "vertices") and hasattr(obj, "faces"):  # trimesh.Trimesh
        return np.asarray(obj.vertices), np.asarray(obj.faces)
    if hasattr(obj, "points") and hasattr(obj, "faces") and hasattr(obj, "is_all_triangles"):
        return obj.points, _polydata_triangles(obj)
    if hasattr(obj, "points") and hasattr(obj, "cells"):  # meshio.Mesh
        return obj.points, _meshio_triangles(obj.cells)
    return None


def _polydata_triangles(obj: Any) -> IndexArray:
    """The ``(m, 3)`` triangles of a pyvista PolyData's flat ``faces`` array."""
    flat = np.asarray(obj.faces).ravel()
    if flat.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    tri = obj.is_all_triangles
    tri = tri() if callable(tri) else tri  # a method in pyvista < 0.43, then a property
    if not tri or flat.size % 4:
        raise MeshError("the pyvista.PolyData has faces that are not triangles; ddgkit takes "
                        "triangles: call .triangulate() on it first")
    rows = flat.reshape(-1, 4)
    if (rows[:, 0] != 3).any():
        f = int(np.flatnonzero(rows[:, 0] != 3)[0])
        raise MeshError(f"the pyvista.PolyData face {f} has {int(rows[f, 0])} corners; call "
                        ".triangulate() on it first", face=f)
    return rows[:, 1:]


def _meshio_triangles(cells: Any) -> Any:
    """The triangle cells of a meshio mesh (a list of cell blocks, or an old-style dict)."""
    blocks = list(cells.items()) if isinstance(cells, dict) else [
        (getattr(c, "type", None), getattr(c, "data", None)) for c in cells]
    tris = [np.asarray(data) for kind, data in blocks if kind == "triangle"]
    if not tris:
        kinds = ", ".join(sorted({str(k) for k, _ in blocks})) or "no cells"
        raise MeshError(f"the meshio.Mesh has no triangle cells ({kinds}); ddgkit takes "
                        "triangles")
    return tris[0] if len(tris) == 1 else np.concatenate(tris)


_P = ParamSpec("_P")
_R = TypeVar("_R")


def mesh_function(fn: Callable[_P, _R]) -> Callable[_P, _R]:
    """Let a function of ``V, F`` take a mesh object alone in their place.

    A call whose ``V`` is a :class:`ddgkit.Mesh`, a ``trimesh.Trimesh``, a
    ``meshio.Mesh`` or a ``pyvista.PolyData`` (see :func:`mesh_arrays`)
    becomes the call with that object's ``V`` and ``F``; the arguments
    after ``F`` move up one place, so ``heat_method_distance(tm, [0])``
    means ``heat_method_distance(tm.vertices, tm.faces, [0])``. Every other
    call goes through unchanged (one ``isinstance`` test).

    Parameters
    ----------
    fn : callable
        A function (or ``__init__``) with parameters ``V`` and ``F``, in
        this order, ``F`` right after ``V``.

    Returns
    -------
    callable
        The wrapped function (same name, documentation and signature).

    Raises
    ------
    ParameterError
        At call time, if a mesh object comes with ``F`` as well.

    Examples
    --------
    >>> @mesh_function
    ... def n_faces(V, F):
    ...     return len(F)
    >>> class Trimeshlike:
    ...     vertices = [[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]
    ...     faces = [[0, 1, 2]]
    >>> n_faces(Trimeshlike()), n_faces([[0.0, 0, 0]] * 3, [[0, 1, 2]])
    (1, 1)
    """
    params = list(inspect.signature(fn).parameters.values())
    names = [p.name for p in params]
    iv = names.index("V")
    if names[iv + 1] != "F":
        raise TypeError(f"{fn.__qualname__}: `F` must follow `V`")  # a bug in ddgkit
    #: how many arguments may be given by position
    room = sum(p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) for p in params)
    if any(p.kind == p.VAR_POSITIONAL for p in params):
        room = 1 << 30

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        if len(args) > iv:
            obj, rest = args[iv], args[iv + 1:]
        elif "V" in kwargs:
            obj, rest = kwargs["V"], ()
        else:
            return fn(*args, **kwargs)
        if _is_array(obj):
            return fn(*args, **kwargs)
        arrays = mesh_arrays(obj)
        if arrays is None:
            return fn(*args, **kwargs)
        if kwargs.get("F") is not None:
            raise ParameterError("give a mesh object alone, or `V` and `F`", parameter="F")
        kwargs.pop("F", None)
        if rest and rest[0] is None:  # f(mesh, None, ...): the solver classes' spelling
            rest = rest[1:]
        if iv + 2 + len(rest) > room:  # f(mesh, F): the faces given twice
            raise ParameterError("give a mesh object alone, or `V` and `F`", parameter="F")
        if len(args) > iv:
            return fn(*args[:iv], *arrays, *rest, **kwargs)
        kwargs["V"], kwargs["F"] = arrays
        return fn(*args, **kwargs)

    return wrapper


def _surely_finite(x: np.ndarray) -> bool:
    """True if one sum proves every entry finite (inf and nan propagate into it).

    False means "check entrywise": the sum of finite values can also overflow.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        return bool(np.isfinite(np.add.reduce(x, axis=None)))


def as_vertices(
    V: ArrayLike,
    *,
    name: str = "V",
    pad_2d: bool = True,
    require_finite: bool = True,
) -> FloatArray:
    """Validate vertex positions and return them as a ``(n, 3)`` float64 array.

    Parameters
    ----------
    V : (n, 3) or (n, 2) array_like of float
        Vertex positions. With ``pad_2d`` a 2-D point set gets a zero ``z``.
    name : str
        The argument's name, used in messages.
    pad_2d : bool
        Accept ``(n, 2)`` input and pad it with zeros.
    require_finite : bool
        Reject NaN and infinite coordinates, naming the row. Mesh functions
        pass ``False`` here and check only the vertices that faces use (see
        :func:`as_mesh`).

    Returns
    -------
    V : (n, 3) numpy.ndarray of float64
        A new C-contiguous array (the input is never modified).

    Raises
    ------
    MeshError
        On a wrong shape, a non-numeric dtype or a non-finite row.

    Examples
    --------
    >>> as_vertices([[0, 0], [1, 0]])
    array([[0., 0., 0.],
           [1., 0., 0.]])
    """
    if _frozen_fact(V) == -1:  # from as_frozen_mesh: (n, 3) float64, every row finite
        return np.array(V, copy=True)
    a = to_array(V, name, MeshError)
    if a.dtype.kind not in "biuf":
        raise MeshError(f"`{name}` must be numeric, got dtype {a.dtype}")
    if a.ndim != 2 or a.shape[1] not in ((2, 3) if pad_2d else (3,)):
        want = "(n, 3) or (n, 2)" if pad_2d else "(n, 3)"
        raise MeshError(f"`{name}` must have shape {want}, got {a.shape}")
    out = np.array(a, dtype=np.float64, order="C", copy=True)
    if out.shape[1] == 2:
        out = np.ascontiguousarray(np.hstack([out, np.zeros((out.shape[0], 1))]))
    if require_finite and not _surely_finite(out):
        bad = ~np.isfinite(out).all(axis=1)
        if bad.any():
            v = int(np.flatnonzero(bad)[0])
            raise MeshError(f"`{name}` row {v} is not finite ({out[v].tolist()})", vertex=v)
    return out


def as_faces(
    F: ArrayLike,
    n_vertices: int,
    *,
    name: str = "F",
) -> IndexArray:
    """Validate triangle indices and return them as a ``(m, 3)`` int64 array.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles as indices into the vertex array. Any integer dtype works,
        as do floats holding whole numbers. An empty sequence means no faces.
    n_vertices : int
        The number of vertices ``n``; indices must lie in ``[0, n)``. It is
        never inferred from ``F``.
    name : str
        The argument's name, used in messages.

    Returns
    -------
    F : (m, 3) numpy.ndarray of int64
        A new C-contiguous array.

    Raises
    ------
    MeshError
        On a wrong shape (with a hint for quads and polygons), a non-integral
        entry, or a negative or out-of-range index; the message names the face
        and the vertex index, and ``.face`` / ``.vertex`` hold them.
    ParameterError
        If ``n_vertices`` is not a non-negative integer or exceeds ``2**48``.

    Examples
    --------
    >>> as_faces([[0, 1, 2]], n_vertices=3)
    array([[0, 1, 2]])
    >>> as_faces([[0, 1, 3]], n_vertices=3)
    Traceback (most recent call last):
    ...
    ddgkit.errors.MeshError: `F` face 0 refers to vertex 3, but `V` has 3 vertices
    """
    n = as_count(n_vertices, "n_vertices")
    bound = _frozen_fact(F)
    if bound is not None and 0 <= bound <= n:  # from as_frozen_mesh, indices below n
        return F  # type: ignore[return-value]
    if n > _MAX_VERTICES:
        raise ParameterError(
            f"`n_vertices` = {n} is larger than any mesh can be (at most 2**48 = "
            f"{_MAX_VERTICES}); pass the number of rows of `V`",
            parameter="n_vertices",
        )
    a = to_array(F, name, MeshError)
    if a.size == 0 and a.ndim <= 2 and (a.ndim < 2 or a.shape[-1] in (0, 3)):
        return np.zeros((0, 3), dtype=np.int64)
    if a.ndim != 2 or a.shape[1] != 3:
        hint = ""
        if a.ndim == 2 and a.shape[1] == 4:
            hint = (
                "; ddgkit works on triangles: these look like quads, split them with "
                "ddgkit.triangulate_polygons or read the file with triangulate=True"
            )
        elif a.ndim == 2 and a.shape[1] > 4:
            hint = "; polygons must be triangulated first (triangulate=True when reading)"
        elif a.ndim == 1 and a.shape[0] == 3:
            hint = "; a single triangle is written [[i, j, k]]"
        raise MeshError(f"`{name}` must have shape (m, 3), got {a.shape}{hint}")
    if a.dtype.kind == "b" or a.dtype.kind not in "iuf":
        raise MeshError(f"`{name}` must hold integer indices, got dtype {a.dtype}")
    if a.dtype.kind == "f":
        bad = ~(np.isfinite(a) & (np.floor(a) == a))
        if bad.any():
            f, k = (int(x) for x in np.argwhere(bad)[0])
            raise MeshError(
                f"`{name}` face {f} holds {float(a[f, k])}, which is not a whole vertex index",
                face=f,
            )
    if a.dtype.kind == "u" and a.dtype.itemsize == 8:
        big = a > _INT64_MAX
        if big.any():
            f = int(np.argwhere(big)[0][0])
            raise MeshError(
                f"`{name}` face {f} refers to vertex {int(a[big][0])}, but `V` has {n} vertices",
                face=f,
                vertex=int(a[big][0]),
            )
    # two reductions find out whether anything is out of range (no boolean
    # temporaries on the common, valid path); the culprit is located only then
    if a.min() < 0 or a.max() >= n:
        bad = (a < 0) | (a >= n)
        f, k = (int(x) for x in np.argwhere(bad)[0])
        v = int(a[f, k])
        raise MeshError(
            f"`{name}` face {f} refers to vertex {v}, but `V` has {n} vertices"
            + (" (negative indices are not allowed)" if v < 0 else ""),
            face=f,
            vertex=v,
        )
    return np.ascontiguousarray(a, dtype=np.int64)


def as_mesh(V: ArrayLike, F: ArrayLike) -> tuple[FloatArray, IndexArray]:
    """Validate a triangle mesh ``(V, F)``.

    Only the vertices that some face uses must be finite; an unreferenced
    vertex may hold anything (per-vertex outputs give it documented values).

    Parameters
    ----------
    V : (n, 3) or (n, 2) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    V : (n, 3) numpy.ndarray of float64
    F : (m, 3) numpy.ndarray of int64

    Raises
    ------
    MeshError
        See :func:`as_vertices` and :func:`as_faces`; a non-finite vertex used
        by a face is named with the face.

    Examples
    --------
    >>> V, F = as_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> V.dtype, F.dtype
    (dtype('float64'), dtype('int64'))
    """
    if _frozen_fact(V) == -1:  # from as_frozen_mesh: all checks done, every row finite
        bound = _frozen_fact(F)
        if bound is not None and 0 <= bound <= V.shape[0]:  # type: ignore[union-attr]
            return np.array(V, copy=True), F  # type: ignore[return-value]
    Vv = as_vertices(V, require_finite=False)
    Ff = as_faces(F, Vv.shape[0])
    finite_rows = None if _surely_finite(Vv) else np.isfinite(Vv).all(axis=1)
    if finite_rows is not None and not finite_rows.all():
        used_bad = ~finite_rows[Ff]
        if used_bad.any():
            f, k = (int(x) for x in np.argwhere(used_bad)[0])
            v = int(Ff[f, k])
            raise MeshError(
                f"`V` row {v} is not finite ({Vv[v].tolist()}) and face {f} uses it",
                vertex=v,
                face=f,
            )
    return Vv, Ff


def as_frozen_mesh(V: ArrayLike, F: ArrayLike) -> tuple[FloatArray, IndexArray]:
    """Validate a mesh once and return read-only arrays the validators recognise.

    Parameters
    ----------
    V : (n, 3) or (n, 2) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    V : (n, 3) numpy.ndarray of float64
        A read-only copy (``V`` itself if it came from here). When every
        row is finite, :func:`as_vertices` and :func:`as_mesh` given this
        very array skip their checks (and return a writeable copy); a ``V``
        with a non-finite unused row is checked every time.
    F : (m, 3) numpy.ndarray of int64
        A read-only copy (``F`` itself if it came from here), which
        :func:`as_faces` (for any ``n_vertices`` above its largest index)
        and :func:`as_mesh` return unchecked.

    Raises
    ------
    MeshError
        As :func:`as_mesh`.

    Notes
    -----
    ``O(n + m)`` once; each later validation of the same arrays costs
    ``O(1)`` plus the ``O(n)`` copy of ``V``. The arrays are recognised by
    identity while they exist; a copy or a slice of them is validated as
    usual.

    Examples
    --------
    >>> V, F = as_frozen_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> V.flags.writeable, as_faces(F, 3) is F
    (False, True)
    """
    Vv, Ff = as_mesh(V, F)  # Vv is a fresh copy; Ff may be F itself
    if _frozen_fact(V) == -1:
        Vv = V  # type: ignore[assignment]  # already frozen: share it
    elif _surely_finite(Vv) or np.isfinite(Vv).all():
        Vv = _remember(Vv, -1)
    else:  # a non-finite unused row: read-only, but checked every time
        Vv.flags.writeable = False
    if _frozen_fact(F) is None:  # (a frozen F passed as_mesh, so it fits this V)
        Fc = np.array(Ff, dtype=np.int64, copy=True)
        Ff = _remember(Fc, int(Fc.max()) + 1 if Fc.size else 0)
    return Vv, Ff


def as_polyline(
    P: ArrayLike,
    *,
    closed: bool,
    dims: Sequence[int] = (2, 3),
    min_points: int | None = None,
    name: str = "P",
) -> FloatArray:
    """Validate a polyline and return it as a ``(k, d)`` float64 array.

    Parameters
    ----------
    P : (k, d) array_like of float
        Points in order, ``d`` in ``dims``. A closed curve does not repeat its
        first point at the end.
    closed : bool
        Whether the last point joins the first.
    dims : sequence of int
        Allowed ambient dimensions.
    min_points : int, optional
        Minimum number of points (default 2 open, 3 closed).
    name : str
        The argument's name, used in messages.

    Returns
    -------
    P : (k, d) numpy.ndarray of float64

    Raises
    ------
    CurveError
        On a wrong shape, too few points, or a non-finite point (``.index``).

    Examples
    --------
    >>> as_polyline([[0, 0], [1, 0], [1, 1]], closed=True).shape
    (3, 2)
    """
    if not isinstance(closed, bool | np.bool_):
        raise ParameterError(f"`closed` must be True or False, got {closed!r}", parameter="closed")
    a = to_array(P, name, CurveError)
    if a.dtype.kind not in "biuf":
        raise CurveError(f"`{name}` must be numeric, got dtype {a.dtype}")
    if a.ndim != 2 or a.shape[1] not in tuple(dims):
        want = " or ".join(f"(k, {d})" for d in dims)
        raise CurveError(f"`{name}` must have shape {want}, got {a.shape}")
    need = min_points if min_points is not None else (3 if closed else 2)
    if a.shape[0] < need:
        kind = "closed" if closed else "open"
        raise CurveError(f"`{name}` has {a.shape[0]} points; a {kind} curve needs at least {need}")
    out = np.array(a, dtype=np.float64, order="C", copy=True)
    bad = ~np.isfinite(out).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise CurveError(f"`{name}` point {i} is not finite ({out[i].tolist()})", index=i)
    return out


def as_lengths(lengths: ArrayLike, F: ArrayLike, n_vertices: int) -> tuple[FloatArray, IndexArray]:
    """Validate per-face edge lengths against a face array.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the length of the edge opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices.

    Returns
    -------
    lengths : (m, 3) numpy.ndarray of float64
    F : (m, 3) numpy.ndarray of int64

    Raises
    ------
    MeshError
        On a shape mismatch or a negative or non-finite length (names the face).

    Examples
    --------
    >>> l, F = as_lengths([[1, 1, 1]], [[0, 1, 2]], 3)
    >>> l.tolist()
    [[1.0, 1.0, 1.0]]
    """
    Ff = as_faces(F, n_vertices)
    a = to_array(lengths, "lengths", MeshError)
    if a.dtype.kind not in "biuf":
        raise MeshError(f"`lengths` must be numeric, got dtype {a.dtype}")
    if a.size == 0 and Ff.shape[0] == 0:
        return np.zeros((0, 3)), Ff
    if a.shape != Ff.shape:
        raise MeshError(f"`lengths` must have shape {Ff.shape} like `F`, got {a.shape}")
    out = np.array(a, dtype=np.float64, order="C", copy=True)
    bad = ~(np.isfinite(out) & (out >= 0)).all(axis=1)
    if bad.any():
        f = int(np.flatnonzero(bad)[0])
        raise MeshError(f"`lengths` of face {f} are invalid ({out[f].tolist()})", face=f)
    return out, Ff


def as_indices(
    idx: ArrayLike, n: int, *, name: str = "vertices", element: str = "vertex"
) -> IndexArray:
    """Validate a scalar or 1-D list of element indices in ``[0, n)``.

    Parameters
    ----------
    idx : int or (s,) array_like of int
        Indices (for example source vertices).
    n : int
        Number of elements.
    name : str
        The argument's name, used in messages.
    element : str
        What is indexed ("vertex", "face", ...), used in messages.

    Returns
    -------
    idx : (s,) numpy.ndarray of int64

    Raises
    ------
    ParameterError
        On a non-integer, negative or out-of-range index, or an empty list.

    Examples
    --------
    >>> as_indices(2, 5)
    array([2])
    """
    a = to_array(idx, name, ParameterError)
    a = np.atleast_1d(a)
    if a.ndim != 1:
        raise ParameterError(f"`{name}` must be an index or a 1-D list of indices", parameter=name)
    if a.size == 0:
        raise ParameterError(f"`{name}` is empty", parameter=name)
    if a.dtype.kind == "f" and np.all(np.isfinite(a) & (np.floor(a) == a)):
        a = a.astype(np.int64)
    if a.dtype.kind not in "iu" or a.dtype.kind == "b":
        raise ParameterError(f"`{name}` must hold integers, got {a.dtype}", parameter=name)
    bad = (a < 0) | (a >= n)
    if bad.any():
        v = int(a[bad][0])
        raise ParameterError(
            f"`{name}` holds {element} {v}, outside [0, {n})",
            parameter=name,
            **{"vertex" if element == "vertex" else "index": v},
        )
    return np.ascontiguousarray(a, dtype=np.int64)


def as_vertex_values(u: ArrayLike, n: int, *, name: str = "u") -> FloatArray:
    """Validate a per-vertex scalar or vector field with ``n`` rows.

    Parameters
    ----------
    u : (n,) or (n, c) array_like of float
        Values at the vertices.
    n : int
        Number of vertices.
    name : str
        The argument's name, used in messages.

    Returns
    -------
    u : (n,) or (n, c) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        On a wrong length or a non-finite value (names the vertex).

    Examples
    --------
    >>> as_vertex_values([1, 2, 3], 3)
    array([1., 2., 3.])
    """
    a = to_array(u, name, ParameterError)
    if a.dtype.kind not in "biuf":
        raise ParameterError(f"`{name}` must be numeric, got dtype {a.dtype}", parameter=name)
    if a.ndim not in (1, 2) or a.shape[0] != n:
        raise ParameterError(
            f"`{name}` must have {n} rows (one per vertex), got shape {a.shape}", parameter=name
        )
    out = np.array(a, dtype=np.float64, order="C", copy=True)
    fin = np.isfinite(out) if out.ndim == 1 else np.isfinite(out).all(axis=1)
    if not fin.all():
        v = int(np.flatnonzero(~fin)[0])
        raise ParameterError(f"`{name}` at vertex {v} is not finite", parameter=name, vertex=v)
    return out


def as_option(value: Any, choices: Sequence[str], name: str) -> str:
    """Check that ``value`` is one of ``choices``; the error lists them.

    Parameters
    ----------
    value : str
        The option given.
    choices : sequence of str
        The allowed values.
    name : str
        The parameter's name.

    Returns
    -------
    value : str

    Raises
    ------
    ParameterError
        If ``value`` is not one of ``choices``.

    Examples
    --------
    >>> as_option("voronoi", ("voronoi", "barycentric"), "kind")
    'voronoi'
    """
    if not isinstance(value, str) or value not in choices:
        opts = ", ".join(repr(c) for c in choices)
        raise ParameterError(f"`{name}` must be one of {opts}; got {value!r}", parameter=name)
    return value


def _as_real(x: Any, name: str) -> float:
    """``x`` as a finite float: a real number (int, float, NumPy scalar or 0-d array).

    Strings, bytes, bools and everything else are refused, although
    ``float("0.1")`` would succeed: a parameter given as text is a mistake
    upstream (a CLI or config value left unparsed), not a number.
    """
    if isinstance(x, np.ndarray) and x.ndim == 0:
        x = x[()]
    if isinstance(x, bool | np.bool_) or not isinstance(x, numbers.Real):
        raise ParameterError(f"`{name}` must be a number, got {x!r}", parameter=name)
    try:
        v = float(x)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(
            f"`{name}` must be a finite number, got {x!r}", parameter=name
        ) from None
    if not np.isfinite(v):
        raise ParameterError(f"`{name}` must be finite, got {v}", parameter=name)
    return v


def as_real(x: Any, name: str) -> float:
    """Return ``x`` as a finite float (any sign) or raise :class:`ParameterError`.

    Parameters
    ----------
    x : float
        The value: an int, float, NumPy real scalar or 0-d array; a string
        such as ``"0.1"``, a bool or None is refused.
    name : str
        The parameter's name.

    Returns
    -------
    x : float

    Raises
    ------
    ParameterError
        If ``x`` is not a finite real number.

    Examples
    --------
    >>> as_real(-2, "center")
    -2.0
    """
    return _as_real(x, name)


def as_flag(x: Any, name: str) -> bool:
    """Return ``x`` as a Python bool if it is one (NumPy bools included), else raise.

    Parameters
    ----------
    x : bool
        The value; ``0``, ``1``, ``"no"``, None and every other non-bool are
        refused (``bool("no")`` is True, which is how ``robust="no"`` used to
        turn a feature on).
    name : str
        The parameter's name.

    Returns
    -------
    x : bool

    Raises
    ------
    ParameterError
        If ``x`` is not a ``bool`` or ``numpy.bool_``.

    Examples
    --------
    >>> as_flag(np.True_, "robust")
    True
    """
    if not isinstance(x, bool | np.bool_):
        raise ParameterError(f"`{name}` must be True or False, got {x!r}", parameter=name)
    return bool(x)


def as_positive(x: Any, name: str) -> float:
    """Return ``x`` as a finite float ``> 0`` or raise :class:`ParameterError`.

    Parameters
    ----------
    x : float
        The value.
    name : str
        The parameter's name.

    Returns
    -------
    x : float

    Raises
    ------
    ParameterError
        If ``x`` is not a finite positive number.

    Examples
    --------
    >>> as_positive(0.5, "dt")
    0.5
    """
    v = _as_real(x, name)
    if v <= 0:
        raise ParameterError(f"`{name}` must be positive, got {v}", parameter=name)
    return v


def as_nonnegative(x: Any, name: str) -> float:
    """Return ``x`` as a finite float ``>= 0`` or raise :class:`ParameterError`.

    Parameters
    ----------
    x : float
        The value.
    name : str
        The parameter's name.

    Returns
    -------
    x : float

    Raises
    ------
    ParameterError
        If ``x`` is negative or not finite.

    Examples
    --------
    >>> as_nonnegative(0, "weight")
    0.0
    """
    v = _as_real(x, name)
    if v < 0:
        raise ParameterError(f"`{name}` must be non-negative, got {v}", parameter=name)
    return v


def as_count(x: Any, name: str, *, minimum: int = 0) -> int:
    """Return ``x`` as a Python int ``>= minimum`` or raise :class:`ParameterError`.

    Parameters
    ----------
    x : int
        The value (any integer type; whole floats are refused).
    name : str
        The parameter's name.
    minimum : int
        The smallest allowed value.

    Returns
    -------
    x : int

    Raises
    ------
    ParameterError
        If ``x`` is not an integer or is below ``minimum``.

    Examples
    --------
    >>> as_count(3, "steps", minimum=1)
    3
    """
    if isinstance(x, bool | np.bool_) or not isinstance(x, int | np.integer):
        raise ParameterError(f"`{name}` must be an integer, got {x!r}", parameter=name)
    v = int(x)
    if v < minimum:
        raise ParameterError(f"`{name}` must be at least {minimum}, got {v}", parameter=name)
    return v
