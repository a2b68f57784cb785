r"""A verification lab: how well each discrete quantity approximates its smooth one.

For every discrete quantity ddgkit computes, :func:`convergence_study` meshes
an analytic surface (or curve) with a known closed form at a sequence of
refinements, measures the error, and reports the observed order of
convergence

.. math:: p_j = \frac{\log(e_{j-1} / e_j)}{\log(h_{j-1} / h_j)},

where ``h`` is the mean edge length (or the curve's edge length). Errors are
relative to the size of the exact quantity: the *L2* error is the
area-weighted RMS of the pointwise error (``sqrt(sum A_i e_i^2 / sum A_i)``),
the *Linf* error its maximum.

Surfaces: the sphere (``K = H = 1``), an ellipsoid (pointwise closed
forms), a torus (``K`` changes sign), a catenoid (minimal, ``H = 0``), an open
cylinder (``K = 0``, ``H = 1/2``, known principal directions) and a flat disk
(``K = H = 0``, Euclidean geodesic distance). Curves: circle, ellipse, helix.

Mesh families show the effect of mesh quality:

``regular``
    Icospheres (and uniform parameter grids for the torus, catenoid and
    cylinder; concentric rings for the flat disk).
``jittered``
    The same vertices moved tangentially at random (seeded) and put back on
    the surface: by up to 30 % of the edge length on the sphere, 15 % of the
    parameter spacing on the grids (below the 1/6 that could fold a
    triangle), and 30 % on the disk, which is then re-triangulated (Delaunay).
    The connectivity stays regular but the triangles are irregular.
``uv``
    Latitude-longitude spheres, whose triangles become needles at the poles.
``delaunay``
    The jittered meshes, with the operator built on the intrinsic Delaunay
    triangulation (for the Laplacian-based quantities).

What the literature establishes, and the lab's tests pin (see
``tests/test_verify.py``): cotan mean curvature with mixed Voronoi areas is
second order on regular sphere meshes (Xu 2004; STYLE.md 4.9) and does *not*
converge pointwise on irregular ones (Hildebrandt, Polthier and Wardetzky
2006 prove only weak convergence); barycentric-area pointwise curvature does
not converge even on the icosphere; Dijkstra distances on the edge graph do
not converge (metrication error); fast marching is first order; discrete
curve curvatures converge at second order on circles and helices.

Convergent curvature (SCOPE K3): the rows ``K_*``, ``H_*``, ``principal_*`` and
``principal_directions_*`` with the suffix ``jet`` (osculating jets, degree 3,
2-rings), ``jet4`` (degree 4, 3-rings), ``normal_cycle`` (normal-cycle measure,
its default: smooth ball of radius ``0.7 sqrt(h_v s)``, tapered at boundaries),
``normal_cycle_3h`` (the same with ``r = 3`` mean edge lengths, a fixed multiple
of ``h``, untapered) and ``igl`` (libigl's ``principal_curvature``, its default
5-ring quadric fit; only when libigl is installed) put the convergent
estimators on the families where the cotan rows read "n/c" (jittered sphere,
cylinder and ellipsoid) and on regular meshes. Errors are taken over the same
vertices as the cotan rows (all but the boundary vertices). Jets are second
order (degree 3) and third to fourth order (degree 4) on all of them; the
normal-cycle default is first order in L2 and Linf (its ball grows like
``sqrt(h)`` relative to ``h``), while ``r = 3 h`` levels off at a few per cent
(its ball-boundary error ``h / r`` does not shrink).

Tangent vectors (SCOPE V6): ``transport`` is the vector heat transport of the
north pole's basis vector against parallel transport along great circles
(angle error); ``log_map`` the affine vector heat log map against the exact
one (the Euclidean offset on the flat disk; great-circle distance times the
initial bearing on the sphere). Measured: the log map is second order on the
disk (L2 2.5, Linf 2.0, regular and jittered) and about first order on the
sphere (L2 1.0-1.9, Linf 0.9-1.7); transport is first order on the sphere up
to level 4 (L2 0.9-1.1 regular and jittered), and on the regular level 5
icosphere its far field (geodesic distance above 1) gets worse with the
default ``t = h^2`` (max 0.012 rad against 0.006 at level 4): there the heat
is ``exp(-d^2 / 4t)`` small; ``t = 4 h^2`` gives 0.002 rad.
``geodesic_{heat,heat_refine,fmm}_polyhedral`` measure the approximate distances
against the exact polyhedral distance on the same mesh (SCOPE G1,
:func:`~ddgkit.exact_geodesic_distance`), on surfaces without a closed-form
distance (jittered ellipsoid and torus): each method's own error, apart from
the mesh's. Measured L2 (ellipsoid levels 2-5): fast marching 6.9e-3 to
1.1e-3 (first order), the heat method 4.3e-2 to 1.4e-2, with ``refine=True``
2.3e-2 to 9.7e-3 (below the plain heat method at every level; torus alike).
``geodesic_flipout`` is the length of FlipOut paths (SCOPE V4) from one vertex
to eight others against the exact distance: second order on the sphere
(measured L2 8.2e-3, 2.0e-3, 5.3e-4, 1.5e-4 on icospheres 2-5, orders 1.9-2.0,
the inscribed polyhedron's distance) and exact to rounding on the flat disk
(errors below 1e-14, so its orders are noise).

Examples
--------
>>> s = convergence_study("H_cotan", surface="sphere", family="regular", levels=(1, 2, 3))
>>> bool(s.orders_linf[-1] > 1.8)
True
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._typing import FloatArray, IndexArray
from ._validate import as_option
from .errors import ParameterError

__all__ = [
    "ConvergenceStudy",
    "convergence_study",
    "verify",
    "verification_table",
    "plot_convergence",
    "SURFACE_QUANTITIES",
    "CURVE_QUANTITIES",
]


# --------------------------------------------------------------------------------------
# analytic surfaces: mesh + closed forms at the vertices
# --------------------------------------------------------------------------------------


@dataclass
class _Surface:
    V: FloatArray
    F: IndexArray
    N: FloatArray  # exact outward unit normals at the vertices
    K: FloatArray  # exact Gaussian curvature
    H: FloatArray  # exact mean curvature (outward)
    area: float
    interior: np.ndarray  # vertices where errors are measured (not on the boundary)
    extra: dict[str, Any] = field(default_factory=dict)


def _mean_edge(V: FloatArray, F: IndexArray) -> float:
    from .geometry.metric import face_edge_lengths

    return float(face_edge_lengths(V, F).mean())


def _jitter_on_sphere(V: FloatArray, h: float, seed: int) -> FloatArray:
    rng = np.random.default_rng(seed)
    N = V / np.linalg.norm(V, axis=1, keepdims=True)
    d = rng.uniform(-1, 1, size=V.shape)
    d -= np.einsum("ij,ij->i", d, N)[:, None] * N
    V2 = V + 0.3 * h * d
    return V2 / np.linalg.norm(V2, axis=1, keepdims=True) * np.linalg.norm(V, axis=1, keepdims=True)


def _sphere(family: str, level: int) -> _Surface:
    from .shapes import icosphere, uv_sphere

    if family == "uv":
        V, F = uv_sphere(1.0, n_lat=4 * 2**level, n_lon=8 * 2**level)
    else:
        V, F = icosphere(1.0, level)
        if family in ("jittered", "delaunay"):
            V = _jitter_on_sphere(V, _mean_edge(V, F), seed=level)
    n = V.shape[0]
    return _Surface(V, F, V.copy(), np.ones(n), np.ones(n), 4 * np.pi, np.ones(n, bool))


_ELLIPSOID = (1.4, 1.0, 0.7)


def _ellipsoid(family: str, level: int) -> _Surface:
    s = _sphere("regular" if family == "regular" else "jittered", level)
    a, b, c = _ELLIPSOID
    V = s.V * np.array(_ELLIPSOID)
    x, y, z = V.T
    g = np.stack([x / a**2, y / b**2, z / c**2], 1)
    hn = np.linalg.norm(g, axis=1)
    K = 1.0 / (a * b * c * hn**2) ** 2
    H = (a * a + b * b + c * c - (x * x + y * y + z * z)) / (2 * (a * b * c) ** 2 * hn**3)
    # Knud Thomsen's approximation would do for the area; use the exact series-free
    # value from a very fine mesh instead (computed once).
    return _Surface(V, s.F, g / hn[:, None], K, H, _ellipsoid_area(), np.ones(len(V), bool))


_ELLIPSOID_AREA: list[float] = []


def _ellipsoid_area() -> float:
    if not _ELLIPSOID_AREA:
        # closed form via Legendre's elliptic integrals (a > b > c)
        from scipy.special import ellipeinc, ellipkinc

        a, b, c = _ELLIPSOID
        phi = np.arccos(c / a)
        k2 = a * a * (b * b - c * c) / (b * b * (a * a - c * c))
        sp_ = np.sin(phi)
        area = 2 * np.pi * c * c + 2 * np.pi * a * b / sp_ * (
            ellipeinc(phi, k2) * sp_**2 + ellipkinc(phi, k2) * np.cos(phi) ** 2
        )
        _ELLIPSOID_AREA.append(float(area))
    return _ELLIPSOID_AREA[0]


_TORUS = (1.0, 0.4)


def _torus(family: str, level: int) -> _Surface:
    from .shapes import torus

    R, r = _TORUS
    nu = 12 * 2**level
    V, F = torus(R, r, n_major=nu, n_minor=max(nu // 2, 3))
    rho = np.hypot(V[:, 0], V[:, 1])
    if family in ("jittered", "delaunay"):
        rng = np.random.default_rng(level)
        u = np.arctan2(V[:, 1], V[:, 0]) + rng.uniform(-0.15, 0.15, len(V)) * 2 * np.pi / nu
        v = np.arctan2(V[:, 2], rho - R) + rng.uniform(-0.15, 0.15, len(V)) * 2 * np.pi / (nu // 2)
        rho = R + r * np.cos(v)
        V = np.stack([rho * np.cos(u), rho * np.sin(u), r * np.sin(v)], 1)
    cv = (rho - R) / r
    ring = np.stack([V[:, 0] / rho * R, V[:, 1] / rho * R, np.zeros(len(V))], 1)
    N = (V - ring) / r
    K = cv / (r * (R + r * cv))
    H = (R + 2 * r * cv) / (2 * r * (R + r * cv))
    uu = np.arctan2(V[:, 1], V[:, 0])
    sv = V[:, 2] / r
    # k1 = 1/r belongs to the meridian (around the tube): d/dv of the parametrisation
    dir1 = np.stack([-sv * np.cos(uu), -sv * np.sin(uu), cv], 1)
    return _Surface(V, F, N, K, H, 4 * np.pi**2 * R * r, np.ones(len(V), bool),
                    {"dir1": dir1})


def _catenoid(family: str, level: int) -> _Surface:
    from .shapes import cylinder

    nu = 12 * 2**level
    V0, F = cylinder(1.0, 2.0, n_around=nu, n_height=nu // 3 + 1)
    u = np.arctan2(V0[:, 1], V0[:, 0])
    v = V0[:, 2] - 1.0  # in [-1, 1]
    if family in ("jittered", "delaunay"):
        rng = np.random.default_rng(level)
        inner = np.abs(v) < 1 - 1e-12
        u = u + rng.uniform(-0.15, 0.15, len(u)) * 2 * np.pi / nu
        v = v + inner * rng.uniform(-0.15, 0.15, len(v)) * 2.0 / (nu // 3)
    ch = np.cosh(v)
    V = np.stack([ch * np.cos(u), ch * np.sin(u), v], 1)
    N = np.stack([np.cos(u) / ch, np.sin(u) / ch, -np.tanh(v)], 1)
    K = -1.0 / ch**4
    area = np.pi * (2 + np.sinh(2.0))  # 2 pi int_{-1}^{1} cosh^2 v dv
    interior = np.abs(v) < 1 - 1e-12
    return _Surface(V, F, N, K, np.zeros(len(V)), float(area), interior)


def _cylinder(family: str, level: int) -> _Surface:
    from .shapes import cylinder

    nu = 12 * 2**level
    nh = nu // 3 + 1
    V, F = cylinder(1.0, 2.0, n_around=nu, n_height=nh)
    u = np.arctan2(V[:, 1], V[:, 0])
    z = V[:, 2]
    interior = (z > 1e-12) & (z < 2.0 - 1e-12)
    if family in ("jittered", "delaunay"):
        rng = np.random.default_rng(level)
        u = u + rng.uniform(-0.15, 0.15, len(u)) * 2 * np.pi / nu
        z = z + interior * rng.uniform(-0.15, 0.15, len(z)) * 2.0 / (nh - 1)
        V = np.stack([np.cos(u), np.sin(u), z], 1)
    N = np.stack([np.cos(u), np.sin(u), np.zeros(len(u))], 1)
    dirs = np.stack([-np.sin(u), np.cos(u), np.zeros(len(u))], 1)  # direction of k1 = 1/r
    return _Surface(V, F, N, np.zeros(len(V)), np.full(len(V), 0.5), 4 * np.pi, interior,
                    {"dir1": dirs})


def _disk(family: str, level: int) -> _Surface:
    from .mesh.edges import boundary_vertex_mask
    from .shapes import disk

    V, F = disk(1.0, n_rings=3 * 2**level, jitter=0.3 if family == "jittered" else 0.0,
                seed=level)
    interior = ~boundary_vertex_mask(F, n_vertices=len(V))
    n = len(V)
    N = np.tile([0.0, 0.0, 1.0], (n, 1))
    return _Surface(V, F, N, np.zeros(n), np.zeros(n), np.pi, interior,
                    {"distance": np.linalg.norm(V[:, :2], axis=1), "source": 0})


_SURFACES: dict[str, Callable[[str, int], _Surface]] = {
    "sphere": _sphere,
    "ellipsoid": _ellipsoid,
    "torus": _torus,
    "catenoid": _catenoid,
    "cylinder": _cylinder,
    "disk": _disk,
}


# --------------------------------------------------------------------------------------
# quantities
# --------------------------------------------------------------------------------------


def _pointwise_error(approx: FloatArray, exact: FloatArray, w: FloatArray) -> tuple[float, float]:
    scale = float(np.max(np.abs(exact))) or 1.0
    e = np.abs(approx - exact) / scale
    return float(np.sqrt(np.sum(w * e * e) / np.sum(w))), float(e.max())


def _angle_error(Nh: FloatArray, N: FloatArray, w: FloatArray) -> tuple[float, float]:
    c = np.clip(np.einsum("ij,ij->i", Nh, N), -1.0, 1.0)
    e = np.arccos(c)
    return float(np.sqrt(np.sum(w * e * e) / np.sum(w))), float(e.max())


def _q_area(s: _Surface, family: str) -> tuple[float, float]:
    from .geometry.areas import total_area

    e = abs(total_area(s.V, s.F) - s.area) / s.area
    return e, e


def _normals(weighting: str) -> Callable[[_Surface, str], tuple[float, float]]:
    def q(s: _Surface, family: str) -> tuple[float, float]:
        from .geometry.areas import vertex_areas
        from .geometry.normals import vertex_normals

        i = s.interior
        Nh = vertex_normals(s.V, s.F, weighting=weighting)  # type: ignore[arg-type]
        return _angle_error(Nh[i], s.N[i], vertex_areas(s.V, s.F)[i])

    return q


def _gauss(area: str) -> Callable[[_Surface, str], tuple[float, float]]:
    def q(s: _Surface, family: str) -> tuple[float, float]:
        from .curvature.gaussian import gaussian_curvature
        from .geometry.areas import vertex_areas

        i = s.interior
        K = gaussian_curvature(s.V, s.F, area=area)  # type: ignore[arg-type]
        return _pointwise_error(K[i], s.K[i], vertex_areas(s.V, s.F)[i])

    return q


def _mean(method: str) -> Callable[[_Surface, str], tuple[float, float]]:
    def q(s: _Surface, family: str) -> tuple[float, float]:
        from .curvature.mean import mean_curvature
        from .geometry.areas import vertex_areas

        i = s.interior
        H = mean_curvature(s.V, s.F, method=method)  # type: ignore[arg-type]
        exact = s.H[i] if np.any(s.H[i]) else None
        if exact is None:  # minimal surface: error relative to the curvature scale |K|^(1/2)
            A = vertex_areas(s.V, s.F)[i]
            scale = float(np.sqrt(np.max(np.abs(s.K[i])))) or 1.0  # flat: absolute error
            e = np.abs(H[i]) / scale
            return float(np.sqrt(np.sum(A * e * e) / np.sum(A))), float(e.max())
        return _pointwise_error(H[i], exact, vertex_areas(s.V, s.F)[i])

    return q


def _q_principal(s: _Surface, family: str) -> tuple[float, float]:
    from .curvature.principal import principal_curvatures
    from .geometry.areas import vertex_areas

    i = s.interior
    pc = principal_curvatures(s.V, s.F)
    disc = np.sqrt(np.maximum(s.H**2 - s.K, 0.0))
    k1, k2 = s.H + disc, s.H - disc
    w = vertex_areas(s.V, s.F)[i]
    a = _pointwise_error(pc.k1[i], k1[i], w)
    b = _pointwise_error(pc.k2[i], k2[i], w)
    return max(a[0], b[0]), max(a[1], b[1])


def _q_principal_directions(s: _Surface, family: str) -> tuple[float, float]:
    # angle (radians) between the computed and the exact direction of k1, sign-free
    from .curvature.principal import principal_curvatures
    from .geometry.areas import vertex_areas

    i = s.interior
    d = principal_curvatures(s.V, s.F).dir1[i]
    c = np.abs(np.einsum("ij,ij->i", d, s.extra["dir1"][i]))
    e = np.arccos(np.clip(c, 0.0, 1.0))
    w = vertex_areas(s.V, s.F)[i]
    return float(np.sqrt(np.sum(w * e * e) / np.sum(w))), float(e.max())


_ESTIMATES: dict[tuple[str, int, int], Any] = {}


def _have_igl() -> bool:
    try:
        import igl  # noqa: F401
    except ImportError:
        return False
    return True


def _estimate(s: _Surface, method: str) -> Any:
    """k1, k2, dir1, dir2, H, K of one of the convergent estimators (or libigl's fit).

    The K, H and principal rows of one mesh share one estimate (a small cache).
    """
    key = (method, hash(s.V.tobytes()), hash(s.F.tobytes()))
    if key not in _ESTIMATES:
        if len(_ESTIMATES) > 8:
            _ESTIMATES.clear()
        _ESTIMATES[key] = _estimate_uncached(s, method)
    return _ESTIMATES[key]


def _estimate_uncached(s: _Surface, method: str) -> Any:
    from .curvature.jets import jet_curvatures
    from .curvature.normal_cycle import normal_cycle_curvatures

    if method == "jet":
        return jet_curvatures(s.V, s.F)
    if method == "jet4":
        return jet_curvatures(s.V, s.F, degree=4)
    if method == "normal_cycle":
        return normal_cycle_curvatures(s.V, s.F)
    if method == "normal_cycle_3h":  # a fixed multiple of h: does not converge
        return normal_cycle_curvatures(s.V, s.F, radius=3.0 * _mean_edge(s.V, s.F),
                                       boundary="cut")
    import igl  # method "igl": libigl's quadric fit, its default 5-ring

    d1, d2, k1, k2, _bad = igl.principal_curvature(
        np.ascontiguousarray(s.V), np.ascontiguousarray(s.F, dtype=np.int64)
    )
    return (k1, k2, d1, d2, 0.5 * (k1 + k2), k1 * k2)


def _fit(method: str, what: str) -> Callable[[_Surface, str], tuple[float, float]]:
    """Errors of ``what`` ("K", "H", "principal", "principal_directions") of :func:`_estimate`."""

    def q(s: _Surface, family: str) -> tuple[float, float]:
        from .geometry.areas import vertex_areas

        i = s.interior
        k1, k2, d1, _d2, H, K = _estimate(s, method)
        w = vertex_areas(s.V, s.F)[i]
        if what == "K":
            return _pointwise_error(K[i], s.K[i], w)
        if what == "H":
            return _pointwise_error(H[i], s.H[i], w)
        if what == "principal_directions":
            c = np.abs(np.einsum("ij,ij->i", d1[i], s.extra["dir1"][i]))
            e = np.arccos(np.clip(c, 0.0, 1.0))
            return float(np.sqrt(np.sum(w * e * e) / np.sum(w))), float(e.max())
        disc = np.sqrt(np.maximum(s.H**2 - s.K, 0.0))
        a = _pointwise_error(k1[i], (s.H + disc)[i], w)
        b = _pointwise_error(k2[i], (s.H - disc)[i], w)
        return max(a[0], b[0]), max(a[1], b[1])

    return q


def _operator(s: _Surface, family: str) -> tuple[Any, FloatArray]:
    from .geometry.areas import vertex_areas
    from .operators.laplacian import cotan_laplacian

    if family == "delaunay":
        from .operators.intrinsic_delaunay import intrinsic_delaunay_laplacian

        r = intrinsic_delaunay_laplacian(s.V, s.F)
        W, M = (r[0], r[1]) if isinstance(r, tuple) else (r.W, r.A)
        return W, np.asarray(M.diagonal())
    return cotan_laplacian(s.V, s.F), vertex_areas(s.V, s.F)


def _q_laplacian_z(s: _Surface, family: str) -> tuple[float, float]:
    # on the unit sphere z is an l = 1 spherical harmonic: -Delta z = 2 z, so L z = 2 z
    W, A = _operator(s, family)
    Lz = (W @ s.V[:, 2]) / A
    return _pointwise_error(Lz, 2 * s.V[:, 2], A)


def _q_eigenvalues(s: _Surface, family: str) -> tuple[float, float]:
    from .spectral import laplacian_eigenpairs

    k = 16  # l = 0..3: 1 + 3 + 5 + 7
    lam = np.sort(np.asarray(laplacian_eigenpairs(s.V, s.F, k=k).values))
    exact = np.concatenate([[l * (l + 1)] * (2 * l + 1) for l in range(4)]).astype(float)
    e = np.abs(lam[1:] - exact[1:]) / exact[1:]
    return float(np.sqrt(np.mean(e * e))), float(e.max())


def _geodesic(method: str) -> Callable[[_Surface, str], tuple[float, float]]:
    def q(s: _Surface, family: str) -> tuple[float, float]:
        from .geodesics import dijkstra_distance, fast_marching_distance, heat_method_distance
        from .geometry.areas import vertex_areas

        fn = {
            "dijkstra": dijkstra_distance,
            "fmm": fast_marching_distance,
            "heat": heat_method_distance,
        }[method]
        if "distance" in s.extra:  # flat disk: Euclidean distance from the centre
            src = int(s.extra["source"])
            d = fn(s.V, s.F, [src])
            exact = s.extra["distance"]
        else:
            src = int(np.argmax(s.V[:, 2]))
            d = fn(s.V, s.F, [src])
            x0 = s.V[src] / np.linalg.norm(s.V[src])
            exact = np.arccos(np.clip(s.V @ x0, -1, 1))
        far = exact > 0.1  # relative error away from the source singularity
        e = np.abs(d[far] - exact[far]) / exact[far]
        w = vertex_areas(s.V, s.F)[far]
        return float(np.sqrt(np.sum(w * e * e) / np.sum(w))), float(e.max())

    return q


def _polyhedral(method: str) -> Callable[[_Surface, str], tuple[float, float]]:
    """An approximate distance against the exact polyhedral distance on the same mesh.

    The reference is :func:`~ddgkit.exact_geodesic_distance` (SCOPE G1) from the
    vertex of largest ``z`` (largest ``x`` on the torus), so the row measures the
    method's own error, apart from the mesh's; relative error where the exact
    distance exceeds 0.1.
    """

    def q(s: _Surface, family: str) -> tuple[float, float]:
        from .geodesics import exact_geodesic_distance, fast_marching_distance, heat_method_distance
        from .geometry.areas import vertex_areas

        axis = 0 if "dir1" in s.extra else 2  # the torus carries its k1 directions
        src = [int(np.argmax(s.V[:, axis]))]
        exact = exact_geodesic_distance(s.V, s.F, src)
        if method == "fmm":
            d = fast_marching_distance(s.V, s.F, src)
        else:
            d = heat_method_distance(s.V, s.F, src, refine=method == "heat_refine")
        far = exact > 0.1
        e = np.abs(d[far] - exact[far]) / exact[far]
        w = vertex_areas(s.V, s.F)[far]
        return float(np.sqrt(np.sum(w * e * e) / np.sum(w))), float(e.max())

    return q


def _sphere_source(s: _Surface) -> tuple[int, FloatArray, FloatArray, FloatArray, FloatArray]:
    """North-pole source, its exact point, each vertex's exact distance and initial direction.

    ``d = arccos(y . x0)`` and ``u = (y - cos d x0) / sin d``, the unit tangent at
    ``x0`` of the great circle to ``y`` (the initial bearing); ``Y`` is the
    vertices on the unit sphere.
    """
    src = int(np.argmax(s.V[:, 2]))
    Y = s.V / np.linalg.norm(s.V, axis=1, keepdims=True)
    x0 = Y[src]
    c = np.clip(Y @ x0, -1.0, 1.0)
    d = np.arccos(c)
    sd = np.sin(d)
    u = np.divide(Y - c[:, None] * x0, sd[:, None], out=np.zeros_like(Y), where=sd[:, None] > 0)
    return src, x0, Y, d, u


def _source_frame(e1: FloatArray, x0: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The source's discrete basis ``e1`` put in the exact tangent plane at ``x0``: (e1, e2)."""
    a = e1 - (e1 @ x0) * x0
    a /= np.linalg.norm(a)
    return a, np.cross(x0, a)


def _q_transport(s: _Surface, family: str) -> tuple[float, float]:
    """Vector heat transport of the source basis vector ``e1`` against the great-circle one.

    Along the great circle from ``x0`` to ``y`` a vector ``v = a u + b (x0 x u)``
    goes to ``a (-sin d x0 + cos d u) + b (x0 x u)`` (the circle's tangent turns,
    its binormal stays). Error: the angle (rad) between computed and exact
    vectors at the vertices with ``0.1 < d < 2.5`` (away from the source, where
    ``u`` is undefined, and from the antipodal cut point).
    """
    from .geodesics import VectorHeatSolver
    from .geometry.areas import vertex_areas

    src, x0, Y, d, u = _sphere_source(s)
    solver = VectorHeatSolver(s.V, s.F)
    z = solver.transport(src, np.array([1.0 + 0j]))
    B = solver.bases
    X = z.real[:, None] * B.e1 + z.imag[:, None] * B.e2
    v, _ = _source_frame(B.e1[src], x0)
    w = np.cross(x0, u)
    a, b = u @ v, w @ v
    exact = a[:, None] * (-np.sin(d)[:, None] * x0 + np.cos(d)[:, None] * u) + b[:, None] * w
    keep = (d > 0.1) & (d < 2.5)
    Xn = X[keep] / np.linalg.norm(X[keep], axis=1, keepdims=True)
    return _angle_error(Xn, exact[keep], vertex_areas(s.V, s.F)[keep])


def _q_log_map(s: _Surface, family: str) -> tuple[float, float]:
    """Affine vector heat log map against the exact one, relative to the largest radius.

    Flat disk (from the centre): the Euclidean offset ``y - x0`` in the source's
    basis. Unit sphere (from the north pole): ``d (u . e1 + i u . e2)``, the
    great-circle distance times the initial bearing, at ``d < 2.5`` (away from
    the antipodal cut point).
    """
    from .geodesics import VectorHeatSolver
    from .geometry.areas import vertex_areas

    solver = VectorHeatSolver(s.V, s.F)
    B = solver.bases
    if "distance" in s.extra:  # flat disk
        src = int(s.extra["source"])
        off = s.V - s.V[src]
        exact = off @ B.e1[src] + 1j * (off @ B.e2[src])
        keep = np.ones(len(s.V), dtype=bool)
    else:
        src, x0, Y, d, u = _sphere_source(s)
        e1, e2 = _source_frame(B.e1[src], x0)
        exact = d * (u @ e1 + 1j * (u @ e2))
        keep = d < 2.5
    z = solver.log_map(src)
    scale = float(np.abs(exact[keep]).max())
    e = np.abs(z - exact)[keep] / scale
    w = vertex_areas(s.V, s.F)[keep]
    return float(np.sqrt(np.sum(w * e * e) / np.sum(w))), float(e.max())


def _q_flipout(s: _Surface, family: str) -> tuple[float, float]:
    """FlipOut path lengths from one vertex to eight others against the exact distance.

    Unit sphere (from the north pole): the great-circle distance, targets at
    ``0.3 < d < 2.5``. Flat disk (from the centre): the Euclidean distance.
    Relative errors; L2 is their root mean square.
    """
    from .geodesics import EdgeFlipGeodesicSolver

    if "distance" in s.extra:  # flat disk
        src = int(s.extra["source"])
        d = np.linalg.norm(s.V - s.V[src], axis=1)
    else:
        src, _, _, d, _ = _sphere_source(s)
    cand = np.flatnonzero((d > 0.3) & (d < 2.5))
    cand = cand[np.argsort(d[cand], kind="stable")]
    targets = cand[np.linspace(0, cand.size - 1, 8).astype(int)]
    solver = EdgeFlipGeodesicSolver(s.V, s.F)
    e = np.array([abs(solver.path(src, int(t)).length - d[t]) / d[t] for t in targets])
    return float(np.sqrt(np.mean(e * e))), float(e.max())


#: quantity -> (function, surfaces it runs on, short description)
SURFACE_QUANTITIES: dict[
    str, tuple[Callable[[_Surface, str], tuple[float, float]], tuple[str, ...], str]
] = {
    "area": (
        _q_area,
        ("sphere", "ellipsoid", "torus", "catenoid", "cylinder", "disk"),
        "total area (relative)",
    ),
    "normal_area": (
        _normals("area"),
        ("sphere", "ellipsoid", "torus", "cylinder", "disk"),
        "area-weighted vertex normal (angle, rad)",
    ),
    "normal_vector_area": (
        _normals("vector_area"), ("sphere", "ellipsoid", "torus"), "vector-area vertex normal (rad)"
    ),
    "normal_mean_curvature": (
        _normals("mean_curvature"), ("sphere", "ellipsoid", "torus"),
        "mean-curvature-vector vertex normal (rad)",
    ),
    "normal_uniform": (_normals("uniform"), ("sphere", "ellipsoid", "torus"),
                       "uniformly weighted vertex normal (rad)"),
    "principal_directions": (_q_principal_directions, ("torus", "cylinder"),
                             "direction of k1 (angle, rad)"),
    "normal_angle": (
        _normals("angle"),
        ("sphere", "ellipsoid", "torus"),
        "angle-weighted vertex normal (angle, rad)",
    ),
    "K_voronoi": (
        _gauss("voronoi"),
        ("sphere", "ellipsoid", "torus", "catenoid", "cylinder", "disk"),
        "angle defect / mixed Voronoi area",
    ),
    "K_barycentric": (
        _gauss("barycentric"),
        ("sphere", "ellipsoid", "torus"),
        "angle defect / barycentric area",
    ),
    "H_cotan": (
        _mean("cotan"),
        ("sphere", "ellipsoid", "torus", "catenoid", "cylinder", "disk"),
        "cotan mean curvature, Voronoi area",
    ),
    "H_dihedral": (
        _mean("dihedral"),
        ("sphere", "ellipsoid", "torus", "catenoid"),
        "edge form 1/4 sum l phi, Voronoi area",
    ),
    "principal": (
        _q_principal, ("ellipsoid", "torus", "cylinder"), "k1, k2 from H and K (max of both errors)"
    ),
    **{
        f"{what}_{method}": (
            _fit(method, what),
            ("torus", "cylinder") if what == "principal_directions" else
            ("sphere", "ellipsoid", "torus", "cylinder"),
            f"{label}: {desc}",
        )
        for method, label in (
            ("jet", "osculating jet, degree 3, 2-ring"),
            ("jet4", "osculating jet, degree 4, 3-ring"),
            ("normal_cycle", "normal cycle, default: smooth ball r = 0.7 sqrt(h s), taper"),
            ("normal_cycle_3h", "normal cycle, smooth ball r = 3 h, no taper"),
            ("igl", "libigl principal_curvature (quadric, 5-ring)"),
        )
        for what, desc in (
            ("K", "Gaussian curvature"),
            ("H", "mean curvature"),
            ("principal", "k1, k2 (max of both errors)"),
            ("principal_directions", "direction of k1 (angle, rad)"),
        )
    },
    "laplacian_z": (_q_laplacian_z, ("sphere",), "A^-1 W z against 2 z on the unit sphere"),
    "eigenvalues": (_q_eigenvalues, ("sphere",), "first 15 non-zero eigenvalues against l(l+1)"),
    "geodesic_dijkstra": (
        _geodesic("dijkstra"),
        ("sphere", "disk"),
        "Dijkstra vs great circle (relative)",
    ),
    "geodesic_fmm": (_geodesic("fmm"), ("sphere", "disk"), "fast marching vs exact (relative)"),
    "geodesic_heat": (_geodesic("heat"), ("sphere", "disk"), "heat method vs exact (relative)"),
    **{
        f"geodesic_{method}_polyhedral": (
            _polyhedral(method), ("ellipsoid", "torus"),
            f"{label} vs the exact polyhedral distance on the same mesh (relative)")
        for method, label in (("heat", "heat method"),
                              ("heat_refine", "heat method, refine=True"),
                              ("fmm", "fast marching"))
    },
    "transport": (_q_transport, ("sphere",),
                  "vector heat transport vs great-circle transport (angle, rad)"),
    "geodesic_flipout": (_q_flipout, ("sphere", "disk"),
                         "FlipOut path length vs exact distance (relative)"),
    "log_map": (_q_log_map, ("sphere", "disk"),
                "vector heat log map vs exact (|z - z_exact| / max |z_exact|)"),
}


# --------------------------------------------------------------------------------------
# curves
# --------------------------------------------------------------------------------------


def _curve_case(name: str, level: int) -> tuple[FloatArray, FloatArray, float, bool]:
    from .shapes import circle, ellipse, helix

    k = 16 * 2**level
    if name == "circle":
        r = 1.5
        return circle(k, r), np.full(k, 1 / r), 2 * np.pi * r / k, True
    if name == "ellipse":
        a, b = 2.0, 1.0
        t = 2 * np.pi * np.arange(k) / k
        kap = a * b / (a * a * np.sin(t) ** 2 + b * b * np.cos(t) ** 2) ** 1.5
        P = ellipse(k, a, b)
        return P, kap, float(np.mean(np.linalg.norm(np.roll(P, -1, 0) - P, axis=1))), True
    r, c = 1.0, 0.4
    P = helix(k + 1, r, c, turns=2.0)
    return P, np.full(k + 1, r / (r * r + c * c)), float(np.linalg.norm(P[1] - P[0])), False


def _curve_quantity(case: str, kind: str) -> Callable[[int], tuple[float, float, float]]:
    def q(level: int) -> tuple[float, float, float]:
        from .curves import curve_curvature, torsion

        P, kap, h, closed = _curve_case(case, level)
        if kind == "torsion":
            r, c = 1.0, 0.4
            tau = torsion(P, closed=closed)
            inner = np.abs(tau) > 0  # ends of an open curve carry no torsion
            e = np.abs(tau[inner] - c / (r * r + c * c)) / (c / (r * r + c * c))
        else:
            kh = np.abs(curve_curvature(P, closed=closed, kind=kind))  # type: ignore[arg-type]
            sl = slice(None) if closed else slice(1, -1)
            e = np.abs(kh[sl] - kap[sl]) / np.max(kap)
        return h, float(np.sqrt(np.mean(e * e))), float(e.max())

    return q


CURVE_QUANTITIES: dict[str, tuple[str, str]] = {
    f"{case}_{kind}": (case, kind)
    for case in ("circle", "ellipse", "helix")
    for kind in ("turning_angle_dual", "osculating_circle", "tangent", "length_variation")
} | {"helix_torsion": ("helix", "torsion")}


# --------------------------------------------------------------------------------------
# studies
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ConvergenceStudy:
    """Errors of one discrete quantity over a sequence of refinements."""

    quantity: str
    """Name of the quantity (a key of SURFACE_QUANTITIES or CURVE_QUANTITIES)."""
    surface: str
    """Analytic surface or curve."""
    family: str
    """Mesh family (regular, jittered, uv, delaunay; curves: uniform)."""
    h: FloatArray
    """Mean edge length at each level."""
    l2: FloatArray
    """Relative area-weighted RMS error at each level."""
    linf: FloatArray
    """Relative maximum error at each level."""

    @property
    def orders_l2(self) -> FloatArray:
        """Observed order between consecutive levels (L2)."""
        return _orders(self.h, self.l2)

    @property
    def orders_linf(self) -> FloatArray:
        """Observed order between consecutive levels (Linf)."""
        return _orders(self.h, self.linf)


def _orders(h: FloatArray, e: FloatArray) -> FloatArray:
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.log(e[:-1] / e[1:]) / np.log(h[:-1] / h[1:])
    return np.where(np.isfinite(p), p, np.nan)


def convergence_study(
    quantity: str,
    *,
    surface: str = "sphere",
    family: str = "regular",
    levels: Sequence[int] = (1, 2, 3, 4),
) -> ConvergenceStudy:
    """Measure one quantity's error under refinement on an analytic surface or curve.

    Parameters
    ----------
    quantity : str
        A key of :data:`SURFACE_QUANTITIES` or :data:`CURVE_QUANTITIES`.
    surface : {"sphere", "ellipsoid", "torus", "catenoid", "cylinder", "disk"}
        Surface (ignored for curve quantities, whose name says the curve).
    family : {"regular", "jittered", "uv", "delaunay"}
        Mesh family (``uv`` only for the sphere; ``delaunay`` only changes the
        Laplacian-based quantities).
    levels : sequence of int
        Refinement levels (icosphere subdivisions; ``12 * 2**level`` segments
        for the torus and catenoid; ``16 * 2**level`` curve points).

    Returns
    -------
    ConvergenceStudy
        Errors per level and observed orders.

    Raises
    ------
    ParameterError
        On an unknown quantity, surface or family, or fewer than two levels.

    Examples
    --------
    >>> s = convergence_study("circle_tangent", levels=(1, 2, 3))
    >>> [round(float(p), 1) for p in s.orders_linf]
    [2.0, 2.0]
    """
    levels = [int(x) for x in levels]
    if len(levels) < 2:
        raise ParameterError("`levels` needs at least two refinements", parameter="levels")
    if quantity in CURVE_QUANTITIES:
        case, _ = CURVE_QUANTITIES[quantity]
        q = _curve_quantity(*CURVE_QUANTITIES[quantity])
        rows = np.array([q(lv) for lv in levels])
        return ConvergenceStudy(quantity, case, "uniform", rows[:, 0], rows[:, 1], rows[:, 2])
    as_option(quantity, tuple(SURFACE_QUANTITIES) + tuple(CURVE_QUANTITIES), "quantity")
    as_option(surface, tuple(_SURFACES), "surface")
    as_option(family, ("regular", "jittered", "uv", "delaunay"), "family")
    fn, surfaces, _ = SURFACE_QUANTITIES[quantity]
    if quantity.endswith("_igl") and not _have_igl():
        raise ParameterError(f"{quantity} needs libigl: pip install libigl",
                             parameter="quantity")
    if surface not in surfaces:
        raise ParameterError(
            f"`surface` {surface!r}: {quantity} is studied on {surfaces}", parameter="surface"
        )
    if family == "uv" and surface != "sphere":
        raise ParameterError("the uv family exists only for the sphere", parameter="family")
    h, l2, li = [], [], []
    for lv in levels:
        s = _SURFACES[surface](family, lv)
        e2, ei = fn(s, family)
        h.append(_mean_edge(s.V, s.F))
        l2.append(e2)
        li.append(ei)
    return ConvergenceStudy(quantity, surface, family, np.array(h), np.array(l2), np.array(li))


#: the default programme of `ddgkit verify`: (quantity, surface, family, levels)
DEFAULT_PLAN: tuple[tuple[str, str, str, tuple[int, ...]], ...] = (
    ("area", "sphere", "regular", (2, 3, 4, 5, 6)),
    ("area", "torus", "regular", (1, 2, 3, 4)),
    ("area", "ellipsoid", "regular", (2, 3, 4, 5)),
    ("normal_area", "sphere", "regular", (2, 3, 4, 5, 6)),
    ("normal_angle", "sphere", "jittered", (2, 3, 4, 5, 6)),
    ("normal_area", "torus", "jittered", (1, 2, 3, 4)),
    ("normal_vector_area", "sphere", "jittered", (2, 3, 4, 5, 6)),
    ("normal_mean_curvature", "sphere", "jittered", (2, 3, 4, 5, 6)),
    ("normal_uniform", "sphere", "jittered", (2, 3, 4, 5, 6)),
    ("normal_area", "cylinder", "jittered", (1, 2, 3, 4)),
    ("area", "cylinder", "regular", (1, 2, 3, 4)),
    ("area", "disk", "regular", (1, 2, 3, 4)),
    ("K_voronoi", "sphere", "regular", (2, 3, 4, 5, 6)),
    ("K_voronoi", "sphere", "jittered", (2, 3, 4, 5, 6)),
    ("K_barycentric", "sphere", "regular", (2, 3, 4, 5, 6)),
    ("K_voronoi", "torus", "regular", (1, 2, 3, 4)),
    ("K_voronoi", "ellipsoid", "regular", (2, 3, 4, 5)),
    ("K_voronoi", "catenoid", "regular", (1, 2, 3, 4)),
    ("H_cotan", "sphere", "regular", (2, 3, 4, 5, 6)),
    ("H_cotan", "sphere", "jittered", (2, 3, 4, 5, 6)),
    ("H_cotan", "sphere", "uv", (2, 3, 4, 5)),
    ("H_dihedral", "sphere", "regular", (2, 3, 4, 5, 6)),
    ("H_cotan", "torus", "regular", (1, 2, 3, 4)),
    ("H_cotan", "ellipsoid", "regular", (2, 3, 4, 5)),
    ("H_cotan", "catenoid", "regular", (1, 2, 3, 4)),
    ("principal", "ellipsoid", "regular", (2, 3, 4, 5)),
    ("principal", "torus", "regular", (1, 2, 3, 4)),
    ("principal", "cylinder", "jittered", (1, 2, 3, 4)),
    ("principal_directions", "torus", "regular", (1, 2, 3, 4)),
    ("principal_directions", "cylinder", "jittered", (1, 2, 3, 4)),
    ("K_voronoi", "cylinder", "jittered", (1, 2, 3, 4)),
    ("H_cotan", "cylinder", "regular", (1, 2, 3, 4)),
    ("H_cotan", "cylinder", "jittered", (1, 2, 3, 4)),
    ("K_voronoi", "disk", "jittered", (1, 2, 3, 4)),
    ("H_cotan", "disk", "jittered", (1, 2, 3, 4)),
    # K3: the convergent estimators on the families where the cotan rows read n/c (jittered
    # sphere, cylinder and ellipsoid), on regular meshes, and libigl's quadric fit beside them
    *(
        (f"{what}_{method}", surface, family, levels)
        for surface, family, levels in (
            ("sphere", "jittered", (2, 3, 4, 5, 6)),
            ("ellipsoid", "jittered", (2, 3, 4, 5)),
            ("cylinder", "jittered", (1, 2, 3, 4)),
            ("sphere", "regular", (2, 3, 4, 5, 6)),
            ("ellipsoid", "regular", (2, 3, 4, 5)),
            ("torus", "regular", (1, 2, 3, 4)),
        )
        for method in ("jet", "jet4", "normal_cycle", "normal_cycle_3h", "igl")
        for what in ("K", "H", "principal")
    ),
    *(
        (f"principal_directions_{method}", surface, family, (1, 2, 3, 4))
        for surface, family in (("cylinder", "jittered"), ("torus", "regular"))
        for method in ("jet", "normal_cycle", "igl")
    ),
    ("laplacian_z", "sphere", "regular", (2, 3, 4, 5, 6)),
    ("laplacian_z", "sphere", "jittered", (2, 3, 4, 5, 6)),
    ("laplacian_z", "sphere", "delaunay", (2, 3, 4, 5, 6)),
    ("eigenvalues", "sphere", "regular", (2, 3, 4, 5)),
    ("geodesic_dijkstra", "sphere", "regular", (2, 3, 4, 5)),
    ("geodesic_fmm", "sphere", "regular", (2, 3, 4, 5)),
    ("geodesic_heat", "sphere", "regular", (2, 3, 4, 5)),
    ("geodesic_dijkstra", "disk", "jittered", (1, 2, 3, 4)),
    ("geodesic_fmm", "disk", "jittered", (1, 2, 3, 4)),
    ("geodesic_heat", "disk", "jittered", (1, 2, 3, 4)),
    *(
        (f"geodesic_{method}_polyhedral", surface, "jittered", levels)
        for surface, levels in (("ellipsoid", (2, 3, 4, 5)), ("torus", (1, 2, 3, 4)))
        for method in ("heat", "heat_refine", "fmm")
    ),
    ("transport", "sphere", "regular", (2, 3, 4, 5)),
    ("transport", "sphere", "jittered", (2, 3, 4, 5)),
    ("log_map", "sphere", "regular", (2, 3, 4, 5)),
    ("log_map", "sphere", "jittered", (2, 3, 4, 5)),
    ("log_map", "disk", "regular", (1, 2, 3, 4)),
    ("log_map", "disk", "jittered", (1, 2, 3, 4)),
    ("geodesic_flipout", "sphere", "regular", (2, 3, 4, 5)),
    ("geodesic_flipout", "sphere", "jittered", (2, 3, 4, 5)),
    ("geodesic_flipout", "disk", "jittered", (1, 2, 3, 4)),
) + tuple((q, "", "uniform", (1, 2, 3, 4, 5)) for q in CURVE_QUANTITIES)


def verify(
    *,
    quick: bool = False,
    quantities: Sequence[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> list[ConvergenceStudy]:
    """Run the verification programme and return every study.

    Parameters
    ----------
    quick : bool
        Drop the finest level of every study (seconds instead of minutes).
    quantities : sequence of str, optional
        Only these quantities.
    progress : callable, optional
        Called with a short label before each study (the CLI prints it to stderr).

    Returns
    -------
    studies : list of ConvergenceStudy

    Raises
    ------
    ParameterError
        On an unknown quantity name.

    Examples
    --------
    >>> studies = verify(quick=True, quantities=["circle_tangent"])
    >>> studies[0].quantity
    'circle_tangent'
    """
    known = set(SURFACE_QUANTITIES) | set(CURVE_QUANTITIES)
    for q in quantities or ():
        if q not in known:
            raise ParameterError(
                f"`quantities` holds unknown quantity {q!r}; choose from {sorted(known)}",
                parameter="quantities",
            )
    out = []
    igl = _have_igl()
    for quantity, surface, family, levels in DEFAULT_PLAN:
        if quantities is not None and quantity not in quantities:
            continue
        if quantity.endswith("_igl") and not igl:  # the peer's rows need the peer
            continue
        lv = levels[:-1] if quick and len(levels) > 2 else levels
        if progress is not None:
            progress(f"{quantity} on {surface or 'curve'} ({family})")
        out.append(
            convergence_study(quantity, surface=surface or "sphere", family=family, levels=lv)
        )
    return out


def verification_table(studies: Sequence[ConvergenceStudy]) -> str:
    """Markdown table: quantity, surface, family, errors per level and observed orders.

    Parameters
    ----------
    studies : sequence of ConvergenceStudy
        From :func:`verify` or :func:`convergence_study`.

    Returns
    -------
    table : str
        One row per study. The order column is the last observed order
        (L2 / Linf); "n/c" marks a study whose finest error is no smaller than
        half its coarsest (not converging).

    Examples
    --------
    >>> t = verification_table([convergence_study("circle_tangent", levels=(1, 2))])
    >>> t.splitlines()[0].startswith("| quantity")
    True
    """
    lines = [
        "| quantity | surface | family | h (coarse -> fine) | L2 error per level | "
        "Linf error per level | order L2 | order Linf |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for s in studies:

        def fmt(e: FloatArray) -> str:
            return " / ".join(f"{x:.2e}" for x in e)

        def order(p: FloatArray, e: FloatArray) -> str:
            if np.max(e) < 1e-10:
                return "exact"
            if e[-1] > 0.5 * e[0] and e[0] > 0:
                return f"n/c ({p[-1]:.2f})"
            return f"{p[-1]:.2f}"

        lines.append(
            f"| {s.quantity} | {s.surface} | {s.family} | {s.h[0]:.3g} -> {s.h[-1]:.3g} | "
            f"{fmt(s.l2)} | {fmt(s.linf)} | {order(s.orders_l2, s.l2)} | "
            f"{order(s.orders_linf, s.linf)} |"
        )
    return "\n".join(lines) + "\n"


def plot_convergence(studies: Sequence[ConvergenceStudy], path: str, *, title: str = "") -> None:
    """Log-log plot of Linf error against edge length, one line per study.

    Parameters
    ----------
    studies : sequence of ConvergenceStudy
        Studies to draw (reference slopes 1 and 2 are added).
    path : str
        PNG file to write.
    title : str
        Figure title.

    Returns
    -------
    None

    Raises
    ------
    ParameterError
        If matplotlib is not installed (``pip install 'ddgkit[plot]'``).

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "c.png")
    >>> plot_convergence([convergence_study("circle_tangent", levels=(1, 2))], p)
    >>> os.path.getsize(p) > 0
    True
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ParameterError(
            "plots need matplotlib: pip install 'ddgkit[plot]'", parameter="path"
        ) from None
    fig, ax = plt.subplots(figsize=(7, 5), dpi=110)
    hmin = min(float(s.h.min()) for s in studies)
    hmax = max(float(s.h.max()) for s in studies)
    for s in studies:
        ax.loglog(
            s.h,
            np.maximum(s.linf, 1e-16),
            "o-",
            ms=3,
            label=f"{s.quantity} ({s.surface}, {s.family})",
        )
    hh = np.array([hmin, hmax])
    for p, style in ((1, ":"), (2, "--")):
        ax.loglog(hh, 0.5 * (hh / hmax) ** p, "k" + style, lw=0.8, label=f"slope {p}")
    ax.set_xlabel("mean edge length h")
    ax.set_ylabel("relative max error")
    ax.invert_xaxis()
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6, loc="best")
    if title:
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
