"""Analytic test shapes whose curvatures are known in closed form.

Surfaces return ``(V, F)`` with outward-facing (counter-clockwise seen from
outside) triangles; curves return a point array ``P``. Each docstring lists the
smooth quantities the tests compare against, in ddgkit's conventions:
``H = (k1 + k2) / 2`` (positive on a sphere with the outward normal) and
``K = k1 k2``.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import Delaunay

from ._typing import FloatArray, IndexArray
from ._validate import as_count, as_nonnegative, as_positive
from .errors import ParameterError
from .mesh.polygons import PolygonMesh

__all__ = [
    "icosphere",
    "uv_sphere",
    "torus",
    "grid",
    "disk",
    "cylinder",
    "circle",
    "ellipse",
    "helix",
    "trefoil",
    "quad_cube",
    "quad_sphere",
    "quad_torus",
    "quad_grid",
]


def _subdivide_on_sphere(V: FloatArray, F: IndexArray) -> tuple[FloatArray, IndexArray]:
    n = V.shape[0]
    tail = np.roll(F, -1, axis=1)  # edge opposite corner k: F[k+1] -> F[k+2]
    head = np.roll(F, -2, axis=1)
    lo, hi = np.minimum(tail, head).ravel(), np.maximum(tail, head).ravel()
    uniq, inv = np.unique(lo * n + hi, return_inverse=True)
    mid = V[uniq // n] + V[uniq % n]
    mid /= np.linalg.norm(mid, axis=1, keepdims=True)
    m = n + inv.reshape(F.shape)  # new vertex opposite corner k
    a, b, c = F[:, 0], F[:, 1], F[:, 2]
    ma, mb, mc = m[:, 0], m[:, 1], m[:, 2]  # ma lies on edge bc, ...
    F2 = np.concatenate(
        [
            np.stack([a, mc, mb], 1),
            np.stack([b, ma, mc], 1),
            np.stack([c, mb, ma], 1),
            np.stack([ma, mb, mc], 1),
        ]
    )
    return np.vstack([V, mid]), F2


def icosphere(radius: float = 1.0, subdivisions: int = 2) -> tuple[FloatArray, IndexArray]:
    r"""Icosphere: a subdivided icosahedron projected onto a sphere.

    Closed forms: ``k1 = k2 = 1/r``, ``H = 1/r``, ``K = 1/r**2``, area
    ``4 pi r**2``, Euler characteristic 2, genus 0. Each subdivision splits
    every triangle into four (``n = 10 * 4**s + 2``, ``m = 20 * 4**s``); the
    mesh stays nearly regular (valence 5 at the twelve original vertices,
    6 elsewhere).

    Parameters
    ----------
    radius : float
        Sphere radius ``r > 0``.
    subdivisions : int
        Number of 1-to-4 subdivisions ``s >= 0``.

    Returns
    -------
    V : (n, 3) numpy.ndarray of float64
        Vertices on the sphere of radius ``r`` centred at the origin.
    F : (m, 3) numpy.ndarray of int64
        Outward-oriented triangles.

    Raises
    ------
    ParameterError
        If ``radius`` is not positive or ``subdivisions`` is negative.

    Examples
    --------
    >>> V, F = icosphere(radius=2.0, subdivisions=1)
    >>> V.shape, F.shape
    ((42, 3), (80, 3))
    >>> bool(np.allclose(np.linalg.norm(V, axis=1), 2.0))
    True
    """
    r = as_positive(radius, "radius")
    s = as_count(subdivisions, "subdivisions")
    if s > 9:
        raise ParameterError(
            "`subdivisions` above 9 would exceed 5 million faces", parameter="subdivisions"
        )
    p = (1 + np.sqrt(5)) / 2
    V = np.array(
        [
            [-1, p, 0],
            [1, p, 0],
            [-1, -p, 0],
            [1, -p, 0],
            [0, -1, p],
            [0, 1, p],
            [0, -1, -p],
            [0, 1, -p],
            [p, 0, -1],
            [p, 0, 1],
            [-p, 0, -1],
            [-p, 0, 1],
        ],
        dtype=np.float64,
    )
    V /= np.linalg.norm(V, axis=1, keepdims=True)
    F = np.array(
        [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ],
        dtype=np.int64,
    )
    for _ in range(s):
        V, F = _subdivide_on_sphere(V, F)
    return np.ascontiguousarray(r * V), np.ascontiguousarray(F)


def _grid_faces(nu: int, nv: int, wrap_u: bool, wrap_v: bool) -> IndexArray:
    # vertices indexed i * nv + j for i < nu, j < nv; quads split along a diagonal
    iu = np.arange(nu if wrap_u else nu - 1)
    jv = np.arange(nv if wrap_v else nv - 1)
    I2, J2 = np.meshgrid(iu, jv, indexing="ij")
    I, J = I2.ravel(), J2.ravel()
    I1, J1 = (I + 1) % nu, (J + 1) % nv
    a, b, c, d = I * nv + J, I1 * nv + J, I1 * nv + J1, I * nv + J1
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]).astype(np.int64)


def uv_sphere(
    radius: float = 1.0, n_lat: int = 16, n_lon: int = 32
) -> tuple[FloatArray, IndexArray]:
    """Latitude-longitude sphere with a vertex at each pole.

    Closed forms as for :func:`icosphere` (``H = 1/r``, ``K = 1/r**2``).
    The triangles near the poles are thin, so this family shows how mesh
    quality affects convergence.

    Parameters
    ----------
    radius : float
        Sphere radius ``r > 0``.
    n_lat : int
        Number of latitude bands (``>= 2``).
    n_lon : int
        Number of longitude segments (``>= 3``).

    Returns
    -------
    V : (n, 3) numpy.ndarray of float64
        ``n = (n_lat - 1) * n_lon + 2``.
    F : (m, 3) numpy.ndarray of int64
        ``m = 2 * n_lon * (n_lat - 1)``, outward-oriented.

    Raises
    ------
    ParameterError
        On a non-positive radius or too few segments.

    Examples
    --------
    >>> V, F = uv_sphere(n_lat=4, n_lon=6)
    >>> V.shape, F.shape
    ((20, 3), (36, 3))
    """
    r = as_positive(radius, "radius")
    nl = as_count(n_lat, "n_lat", minimum=2)
    nlon = as_count(n_lon, "n_lon", minimum=3)
    theta = np.arange(1, nl) * np.pi / nl  # polar angle of the interior rings
    phi = np.arange(nlon) * 2 * np.pi / nlon
    T, P = np.meshgrid(theta, phi, indexing="ij")
    ring = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1).reshape(-1, 3)
    V = np.vstack([ring, [[0, 0, 1]], [[0, 0, -1]]])
    north, south = ring.shape[0], ring.shape[0] + 1
    # ring i (theta increasing = going south), lon j increasing = counter-clockwise about +z
    body = _grid_faces(nl - 1, nlon, False, True) if nl > 2 else np.zeros((0, 3), np.int64)
    j = np.arange(nlon)
    j1 = (j + 1) % nlon
    cap_n = np.stack([np.full(nlon, north), j, j1], 1)
    last = (nl - 2) * nlon
    cap_s = np.stack([np.full(nlon, south), last + j1, last + j], 1)
    F = np.vstack([body, cap_n, cap_s]).astype(np.int64)
    return np.ascontiguousarray(r * V), np.ascontiguousarray(F)


def torus(
    major: float = 1.0, minor: float = 0.4, n_major: int = 32, n_minor: int = 16
) -> tuple[FloatArray, IndexArray]:
    r"""Torus of revolution about the z axis.

    With ``R = major``, ``r = minor`` and ``v`` the angle around the tube
    (``v = 0`` on the outer equator), the outward principal curvatures are
    ``k1 = 1/r`` and ``k2 = cos(v) / (R + r cos v)``, so

    .. math::

        K = \frac{\cos v}{r (R + r \cos v)}, \qquad
        H = \frac{R + 2 r \cos v}{2 r (R + r \cos v)},

    area ``4 pi**2 R r``, ``int K dA = 0``, Euler characteristic 0, genus 1.

    Parameters
    ----------
    major : float
        Distance ``R`` from the axis to the tube centre.
    minor : float
        Tube radius ``r``, ``0 < r < R``.
    n_major : int
        Segments around the axis (``>= 3``).
    n_minor : int
        Segments around the tube (``>= 3``).

    Returns
    -------
    V : (n, 3) numpy.ndarray of float64
        ``n = n_major * n_minor``; vertex ``i * n_minor + j`` sits at
        ``u = 2 pi i / n_major``, ``v = 2 pi j / n_minor``.
    F : (m, 3) numpy.ndarray of int64
        ``m = 2 n``, outward-oriented.

    Raises
    ------
    ParameterError
        If ``minor >= major`` or a size is too small.

    Examples
    --------
    >>> V, F = torus(n_major=8, n_minor=4)
    >>> V.shape, F.shape
    ((32, 3), (64, 3))
    """
    R = as_positive(major, "major")
    r = as_positive(minor, "minor")
    if r >= R:
        raise ParameterError(
            "`minor` must be smaller than `major` (a ring torus)", parameter="minor"
        )
    nu = as_count(n_major, "n_major", minimum=3)
    nv = as_count(n_minor, "n_minor", minimum=3)
    u = np.arange(nu) * 2 * np.pi / nu
    v = np.arange(nv) * 2 * np.pi / nv
    U, W = np.meshgrid(u, v, indexing="ij")
    rho = R + r * np.cos(W)
    V = np.stack([rho * np.cos(U), rho * np.sin(U), r * np.sin(W)], -1).reshape(-1, 3)
    F = _grid_faces(nu, nv, True, True)
    return np.ascontiguousarray(V), F


def _jitter(V: FloatArray, movable: np.ndarray, amount: float, h: float, seed: int | None) -> None:
    if amount > 0:
        rng = np.random.default_rng(seed)
        off = rng.uniform(-1, 1, size=(int(movable.sum()), 2)) * amount * h
        V[movable, :2] += off


def grid(
    nx: int = 10,
    ny: int = 10,
    *,
    size: tuple[float, float] = (1.0, 1.0),
    jitter: float = 0.0,
    seed: int | None = 0,
) -> tuple[FloatArray, IndexArray]:
    """Flat rectangular grid in the ``z = 0`` plane, optionally jittered.

    Closed forms: ``K = H = 0`` everywhere; area ``size[0] * size[1]``;
    Euler characteristic 1; one boundary loop. The cotan Laplacian annihilates
    linear functions at interior vertices (linear precision), also after jitter.

    Parameters
    ----------
    nx, ny : int
        Vertices along x and y (``>= 2``).
    size : (float, float)
        Side lengths.
    jitter : float
        Interior vertices move by up to ``jitter`` times the spacing in x and
        y, ``0 <= jitter < 0.5``. Below ``1/6`` every triangle provably stays
        positively oriented (the worst case shrinks twice the area from
        ``h**2`` to ``h**2 (1 - 6 jitter)``); above it a triangle may fold
        over, and then a ``ParameterError`` names it.
    seed : int or None
        Seed for the jitter.

    Returns
    -------
    V : (nx * ny, 3) numpy.ndarray of float64
    F : (2 (nx-1)(ny-1), 3) numpy.ndarray of int64
        Oriented with normal ``+z``.

    Raises
    ------
    ParameterError
        On a bad size or jitter.

    Examples
    --------
    >>> V, F = grid(3, 3)
    >>> V.shape, F.shape
    ((9, 3), (8, 3))
    """
    nx = as_count(nx, "nx", minimum=2)
    ny = as_count(ny, "ny", minimum=2)
    sx, sy = (as_positive(s, "size") for s in size)
    j = as_nonnegative(jitter, "jitter")
    if j >= 0.5:
        raise ParameterError(
            "`jitter` must be below 0.5 to keep triangles valid", parameter="jitter"
        )
    X, Y = np.meshgrid(np.linspace(0, sx, nx), np.linspace(0, sy, ny), indexing="ij")
    V = np.stack([X.ravel(), Y.ravel(), np.zeros(nx * ny)], 1)
    inner = ((X > 0) & (X < sx) & (Y > 0) & (Y < sy)).ravel()
    _jitter(V, inner, j, min(sx / (nx - 1), sy / (ny - 1)), seed)
    F = _grid_faces(nx, ny, False, False)
    e1, e2 = V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]
    folded = np.flatnonzero(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] <= 0)
    if folded.size:
        raise ParameterError(
            f"`jitter` {j} folds face {int(folded[0])} over (seed {seed}); use a smaller "
            "jitter (below 1/6 never folds) or another seed",
            parameter="jitter",
        )
    return np.ascontiguousarray(V), F


def disk(
    radius: float = 1.0, n_rings: int = 8, *, jitter: float = 0.0, seed: int | None = 0
) -> tuple[FloatArray, IndexArray]:
    """Flat disk in the ``z = 0`` plane: concentric rings, Delaunay triangulated.

    Closed forms: ``K = H = 0``; the boundary circle has geodesic curvature
    ``1/r`` and total turning ``2 pi``; Euler characteristic 1.

    Parameters
    ----------
    radius : float
        Disk radius.
    n_rings : int
        Rings around the centre vertex (ring ``i`` has ``6 i`` vertices).
    jitter : float
        Interior vertices move by up to ``jitter`` times the ring spacing.
    seed : int or None
        Seed for the jitter.

    Returns
    -------
    V : (1 + 3 n_rings (n_rings + 1), 3) numpy.ndarray of float64
    F : (m, 3) numpy.ndarray of int64
        Oriented with normal ``+z``.

    Raises
    ------
    ParameterError
        On a bad radius, ring count or jitter.

    Examples
    --------
    >>> V, F = disk(n_rings=2)
    >>> V.shape
    (19, 3)
    """
    r = as_positive(radius, "radius")
    nr = as_count(n_rings, "n_rings", minimum=1)
    j = as_nonnegative(jitter, "jitter")
    if j >= 0.4:
        raise ParameterError("`jitter` must be below 0.4", parameter="jitter")
    ring = np.repeat(np.arange(1, nr + 1), 6 * np.arange(1, nr + 1))
    idx = np.concatenate([np.arange(6 * i) for i in range(1, nr + 1)])
    ang = 2 * np.pi * idx / (6 * ring)
    rad = r * ring / nr
    P = np.vstack([[0.0, 0.0], np.stack([rad * np.cos(ang), rad * np.sin(ang)], 1)])
    V = np.hstack([P, np.zeros((P.shape[0], 1))])
    inner = np.concatenate([[True], ring < nr])
    _jitter(V, inner, j, r / nr, seed)
    F = Delaunay(V[:, :2]).simplices.astype(np.int64)
    e1 = V[F[:, 1], :2] - V[F[:, 0], :2]
    e2 = V[F[:, 2], :2] - V[F[:, 0], :2]
    flip = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] < 0
    F[flip] = F[flip][:, [0, 2, 1]]
    return np.ascontiguousarray(V), np.ascontiguousarray(F)


def cylinder(
    radius: float = 1.0, height: float = 2.0, n_around: int = 32, n_height: int = 16
) -> tuple[FloatArray, IndexArray]:
    """Open cylinder (a tube without caps) about the z axis, ``0 <= z <= height``.

    Closed forms: outward principal curvatures ``k1 = 1/r`` (direction around
    the axis) and ``k2 = 0`` (along the axis), ``H = 1/(2 r)``, ``K = 0``;
    area ``2 pi r height``; Euler characteristic 0, two boundary loops.

    Parameters
    ----------
    radius : float
        Radius ``r``.
    height : float
        Length along z.
    n_around : int
        Segments around the axis (``>= 3``).
    n_height : int
        Vertex rings along the axis (``>= 2``).

    Returns
    -------
    V : (n_around * n_height, 3) numpy.ndarray of float64
    F : (2 n_around (n_height - 1), 3) numpy.ndarray of int64
        Outward-oriented.

    Raises
    ------
    ParameterError
        On a bad size.

    Examples
    --------
    >>> V, F = cylinder(n_around=6, n_height=3)
    >>> V.shape, F.shape
    ((18, 3), (24, 3))
    """
    r = as_positive(radius, "radius")
    h = as_positive(height, "height")
    na = as_count(n_around, "n_around", minimum=3)
    nh = as_count(n_height, "n_height", minimum=2)
    t = np.arange(na) * 2 * np.pi / na
    z = np.linspace(0, h, nh)
    T, Z = np.meshgrid(t, z, indexing="ij")
    V = np.stack([r * np.cos(T), r * np.sin(T), Z], -1).reshape(-1, 3)
    return np.ascontiguousarray(V), _grid_faces(na, nh, True, False)


def circle(
    k: int = 64, radius: float = 1.0, *, turns: int = 1, clockwise: bool = False
) -> FloatArray:
    """Closed polyline of ``k`` equally spaced points on a circle.

    Closed forms: curvature ``1/r`` (signed ``+1/r`` counter-clockwise,
    ``-1/r`` clockwise), length ``2 pi r`` per turn, turning number ``turns``
    (negated when clockwise).

    Parameters
    ----------
    k : int
        Number of points (``>= 3``); use with ``closed=True``.
    radius : float
        Radius ``r``.
    turns : int
        How many times the polyline goes round (``>= 1``).
    clockwise : bool
        Traverse clockwise.

    Returns
    -------
    P : (k, 2) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        On a bad count or radius.

    Examples
    --------
    >>> circle(4).round(12).tolist()
    [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [-0.0, -1.0]]
    """
    k = as_count(k, "k", minimum=3)
    r = as_positive(radius, "radius")
    n = as_count(turns, "turns", minimum=1)
    if k < 3 * n:
        raise ParameterError("`k` must be at least 3 per turn", parameter="k")
    t = 2 * np.pi * n * np.arange(k) / k
    if clockwise:
        t = -t
    return np.stack([r * np.cos(t), r * np.sin(t)], 1)


def ellipse(k: int = 64, a: float = 2.0, b: float = 1.0) -> FloatArray:
    r"""Closed polyline on the ellipse ``(a cos t, b sin t)``, equal steps in ``t``.

    Closed form at parameter ``t``:

    .. math:: \kappa(t) = \frac{a b}{(a^2 \sin^2 t + b^2 \cos^2 t)^{3/2}},

    counter-clockwise, turning number 1.

    Parameters
    ----------
    k : int
        Number of points (``>= 3``).
    a, b : float
        Semi-axes along x and y.

    Returns
    -------
    P : (k, 2) numpy.ndarray of float64
        Point ``i`` is at ``t = 2 pi i / k``.

    Raises
    ------
    ParameterError
        On a bad count or axis.

    Examples
    --------
    >>> ellipse(4, 2.0, 1.0).round(12).tolist()
    [[2.0, 0.0], [0.0, 1.0], [-2.0, 0.0], [-0.0, -1.0]]
    """
    k = as_count(k, "k", minimum=3)
    a = as_positive(a, "a")
    b = as_positive(b, "b")
    t = 2 * np.pi * np.arange(k) / k
    return np.stack([a * np.cos(t), b * np.sin(t)], 1)


def helix(k: int = 100, radius: float = 1.0, pitch: float = 0.5, turns: float = 2.0) -> FloatArray:
    r"""Open polyline on the helix ``(r cos t, r sin t, c t)``, equal steps in ``t``.

    Closed forms (constant along the curve):

    .. math:: \kappa = \frac{r}{r^2 + c^2}, \qquad \tau = \frac{c}{r^2 + c^2},

    with ``c = pitch``; a right-handed helix (``c > 0``) has positive torsion.

    Parameters
    ----------
    k : int
        Number of points (``>= 3``).
    radius : float
        ``r``.
    pitch : float
        ``c`` (rise per radian); may be negative (left-handed).
    turns : float
        Number of turns, ``t`` runs over ``[0, 2 pi turns]``.

    Returns
    -------
    P : (k, 3) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        On a bad count, radius or number of turns.

    Examples
    --------
    >>> helix(3, turns=1.0).round(6).tolist()
    [[1.0, 0.0, 0.0], [-1.0, 0.0, 1.570796], [1.0, -0.0, 3.141593]]
    """
    k = as_count(k, "k", minimum=3)
    r = as_positive(radius, "radius")
    c = float(pitch)
    if not np.isfinite(c):
        raise ParameterError("`pitch` must be finite", parameter="pitch")
    n = as_positive(turns, "turns")
    t = np.linspace(0, 2 * np.pi * n, k)
    return np.stack([r * np.cos(t), r * np.sin(t), c * t], 1)


def trefoil(k: int = 200) -> FloatArray:
    """Closed polyline on the trefoil knot ``(sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t)``.

    A closed space curve with varying, nowhere-zero curvature and torsion of
    both signs; the total torsion of a closed curve is not quantised, but the
    total curvature exceeds ``4 pi`` (Fary-Milnor: it is knotted).

    Parameters
    ----------
    k : int
        Number of points (``>= 3``); use with ``closed=True``.

    Returns
    -------
    P : (k, 3) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        On a bad count.

    Examples
    --------
    >>> trefoil(10).shape
    (10, 3)
    """
    k = as_count(k, "k", minimum=3)
    t = 2 * np.pi * np.arange(k) / k
    return np.stack(
        [np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)], 1
    )


# -- quad meshes (PolygonMesh; SCOPE P4/P5) ----------------------------------------------


def _quad_mesh(V: FloatArray, Q: IndexArray) -> PolygonMesh:
    offsets = np.arange(0, 4 * Q.shape[0] + 1, 4, dtype=np.int64)
    return PolygonMesh(V, offsets, Q.reshape(-1))


def _cube_grid(n: int) -> tuple[FloatArray, IndexArray]:
    """Points ``(i, j, k) / n * 2 - 1`` on the surface of ``[-1, 1]^3`` and outward quads."""
    g = np.arange(n + 1)
    I, J, K = np.meshgrid(g, g, g, indexing="ij")
    on = (I == 0) | (I == n) | (J == 0) | (J == n) | (K == 0) | (K == n)
    lookup = -np.ones((n + 1,) * 3, dtype=np.int64)
    lookup[on] = np.arange(int(on.sum()))
    V = np.stack([I[on], J[on], K[on]], axis=1) * (2.0 / n) - 1.0
    quads = []
    A2, B2 = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a, b = A2.ravel(), B2.ravel()
    for ax in range(3):
        bx, cx = (ax + 1) % 3, (ax + 2) % 3
        for side in (0, n):
            corners = []
            for da, db in ((0, 0), (1, 0), (1, 1), (0, 1)):
                idx = [np.zeros_like(a)] * 3
                idx[ax] = np.full_like(a, side)
                idx[bx] = a + da
                idx[cx] = b + db
                corners.append(lookup[idx[0], idx[1], idx[2]])
            q = np.stack(corners, axis=1)
            quads.append(q if side == n else q[:, ::-1])
    return V, np.concatenate(quads)


def quad_cube(n: int = 4) -> PolygonMesh:
    """The surface of the cube ``[-1, 1]^3``, each face split into ``n x n`` squares.

    Closed forms: area 24, Euler characteristic 2, genus 0.

    Parameters
    ----------
    n : int
        Squares along each edge of the cube (``>= 1``).

    Returns
    -------
    PolygonMesh
        ``6 n^2 + 2`` vertices and ``6 n^2`` outward-oriented quads.

    Raises
    ------
    ParameterError
        If ``n < 1``.

    Examples
    --------
    >>> P = quad_cube(2)
    >>> P.n_vertices, P.n_faces, P.euler_characteristic()
    (26, 24, 2)
    """
    n = as_count(n, "n", minimum=1)
    V, Q = _cube_grid(n)
    return _quad_mesh(V, Q)


def quad_sphere(radius: float = 1.0, n: int = 8) -> PolygonMesh:
    r"""Quad sphere: the split cube of :func:`quad_cube` projected onto a sphere.

    The grid on each cube face is first spaced by :math:`\tan(\pi u / 4)`
    (equal angles), then every point is scaled to length ``radius``, so the
    quads are nearly uniform and non-planar. Closed forms: ``H = 1/r``,
    ``K = 1/r**2``, area ``4 pi r**2``, Euler characteristic 2.

    Parameters
    ----------
    radius : float
        Sphere radius ``r``.
    n : int
        Quads along each edge of the cube (``>= 1``).

    Returns
    -------
    PolygonMesh
        ``6 n^2 + 2`` vertices on the sphere, ``6 n^2`` outward quads.

    Raises
    ------
    ParameterError
        If ``radius <= 0`` or ``n < 1``.

    Examples
    --------
    >>> import numpy as np
    >>> P = quad_sphere(2.0, 3)
    >>> bool(np.allclose(np.linalg.norm(P.V, axis=1), 2.0)), P.n_faces
    (True, 54)
    """
    r = as_positive(radius, "radius")
    n = as_count(n, "n", minimum=1)
    V, Q = _cube_grid(n)
    V = np.tan(V * (np.pi / 4))
    V = r * V / np.linalg.norm(V, axis=1, keepdims=True)
    return _quad_mesh(V, Q)


def quad_torus(
    major: float = 1.0, minor: float = 0.4, n_major: int = 32, n_minor: int = 16
) -> PolygonMesh:
    """Torus of revolution about the z axis, as a grid of quads.

    The vertices are those of :func:`torus` (vertex ``i * n_minor + j`` at
    ``u = 2 pi i / n_major``, ``v = 2 pi j / n_minor``); each grid cell is one
    outward quad. Closed forms as in :func:`torus`; Euler characteristic 0.

    Parameters
    ----------
    major : float
        Distance ``R`` from the axis to the tube centre.
    minor : float
        Tube radius ``r``, ``0 < r < R``.
    n_major : int
        Quads around the axis (``>= 3``).
    n_minor : int
        Quads around the tube (``>= 3``).

    Returns
    -------
    PolygonMesh
        ``n_major * n_minor`` vertices and as many quads.

    Raises
    ------
    ParameterError
        If ``minor >= major`` or a size is too small.

    Examples
    --------
    >>> P = quad_torus(n_major=8, n_minor=4)
    >>> P.n_faces, P.euler_characteristic(), P.genus()
    (32, 0, 1)
    """
    V, _ = torus(major, minor, n_major, n_minor)
    nu, nv = int(n_major), int(n_minor)
    I2, J2 = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    i, j = I2.ravel(), J2.ravel()
    i1, j1 = (i + 1) % nu, (j + 1) % nv
    Q = np.stack([i * nv + j, i1 * nv + j, i1 * nv + j1, i * nv + j1], axis=1)
    return _quad_mesh(V, Q)


def quad_grid(
    nx: int = 10, ny: int = 10, *, width: float = 1.0, height: float = 1.0
) -> PolygonMesh:
    """Flat ``nx x ny`` grid of quads on ``[0, width] x [0, height]`` in ``z = 0``.

    Closed forms: area ``width * height``, ``H = K = 0``, one boundary loop,
    Euler characteristic 1.

    Parameters
    ----------
    nx, ny : int
        Quads along x and y (``>= 1``).
    width, height : float
        Size of the rectangle.

    Returns
    -------
    PolygonMesh
        Vertex ``i * (ny + 1) + j`` at ``(width i / nx, height j / ny, 0)``;
        quads counter-clockwise seen from ``+z``.

    Raises
    ------
    ParameterError
        If a size is not positive.

    Examples
    --------
    >>> P = quad_grid(3, 2)
    >>> P.n_vertices, P.n_faces, P.n_boundary_loops()
    (12, 6, 1)
    """
    nx = as_count(nx, "nx", minimum=1)
    ny = as_count(ny, "ny", minimum=1)
    w = as_positive(width, "width")
    h = as_positive(height, "height")
    X, Y = np.meshgrid(np.linspace(0, w, nx + 1), np.linspace(0, h, ny + 1), indexing="ij")
    V = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], axis=1)
    I2, J2 = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    i, j = I2.ravel(), J2.ravel()
    m = ny + 1
    Q = np.stack([i * m + j, (i + 1) * m + j, (i + 1) * m + j + 1, i * m + j + 1], axis=1)
    return _quad_mesh(V, Q)
