"""Denoising accuracy on fandisk (SCOPE A2, A4, A5, A6): a Markdown table of errors.

Adds seeded Gaussian noise along the vertex normals (sigma = 0.2 x mean edge
length) to ``../shared/meshes/fandisk.obj`` and measures, against the clean
mesh, for implicit smoothing, fairing, bilateral and L0 denoising:

* the mean vertex distance (in units of the mean edge length);
* the mean angle between face normals (degrees), over all faces and over
  the faces next to a sharp edge (dihedral angle > 60 degrees in the clean
  mesh), which is where feature preservation shows.

Every method is run over a small grid of its main parameter and the best
setting (lowest mean normal error over all faces) is reported, together with
the setting, so no method is handicapped by a bad default.

Usage::

    python benchmarks/denoise_fandisk.py [--mesh PATH] [--seed 0] [-o table.md]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import ddgkit as ddg
from ddgkit.denoise import bilateral_denoise, l0_denoise
from ddgkit.smoothing import fairing, implicit_smoothing

HERE = Path(__file__).resolve()
DEFAULT_MESH = HERE.parents[2] / "shared" / "meshes" / "fandisk.obj"


def load_mesh(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Read an OBJ with ddgkit's reader if present, else a minimal parser."""
    for getter in (
        lambda: ddg.read_mesh,
        lambda: __import__("ddgkit.io", fromlist=["read_mesh"]).read_mesh,
    ):
        try:
            return getter()(str(path))
        except (AttributeError, ImportError):
            continue
    try:
        from ddgkit.io.obj import read_obj

        return read_obj(str(path))
    except ImportError:
        pass
    V, F = [], []
    for line in path.read_text().splitlines():
        tok = line.split()
        if not tok:
            continue
        if tok[0] == "v":
            V.append([float(x) for x in tok[1:4]])
        elif tok[0] == "f":
            idx = [int(t.split("/")[0]) for t in tok[1:]]
            idx = [i - 1 if i > 0 else len(V) + i for i in idx]
            for k in range(1, len(idx) - 1):
                F.append([idx[0], idx[k], idx[k + 1]])
    return np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64)


def face_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    return N / np.linalg.norm(N, axis=1, keepdims=True)


def vertex_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    out = np.zeros_like(V)
    for k in range(3):
        np.add.at(out, F[:, k], N)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def mean_edge_length(V: np.ndarray, F: np.ndarray) -> float:
    E = ddg.edges(F, n_vertices=len(V))
    return float(np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1).mean())


def sharp_faces(V: np.ndarray, F: np.ndarray, degrees: float = 60.0) -> np.ndarray:
    """Mask of faces incident to an interior edge whose dihedral angle exceeds ``degrees``."""
    EF = ddg.edge_face_adjacency(F, n_vertices=len(V))
    inner = (EF >= 0).all(axis=1)
    N = face_normals(V, F)
    a, b = EF[inner, 0], EF[inner, 1]
    ang = np.degrees(np.arccos(np.clip(np.einsum("ij,ij->i", N[a], N[b]), -1, 1)))
    mask = np.zeros(len(F), dtype=bool)
    sharp = ang > degrees
    mask[a[sharp]] = True
    mask[b[sharp]] = True
    return mask


def add_noise(V: np.ndarray, F: np.ndarray, *, sigma_rel: float = 0.2, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    sigma = sigma_rel * mean_edge_length(V, F)
    return V + sigma * rng.standard_normal(len(V))[:, None] * vertex_normals(V, F)


def errors(U: np.ndarray, V: np.ndarray, F: np.ndarray, sharp: np.ndarray, lbar: float) -> dict:
    dist = np.linalg.norm(U - V, axis=1).mean() / lbar
    c = np.clip(np.einsum("ij,ij->i", face_normals(U, F), face_normals(V, F)), -1, 1)
    ang = np.degrees(np.arccos(c))
    return {
        "dist": float(dist),
        "angle": float(ang.mean()),
        "angle_sharp": float(ang[sharp].mean()),
        "angle_smooth": float(ang[~sharp].mean()),
    }


def methods(lbar: float):
    """(name, parameter label, list of (setting, callable(V, F) -> U))."""
    yield (
        "implicit smoothing (cotan)",
        "dt / l^2, steps",
        [
            (
                f"{c:g}, {s}",
                lambda V, F, c=c, s=s: implicit_smoothing(V, F, dt=c * lbar**2, steps=s),
            )
            for c in (0.05, 0.1, 0.2, 0.5)
            for s in (1, 3)
        ],
    )
    yield (
        "fairing (cotan)",
        "w * l^4",
        [
            (f"{w:g}", lambda V, F, w=w: fairing(V, F, weight=w / lbar**4))
            for w in (1.0, 3.0, 10.0, 30.0, 100.0)
        ],
    )
    yield (
        "bilateral (Fleishman 2003)",
        "iterations, rings, sigma_s / l",
        [
            (
                f"{it}, {r}, {'adaptive' if ss is None else f'{ss:g}'}",
                lambda V, F, it=it, r=r, ss=ss: bilateral_denoise(
                    V, F, iterations=it, rings=r, sigma_s=None if ss is None else ss * lbar
                ),
            )
            for it in (3, 5)
            for r in (1, 2)
            for ss in (None, 0.1, 0.2)
        ],
    )
    yield (
        "L0 (He & Schaefer 2013)",
        "lambda / default",
        [
            (f"{m:g}", lambda V, F, m=m: l0_denoise(V, F, lam=m * _l0_default_lam(V, F)))
            for m in (0.5, 1.0, 2.0, 4.0, 8.0, 16.0)
        ],
    )


def _l0_default_lam(V: np.ndarray, F: np.ndarray) -> float:
    return l0_denoise(V, F, beta0=1.0, beta_max=1.0, return_schedule=True)[1].lam


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", type=Path, default=DEFAULT_MESH)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--noise", type=float, default=0.2, help="sigma / mean edge length")
    ap.add_argument("-o", "--output", type=Path, default=None, help="write the table here too")
    args = ap.parse_args(argv)
    if not args.mesh.is_file():
        print(f"mesh not found: {args.mesh}", file=sys.stderr)
        return 1
    V, F = load_mesh(args.mesh)
    lbar = mean_edge_length(V, F)
    sharp = sharp_faces(V, F)
    noisy = add_noise(V, F, sigma_rel=args.noise, seed=args.seed)
    rows = [("noisy input", "-", errors(noisy, V, F, sharp, lbar), 0.0)]
    for name, label, grid in methods(lbar):
        best = None
        for setting, fn in grid:
            t0 = time.perf_counter()
            U = fn(noisy, F)
            dt = time.perf_counter() - t0
            e = errors(U, V, F, sharp, lbar)
            if best is None or e["angle"] < best[2]["angle"]:
                best = (name, f"{label} = {setting}", e, dt)
        rows.append(best)
    lines = [
        f"Denoising `{args.mesh.name}` ({len(V)} vertices, {len(F)} faces; "
        f"{int(sharp.sum())} faces "
        f"next to a > 60 deg edge). Noise: Gaussian along vertex normals, sigma = {args.noise:g} x "
        f"mean edge length, seed {args.seed}. Distances in mean edge lengths; angles in degrees "
        "between face normals of the result and of the clean mesh. Best setting per method "
        "(lowest mean angle).",
        "",
        "| method | best setting | mean vertex distance | mean normal error "
        "| on sharp-edge faces | elsewhere | time (s) |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for name, setting, e, dt in rows:
        lines.append(
            f"| {name} | {setting} | {e['dist']:.3f} | {e['angle']:.2f} | "
            f"{e['angle_sharp']:.2f} | {e['angle_smooth']:.2f} | {dt:.2f} |"
        )
    table = "\n".join(lines)
    print(table)
    if args.output:
        args.output.write_text(table + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
