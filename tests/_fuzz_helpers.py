"""Shared machinery for the reliability tests (issue 8).

* a table-driven caller that can invoke every public ``(V, F)``, ``(F, n)``,
  ``(lengths, F, n)`` and polyline function of ``ddgkit.__all__`` with the few
  required extra arguments filled in (:data:`EXTRAS`, :data:`FOLLOW_UP`);
* batteries of bad array inputs, each with the text its error must contain;
* :func:`guarded`, which runs one call under a wall-clock timeout and an
  allocation cap and classifies what happened.

Choice of guard (issue 8 item 6): the cases are tiny and there are thousands
of them, so a process pool (one fork + pickling per case) would cost more than
the cases themselves. :func:`guarded` therefore runs in-process under
``signal.setitimer`` (a hang becomes a :class:`CaseTimeout`, raised in the
main thread between bytecodes; NumPy's C loops on these tiny inputs finish in
microseconds, so the timer fires promptly) and ``tracemalloc`` (NumPy reports
its data allocations to tracemalloc, so a header bomb that allocates
gigabytes is seen as a peak far above the cap, even though the allocation may
succeed on a large machine). A true segfault would kill pytest itself, which
fails the run loudly, and ``RLIMIT_AS`` is set for the fuzz files'
subprocess smoke test as a second line (see test_reliability_fuzz.py).
"""

from __future__ import annotations

import contextlib
import inspect
import io
import math
import os
import signal
import sys
import tempfile
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

import ddgkit as ddg
from ddgkit.errors import DDGError

# -- classification of the public API ------------------------------------------------


def public_callables() -> dict[str, Callable]:
    """Every callable in ``ddgkit.__all__`` except the exception classes."""
    out = {}
    for name in ddg.__all__:
        obj = getattr(ddg, name)
        if not callable(obj):
            continue
        if isinstance(obj, type) and issubclass(obj, BaseException):
            continue
        out[name] = obj
    return out


#: result types (NamedTuples, dataclasses) that are not functions of user input
RESULT_TYPES = {
    "EdgeTopology", "Halfedges", "VertexRings", "ConnectedComponents", "Orientation",
    "IntrinsicTriangulation", "LaplaceOperators", "GaussBonnet", "PrincipalCurvatures",
    "CurveFrame", "L0Schedule", "Eigenpairs", "ConvergenceStudy",
}


def kind_of(name: str, obj: Callable) -> str | None:
    """'VF', 'F', 'LF', 'P' or None from the names of the leading parameters."""
    if name in RESULT_TYPES:
        return None
    try:
        params = list(inspect.signature(obj).parameters.values())
    except (TypeError, ValueError):
        return None
    names = [p.name for p in params]
    kw = {p.name for p in params if p.kind is p.KEYWORD_ONLY}
    if names[:2] == ["V", "F"]:
        return "VF"
    if names[:1] == ["F"] and "n_vertices" in kw:
        return "F"
    if names[:2] == ["lengths", "F"] and "n_vertices" in kw:
        return "LF"
    if names[:1] == ["P"]:
        return "P"
    if names[:3] == ["path", "V", "F"]:
        return "pathVF"
    return None


#: required (or needed-to-be-quick) extra arguments, as ``n -> (args, kwargs)``;
#: ``n`` is the vertex (or point) count of the input being passed
EXTRAS: dict[str, Callable[[int], tuple[tuple, dict]]] = {
    # smoothing / heat / fairing
    "explicit_smoothing": lambda n: ((), {"dt": 1e-4}),
    "ImplicitSmoothingSolver": lambda n: ((), {"dt": 1e-3}),
    "implicit_smoothing": lambda n: ((), {"dt": 1e-3}),
    "mean_curvature_flow": lambda n: ((), {"dt": 1e-3}),
    "FairingSolver": lambda n: ((), {"weight": 1.0}),
    "fairing": lambda n: ((), {"weight": 1.0}),
    "HeatSolver": lambda n: ((), {"dt": 1e-2}),
    "HeatDiffusionSolver": lambda n: ((), {"dt": 1e-2}),
    "heat_diffusion": lambda n: ((np.linspace(0, 1, max(n, 0)),), {"t": 1e-2}),
    # spectral (k small so the dense path is used on tiny meshes)
    "LaplacianEigensolver": lambda n: ((), {}),
    "LaplacianEigenpairsSolver": lambda n: ((), {}),
    "laplacian_eigenpairs": lambda n: ((3,), {}),
    "spectral_filter": lambda n: ((np.linspace(0, 1, max(n, 0)), lambda lam: 1 / (1 + lam)),
                                  {"k": 3}),
    "low_pass_filter": lambda n: ((np.linspace(0, 1, max(n, 0)),), {"k": 3}),
    "heat_kernel_filter": lambda n: ((np.linspace(0, 1, max(n, 0)),), {"t": 1e-2, "k": 3}),
    "spectral_reconstruction": lambda n: ((), {"k": 3}),
    "heat_kernel_signature": lambda n: (([0.1, 1.0],), {"k": 3}),
    "spectral_heat": lambda n: ((np.linspace(0, 1, max(n, 0)),), {"times": [0.1], "k": 3}),
    # denoising (few iterations)
    "bilateral_denoise": lambda n: ((), {"iterations": 1}),
    "l0_denoise": lambda n: ((), {"beta_max": 1e-2}),
    # sources
    "delta_function": lambda n: (([0],), {}),
    "dijkstra_distance": lambda n: (([0],), {}),
    "fast_marching_distance": lambda n: (([0],), {}),
    "exact_geodesic_distance": lambda n: (([0],), {}),
    "heat_method_distance": lambda n: (([0],), {}),
    "signed_heat_distance": lambda n: ((), {"points": [0]}),  # a curve needs the mesh's edges
    "geodesic_path": lambda n: ((np.linspace(0, 1, max(n, 0)), max(n - 1, 0)), {}),
    "isolines": lambda n: ((np.linspace(0, 1, max(n, 0)), 3), {}),
    # tangent vectors (issue 26)
    "tangent_vectors_to_complex": lambda n: ((np.zeros((max(n, 0), 3)),), {}),
    "complex_to_tangent_vectors": lambda n: ((np.zeros(max(n, 0), dtype=complex),), {}),
    "vector_heat_transport": lambda n: (([0], [1j]), {}),
    "vector_heat_extend": lambda n: (([0], [1.0]), {}),
    "log_map": lambda n: ((0,), {}),
    "trace_geodesic": lambda n: ((0, 0.1j), {}),
    "flip_geodesic_path": lambda n: ((0, min(1, max(n - 1, 0))), {}),
    # rendering: tiny images; overlays (issue 26)
    "tangent_arrows": lambda n: ((np.zeros((max(n, 0), 3)),), {}),
    "path_segments": lambda n: ((np.zeros((1, 3)),), {}),
    "render_mesh": lambda n: ((), {"width": 24, "height": 16, "supersample": 1}),
    "render_fields": lambda n: (({"x": np.zeros(max(n, 0))},), {"width": 64, "height": 64}),
    "viewer_html": lambda n: ((), {}),
    "render_mesh_png": lambda n: ((), {"width": 24, "height": 16, "supersample": 1}),
    "render_fields_png": lambda n: (({"x": np.zeros(max(n, 0))},), {"width": 64, "height": 64}),
    # curves
    "resample_arclength": lambda n: ((8,), {}),
    "CurveSmoother": lambda n: ((), {"dt": 1e-3}),
    "smooth_curve": lambda n: ((), {"dt": 1e-3}),
    "constrained_fairing": lambda n: ((), {"fixed": [0, 1, 2]}),
    # summary
    "mesh_summary": lambda n: ((), {}),
    # point clouds (``P`` is a point cloud there, not a polyline)
    "orient_normals": lambda n: ((np.tile([0.0, 0.0, 1.0], (max(n, 0), 1)),), {}),
    "point_cloud_eigenpairs": lambda n: ((3,), {}),
    "point_cloud_heat_distance": lambda n: (([0],), {}),
    "point_cloud_smoothing": lambda n: ((), {"dt": 1e-3}),
    "render_points": lambda n: ((), {"width": 24, "height": 16, "supersample": 1}),
    # curves that need a plane or a closed curve get those inputs (see CURVE_INPUT)
}

#: functions whose ``P`` is a point cloud, not a polyline (no ``closed`` argument)
POINT_CLOUD_FUNCS = {
    "as_points", "k_nearest_neighbors", "pca_normals", "orient_normals",
    "point_cloud_triangles", "point_cloud_triangulation", "point_cloud_laplacian",
    "PointCloudHeatSolver", "point_cloud_heat_distance", "point_cloud_eigenpairs",
    "point_cloud_smoothing", "render_points", "point_tangent_bases",
}

#: polyline functions that only accept plane curves or closed curves
PLANE_CURVES = {"curve_normals", "turning_number", "total_turning"}
CLOSED_CURVES = {"turning_number"}

#: what to call on a constructed solver object to get an output, ``(obj, n) -> value``
FOLLOW_UP: dict[str, Callable[[Any, int], Any]] = {
    "HeatMethodDistanceSolver": lambda s, n: s.distance([0]),
    "FastMarchingDistanceSolver": lambda s, n: s.distance([0]),
    "SignedHeatSolver": lambda s, n: s.distance(points=[0]),
    "ExactGeodesicSolver": lambda s, n: s.distance([0]),
    "HeatSolver": lambda s, n: s.step(np.linspace(0, 1, n)),
    "HeatDiffusionSolver": lambda s, n: s.step(np.linspace(0, 1, n)),
    "ImplicitSmoothingSolver": lambda s, n: s.step(s_V(s, n)),
    "FairingSolver": lambda s, n: s.solve(s_V(s, n)),
    "LaplacianEigensolver": lambda s, n: s.eigenpairs(3),
    "LaplacianEigenpairsSolver": lambda s, n: s.eigenpairs(3),
    "CurveSmoother": lambda s, n: s.step(s_P(s, n)),
    "EdgeFlipGeodesicSolver": lambda s, n: s.path(0, min(1, max(n - 1, 0))),
    # point clouds: distance and the vector heat queries (issue 27)
    "PointCloudHeatSolver": lambda s, n: (s.distance([0]), s.transport([0], [1j]),
                                          s.extend([0], [2.0]), s.log_map(0)),
    # the view's attributes are the functions: degenerate meshes must stay finite there too
    "Mesh": lambda m, n: (m.vertex_normals, m.vertex_areas, m.gaussian_curvature,
                          m.mean_curvature, m.cotan_laplacian, m.mass_matrix),
}

_CURRENT: dict[str, np.ndarray] = {}


def s_V(solver: Any, n: int) -> np.ndarray:  # the V the solver was built from
    return _CURRENT["V"]


def s_P(solver: Any, n: int) -> np.ndarray:
    return _CURRENT["P"]


#: functions whose output has one row per vertex (or point), checked for length #V
PER_VERTEX = {
    "boundary_vertex_mask", "vertex_areas", "vertex_areas_intrinsic", "vertex_normals",
    "vertex_vector_areas", "angle_defect", "angle_defect_intrinsic",
    "boundary_geodesic_curvature", "boundary_geodesic_curvature_intrinsic",
    "gaussian_curvature", "gaussian_curvature_intrinsic", "mean_curvature_normal",
    "integrated_mean_curvature", "mean_curvature", "explicit_smoothing", "implicit_smoothing",
    "mean_curvature_flow", "fairing", "constrained_fairing", "bilateral_denoise", "l0_denoise",
    "low_pass_filter", "heat_kernel_filter", "spectral_reconstruction", "spectral_filter",
    "delta_function", "dijkstra_distance", "fast_marching_distance", "heat_method_distance",
    "HeatMethodDistanceSolver", "FastMarchingDistanceSolver", "HeatSolver",
    "HeatDiffusionSolver", "ImplicitSmoothingSolver", "FairingSolver", "heat_kernel_signature",
    "vector_heat_transport", "vector_heat_extend", "log_map", "tangent_vectors_to_complex",
    "complex_to_tangent_vectors", "signed_heat_distance", "SignedHeatSolver",
    "exact_geodesic_distance", "ExactGeodesicSolver",
}

#: functions allowed to return +inf (distance to a vertex no source reaches)
MAY_BE_INF = {
    "dijkstra_distance", "fast_marching_distance", "heat_method_distance",
    "HeatMethodDistanceSolver", "FastMarchingDistanceSolver",
    "signed_heat_distance", "SignedHeatSolver",
    "exact_geodesic_distance", "ExactGeodesicSolver",
}

#: slow or side-effecting callables left out of the exhaustive walks (reason)
SKIP: dict[str, str] = {}

#: file suffix for the ``(path, V, F)`` writers
SUFFIXES = {"write_off": "off", "write_obj": "obj", "write_ply": "ply", "write_stl": "stl",
            "write_mesh": "obj", "write_viewer": "html", "render_mesh_png": "png",
            "render_fields_png": "png"}


def call(name: str, obj: Callable, kind: str, a: Any, b: Any = None, n: int | None = None,
         tmp_path: Any = None) -> Any:
    """Call ``obj`` on input ``(a, b)`` of ``kind`` with the table's extras."""
    if n is None:
        try:
            n = len(a)
        except TypeError:
            n = 0
    args, kwargs = EXTRAS.get(name, lambda n: ((), {}))(n)
    if kind == "VF":
        _CURRENT["V"] = a
        out = obj(a, b, *args, **kwargs)
    elif kind == "F":
        out = obj(a, *args, n_vertices=n, **kwargs)
    elif kind == "LF":
        out = obj(a, b, *args, n_vertices=n, **kwargs)
    elif kind == "P":
        _CURRENT["P"] = a
        if name in CLOSED_CURVES:
            kwargs = {**kwargs, "closed": True}
        out = obj(a, *args, **kwargs)
    elif kind == "pathVF":
        out = obj(tmp_path / f"out_{name}.{SUFFIXES.get(name, 'dat')}", a, b, *args, **kwargs)
    else:  # pragma: no cover
        raise AssertionError(kind)
    if name in FOLLOW_UP:
        out = FOLLOW_UP[name](out, n)
    return out


def arrays_in(value: Any) -> list[np.ndarray]:
    """Every float array inside a result (tuples, NamedTuples, dataclasses, sparse)."""
    found: list[np.ndarray] = []

    def walk(v: Any) -> None:
        if isinstance(v, np.ndarray):
            if v.dtype.kind in "fc":
                found.append(v)
        elif sp.issparse(v):
            found.append(np.asarray(v.data))
        elif isinstance(v, tuple | list):
            for x in v:
                walk(x)
        elif isinstance(v, dict):
            for x in v.values():
                walk(x)
        elif isinstance(v, float | np.floating):
            found.append(np.asarray([v]))
        elif hasattr(v, "__dataclass_fields__"):
            for f in v.__dataclass_fields__:
                walk(getattr(v, f))

    walk(value)
    return found


def first_rows(value: Any) -> int | None:
    """Leading dimension of the main output (first array of a tuple)."""
    if isinstance(value, np.ndarray):
        return value.shape[0] if value.ndim else None
    if sp.issparse(value):
        return value.shape[0]
    if isinstance(value, tuple) and value:
        return first_rows(value[0])
    return None


# -- bad inputs ------------------------------------------------------------------------


@dataclass
class Bad:
    """One bad input and the text (regex) its error message must contain."""

    label: str
    V: Any
    F: Any
    names: str  # regex alternatives, e.g. r"face 3\b|`F`"
    extra: dict = field(default_factory=dict)


def base_mesh() -> tuple[np.ndarray, np.ndarray]:
    """A small closed mesh (icosphere, 42 vertices, 80 faces)."""
    return ddg.icosphere(1.0, 1)


def bad_vf(V: np.ndarray, F: np.ndarray) -> list[Bad]:
    """The battery of bad ``(V, F)`` inputs of issue 8 (face 3 is the culprit)."""
    n = len(V)
    out = []

    def with_face(val: Any, dtype: Any = np.int64) -> np.ndarray:
        G = F.astype(dtype).copy()
        G[3, 2] = val
        return G

    out.append(Bad("index > n", V, with_face(n + 5), r"face 3\b"))
    out.append(Bad("index == n", V, with_face(n), r"face 3\b"))
    out.append(Bad("negative index", V, with_face(-1), r"face 3\b"))
    out.append(Bad("huge uint64", V, with_face(2**63 + 5, np.uint64), r"face 3\b"))
    out.append(Bad("huge int64", V, with_face(2**62), r"face 3\b"))
    out.append(Bad("non-integral float", V, with_face(1.5, np.float64), r"face 3\b"))
    out.append(Bad("nan index", V, with_face(np.nan, np.float64), r"face 3\b"))
    out.append(Bad("quads", V, np.hstack([F, F[:, :1]]), r"`F`|\bF\b"))
    out.append(Bad("1-D faces", V, F.ravel(), r"`F`|\bF\b"))
    out.append(Bad("3-D faces", V, F[None], r"`F`|\bF\b"))
    out.append(Bad("ragged faces", V, [[0, 1, 2], [0, 1]], r"`F`|\bF\b"))
    out.append(Bad("string faces", V, "0 1 2", r"`F`|\bF\b"))
    out.append(Bad("None faces", V, None, r"`F`|\bF\b"))
    out.append(Bad("bool faces", V, F.astype(bool), r"`F`|\bF\b"))
    W = V.copy()
    W[F[3, 1]] = np.nan
    out.append(Bad("nan vertex", W, F, rf"\b{F[3, 1]}\b"))
    W = V.copy()
    W[F[3, 1]] = np.inf
    out.append(Bad("inf vertex", W, F, rf"\b{F[3, 1]}\b"))
    out.append(Bad("1-D vertices", V.ravel(), F, r"`V`|\bV\b"))
    out.append(Bad("(n, 4) vertices", np.hstack([V, V[:, :1]]), F, r"`V`|\bV\b"))
    out.append(Bad("3-D vertices", V[None], F, r"`V`|\bV\b"))
    out.append(Bad("empty vertices", np.zeros((0, 3)), F, r"face 0\b|`V`"))
    out.append(Bad("ragged vertices", [[0, 0, 0], [1, 0]], [[0, 1, 1]], r"`V`|\bV\b"))
    out.append(Bad("string vertices", "abc", F, r"`V`|\bV\b"))
    out.append(Bad("None vertices", None, F, r"`V`|\bV\b"))
    out.append(Bad("complex vertices", V.astype(complex), F, r"`V`|\bV\b"))
    return out


def bad_f(F: np.ndarray, n: int) -> list[Bad]:
    """Face-only battery for ``f(F, *, n_vertices)`` functions (the V slot is n)."""
    return [Bad(b.label, n, b.F, b.names) for b in bad_vf(np.zeros((n, 3)), F)
            if "vert" not in b.label]


def bad_lengths(L: np.ndarray, F: np.ndarray, n: int) -> list[Bad]:
    """Battery for ``f(lengths, F, *, n_vertices)``: bad F (as above) and bad lengths."""
    out = [Bad(b.label, L, b.F, b.names) for b in bad_vf(np.zeros((n, 3)), F)
           if "vert" not in b.label]

    def with_len(val: float) -> np.ndarray:
        M = L.copy()
        M[3, 1] = val
        return M

    out.append(Bad("nan length", with_len(np.nan), F, r"face 3\b"))
    out.append(Bad("inf length", with_len(np.inf), F, r"face 3\b"))
    out.append(Bad("negative length", with_len(-1.0), F, r"face 3\b"))
    out.append(Bad("lengths wrong shape", L[:-1], F, r"`lengths`|lengths"))
    out.append(Bad("lengths 1-D", L.ravel(), F, r"`lengths`|lengths"))
    out.append(Bad("lengths string", "abc", F, r"`lengths`|lengths"))
    out.append(Bad("lengths None", None, F, r"`lengths`|lengths"))
    return out


def bad_polylines(P: np.ndarray) -> list[Bad]:
    """Battery for polyline functions (point 3 is the culprit where one exists)."""
    out = []
    Q = P.copy()
    Q[3, 1] = np.nan
    out.append(Bad("nan point", Q, None, r"point 3\b"))
    Q = P.copy()
    Q[3, 0] = -np.inf
    out.append(Bad("inf point", Q, None, r"point 3\b"))
    out.append(Bad("1-D", P.ravel(), None, r"`P`|\bP\b"))
    out.append(Bad("3-D", P[None], None, r"`P`|\bP\b"))
    out.append(Bad("(k, 4)", np.hstack([P, P]), None, r"`P`|\bP\b"))
    out.append(Bad("(k, 1)", P[:, :1], None, r"`P`|\bP\b"))
    out.append(Bad("empty", np.zeros((0, 3)), None, r"`P`|\bP\b"))
    out.append(Bad("one point", P[:1], None, r"`P`|\bP\b"))
    out.append(Bad("ragged", [[0, 0, 0], [1, 0]], None, r"`P`|\bP\b"))
    out.append(Bad("string", "abc", None, r"`P`|\bP\b"))
    out.append(Bad("None", None, None, r"`P`|\bP\b"))
    out.append(Bad("complex", P.astype(complex), None, r"`P`|\bP\b"))
    return out


# -- guarded execution -----------------------------------------------------------------


class CaseTimeout(BaseException):
    """A case ran past its time budget (BaseException so no `except Exception` eats it)."""


@dataclass
class Outcome:
    """What a guarded call did."""

    status: str  # "ok", "ddg", "oserror", "other", "timeout", "memory"
    value: Any = None
    exc: BaseException | None = None
    printed: str = ""
    peak: int = 0


@contextlib.contextmanager
def time_limit(seconds: float):
    """Raise :class:`CaseTimeout` in the main thread after ``seconds``."""

    def handler(signum, frame):  # noqa: ARG001
        raise CaseTimeout(f"case exceeded {seconds} s")

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


@contextlib.contextmanager
def capture_fds(sink: io.StringIO):
    """Capture what C code writes to file descriptors 1 and 2 (e.g. CHOLMOD warnings)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 1)
        os.dup2(tmp.fileno(), 2)
        try:
            yield
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            tmp.seek(0)
            sink.write(tmp.read().decode("latin-1"))


def guarded(fn: Callable[[], Any], *, seconds: float = 10.0, max_bytes: int | None = None,
            allow_os_error: bool = False, fds: bool = True) -> Outcome:
    """Run ``fn()`` under a time limit and (optionally) a traced-allocation cap.

    Output printed to stdout/stderr, from Python (``sys.stdout``) or from C
    libraries (file descriptors 1 and 2, with ``fds``), is captured and
    returned, so callers can assert that nothing was printed.
    """
    buf = io.StringIO()
    tracing = max_bytes is not None
    if tracing:
        tracemalloc.start()
    fd_ctx = capture_fds(buf) if fds else contextlib.nullcontext()
    try:
        with time_limit(seconds), fd_ctx, contextlib.redirect_stdout(buf), \
                contextlib.redirect_stderr(buf):
            try:
                value = fn()
            except DDGError as exc:
                out = Outcome("ddg", exc=exc)
            except OSError as exc:
                out = Outcome("oserror" if allow_os_error else "other", exc=exc)
            except MemoryError as exc:
                out = Outcome("memory", exc=exc)
            except CaseTimeout as exc:
                out = Outcome("timeout", exc=exc)
            except Exception as exc:  # noqa: BLE001 - classified, reported by the caller
                out = Outcome("other", exc=exc)
            else:
                out = Outcome("ok", value=value)
    except CaseTimeout as exc:  # fired outside the inner try (rare)
        out = Outcome("timeout", exc=exc)
    finally:
        if tracing:
            _, peak = tracemalloc.get_traced_memory()
            tracemalloc.stop()
    out.printed = buf.getvalue()
    if tracing:
        out.peak = peak
        if peak > max_bytes and out.status != "timeout":
            out = Outcome("memory", value=out.value, exc=out.exc, printed=out.printed, peak=peak)
    return out


def describe(o: Outcome) -> str:
    """One line for assertion messages."""
    if o.exc is not None:
        return f"{o.status}: {type(o.exc).__name__}: {str(o.exc)[:200]}"
    return f"{o.status}: returned {type(o.value).__name__}"


def all_finite(value: Any, allow_inf: bool = False) -> bool:
    """No NaN anywhere; no inf unless ``allow_inf`` (then only +inf)."""
    for a in arrays_in(value):
        if np.isnan(a).any():
            return False
        if not allow_inf and np.isinf(a).any():
            return False
        if allow_inf and np.isneginf(a).any():
            return False
    return True


def finite_scalar(x: Any) -> bool:
    return isinstance(x, int | float | np.number) and math.isfinite(float(x))
