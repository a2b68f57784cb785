"""Benchmark meshes: the shared real meshes and 1-to-4 midpoint subdivisions of them.

A mesh is named ``<base>@<levels>``: ``ogre@2`` is ogre.obj subdivided twice
(124,008 * 16 = 1,984,128 faces). Sizes on the command line (``100k``,
``500k``, ``2m``) pick the candidate whose face count is closest.

Subdivided meshes are cached as ``.npz`` files (in ``benchmarks/.cache`` by
default) so repeated runs do not pay for subdivision; the cache is keyed by
the source file's size and mtime.
"""

from __future__ import annotations

import os
import zlib
from pathlib import Path

import numpy as np

SHARED = Path(os.environ.get("DDGKIT_SHARED_MESHES", "/work/shared/meshes"))

#: base meshes the benchmark uses, with their face counts (README of shared/meshes)
BASES = {
    "bunny": ("stanford-bunny.obj", 69_451),
    "nefertiti": ("nefertiti.obj", 99_938),
    "ogre": ("ogre.obj", 124_008),
}
MAX_LEVEL = 2


def parse_size(token: str) -> int:
    """``"100k"`` -> 100_000, ``"2m"`` -> 2_000_000, ``"5000"`` -> 5000."""
    t = token.strip().lower()
    mult = 1
    if t.endswith("k"):
        mult, t = 1_000, t[:-1]
    elif t.endswith("m"):
        mult, t = 1_000_000, t[:-1]
    return int(round(float(t) * mult))


def candidates() -> list[tuple[str, int]]:
    """All ``(name, faces)`` pairs available: every base at levels 0..MAX_LEVEL."""
    out = []
    for base, (_, m) in BASES.items():
        for level in range(MAX_LEVEL + 1):
            out.append((f"{base}@{level}", m * 4**level))
    return out


def _split_file(token: str) -> tuple[Path, int] | None:
    """``path`` or ``path@levels`` naming an existing mesh file, else None."""
    path, _, level = token.rpartition("@")
    if path and level.isdigit() and Path(path).is_file():
        return Path(path), int(level)
    if Path(token).is_file():
        return Path(token), 0
    return None


def resolve(token: str) -> str:
    """A size (``500k``), a name (``ogre@1``) or a mesh file (``x.ply``, ``x.ply@1``) -> a name.

    A file is any path ``ddgkit.read_mesh`` reads (OFF, OBJ, PLY, STL; polygons are
    fan-triangulated, STL vertices merged); ``@k`` subdivides it ``k`` times. Its name
    is the path as given, with ``@k`` appended.
    """
    hit = _split_file(token)
    if hit is not None:
        return f"{hit[0]}@{hit[1]}"
    if "@" in token:
        base, level = token.split("@")
        if base not in BASES or not level.isdigit():
            raise ValueError(f"unknown mesh {token!r}; bases are {sorted(BASES)}")
        return token
    try:
        want = parse_size(token)
    except ValueError:
        raise ValueError(f"{token!r} is neither a size (100k, 2m), a mesh name (ogre@1) nor "
                         "an existing mesh file") from None
    return min(candidates(), key=lambda c: abs(np.log(c[1] / want)))[0]


def subdivide(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One 1-to-4 midpoint subdivision, vectorised.

    Every edge gets a midpoint vertex (numbered ``n + edge index``, edges are
    the unique sorted vertex pairs); each triangle ``(a, b, c)`` becomes
    ``(a, ab, ca)``, ``(ab, b, bc)``, ``(ca, bc, c)``, ``(ab, bc, ca)``, so
    orientation is kept and the face count grows by exactly 4.
    """
    n = V.shape[0]
    m = F.shape[0]
    # half-edges (a->b), (b->c), (c->a) in that column order
    H = np.stack([F, np.roll(F, -1, axis=1)], axis=-1).reshape(-1, 2)
    lo = H.min(axis=1)
    hi = H.max(axis=1)
    key = lo * np.int64(n) + hi
    uniq, inv = np.unique(key, return_inverse=True)
    E = np.stack([uniq // n, uniq % n], axis=1)
    mid = n + inv.reshape(m, 3)          # column 0: ab, 1: bc, 2: ca
    Vn = np.concatenate([V, 0.5 * (V[E[:, 0]] + V[E[:, 1]])])
    a, b, c = F[:, 0], F[:, 1], F[:, 2]
    ab, bc, ca = mid[:, 0], mid[:, 1], mid[:, 2]
    Fn = np.concatenate([
        np.stack([a, ab, ca], axis=1),
        np.stack([ab, b, bc], axis=1),
        np.stack([ca, bc, c], axis=1),
        np.stack([ab, bc, ca], axis=1),
    ])
    return np.ascontiguousarray(Vn), np.ascontiguousarray(Fn, dtype=np.int64)


def clean(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop unreferenced vertices (the bunny has some) and renumber the faces.

    potpourri3d refuses meshes with unreferenced vertices and libigl's mass
    matrix is singular on them, so every library gets the compacted mesh.
    """
    used = np.zeros(V.shape[0], dtype=bool)
    used[F.ravel()] = True
    if used.all():
        return np.ascontiguousarray(V), np.ascontiguousarray(F)
    new = np.cumsum(used) - 1
    return np.ascontiguousarray(V[used]), np.ascontiguousarray(new[F], dtype=np.int64)


def _cache_dir() -> Path:
    d = Path(os.environ.get("DDGKIT_BENCH_CACHE", Path(__file__).parent / ".cache"))
    d.mkdir(parents=True, exist_ok=True)
    return d


def load(name: str, *, cache: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and faces of ``<base>@<levels>`` or ``<file>@<levels>`` (``ddgkit.read_mesh``)."""
    import ddgkit as ddg

    base, _, level_s = name.rpartition("@")
    level = int(level_s)
    hit = _split_file(name)
    src = hit[0] if hit is not None else SHARED / BASES[base][0]
    if level == 0:
        V, F = (ddg.read_mesh(src) if hit is None else
                ddg.read_mesh(src, triangulate=True,
                              merge_vertices=src.suffix.lower() == ".stl"))
        return clean(np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64))
    st = src.stat()
    stem = base if hit is None else f"{src.stem}-{zlib.crc32(str(src.resolve()).encode()):08x}"
    path = _cache_dir() / f"{stem}@{level}-{st.st_size}-{int(st.st_mtime)}-v2.npz"
    if cache and path.exists():
        with np.load(path) as z:
            return z["V"], z["F"]
    V, F = load(f"{base}@{level - 1}", cache=cache)
    V, F = subdivide(V, F)
    if cache:
        np.savez(path, V=V, F=F)
    return V, F
