"""Sparse Cholesky backends on ddgkit's systems: analysis, factorisation and solves.

Run:  python benchmarks/solver_backends.py [--sizes nefertiti@0,ogre@1] [--repeats 5]

For each mesh it builds ``K = A + h^2 W`` (lumped barycentric mass, cotan
``W``, ``h`` the mean edge length: the heat method's first matrix) and times,
warm, median over repeats:

* ``cholespy`` (CHOLMOD, ddgkit's ``"cholmod"``): one call does the ordering
  (nested dissection) and the factorisation; then 1- and 3-column solves.
* ``cvxopt`` (CHOLMOD, ddgkit's ``"cvxopt"``): conversion, the AMD ordering,
  the symbolic analysis with that ordering and the numeric factorisation
  separately (the last two are what a matrix of the same pattern pays), then
  the solves.
* ``superlu`` (SciPy, ddgkit's ``"superlu"``): factorisation (MMD ordering
  inside), solves.
* ``qdldl`` and ``pypardiso`` when they import (not ddgkit backends): the
  alternatives measured before choosing.

It writes ``benchmarks/results/solver_backends.md``. What it is for: the
heat-method precompute factorises two such matrices, and issue 7 asks for it
in half of libigl's time; the table shows which backend could and what its
solves would cost the per-query rows.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp

sys.path.insert(0, str(Path(__file__).parent))

import _meshes  # noqa: E402

import ddgkit as ddg  # noqa: E402


def _median_ms(f, repeats):
    f()  # warm
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return 1e3 * float(np.median(ts))


def _system(V, F):
    W = ddg.cotan_laplacian(V, F)
    A = ddg.mass_matrix(V, F, kind="barycentric")
    h = float(np.mean(ddg.edge_lengths(V, F)))
    K = sp.csr_array(A + h * h * W)
    K.sort_indices()
    return K


def _cholespy(K, b1, b3, r):
    from cholespy import CholeskySolverD, MatrixType

    n = K.shape[0]
    ip, ix, x = K.indptr.astype(np.int32), K.indices.astype(np.int32), K.data

    def fac():
        return CholeskySolverD(n, ip, ix, x, MatrixType.CSR)

    s = fac()

    def solve(b):
        out = np.zeros_like(b)
        s.solve(np.ascontiguousarray(b), out)
        return out

    return {"factor": _median_ms(fac, r), "solve1": _median_ms(lambda: solve(b1), 3 * r),
            "solve3": _median_ms(lambda: solve(b3), 3 * r), "x": solve(b1)}


def _cvxopt(K, b1, b3, r):
    import cvxopt
    import cvxopt.amd
    import cvxopt.cholmod as cm

    n = K.shape[0]
    L = sp.tril(K).tocsc()
    cols = np.repeat(np.arange(n, dtype=np.int64), np.diff(L.indptr))

    def conv():
        return cvxopt.spmatrix(cvxopt.matrix(L.data), cvxopt.matrix(L.indices.astype(np.int64)),
                               cvxopt.matrix(cols), (n, n))

    X = conv()
    saved = dict(cm.options)
    cm.options.update(supernodal=2, nmethods=1)
    try:
        p = cvxopt.amd.order(X, uplo="L")
        Fs = cm.symbolic(X, p=p, uplo="L")
        cm.numeric(X, Fs)

        def solve(b):
            B = cvxopt.matrix(np.asfortranarray(b.reshape(n, -1)))
            cm.solve(Fs, B)
            return np.array(B).reshape(b.shape)

        out = {"convert": _median_ms(conv, r),
               "order": _median_ms(lambda: cvxopt.amd.order(X, uplo="L"), r),
               "symbolic": _median_ms(lambda: cm.symbolic(X, p=p, uplo="L"), r),
               "numeric": _median_ms(lambda: cm.numeric(X, Fs), r)}
        out["factor"] = out["convert"] + out["order"] + out["symbolic"] + out["numeric"]
        out["solve1"] = _median_ms(lambda: solve(b1), 3 * r)
        out["solve3"] = _median_ms(lambda: solve(b3), 3 * r)
        out["x"] = solve(b1)
    finally:
        cm.options.clear()
        cm.options.update(saved)
    return out


def _superlu(K, b1, b3, r):
    import scipy.sparse.linalg as sla

    Kc = K.tocsc()

    def fac():
        return sla.splu(Kc, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                        options={"SymmetricMode": True})

    lu = fac()
    return {"factor": _median_ms(fac, r), "solve1": _median_ms(lambda: lu.solve(b1), 3 * r),
            "solve3": _median_ms(lambda: lu.solve(b3), 3 * r), "x": lu.solve(b1)}


def _qdldl(K, b1, b3, r):
    import qdldl

    Kc = sp.csc_matrix(K)
    s = qdldl.Solver(Kc)
    return {"factor": _median_ms(lambda: qdldl.Solver(Kc), r),
            "refactor": _median_ms(lambda: s.update(Kc), r),
            "solve1": _median_ms(lambda: s.solve(b1), 3 * r),
            "solve3": _median_ms(lambda: np.stack([s.solve(c) for c in b3.T], 1), 3 * r),
            "x": s.solve(b1)}


def _pypardiso(K, b1, b3, r):
    from pypardiso import PyPardisoSolver

    U = sp.csr_matrix(sp.triu(K))
    U.sort_indices()

    def fac():
        s = PyPardisoSolver(mtype=2)
        s.factorize(U)
        return s

    s = fac()
    return {"factor": _median_ms(fac, r), "solve1": _median_ms(lambda: s.solve(U, b1), 3 * r),
            "solve3": _median_ms(lambda: s.solve(U, b3), 3 * r), "x": s.solve(U, b1)}


BACKENDS = {"cholespy": _cholespy, "cvxopt": _cvxopt,
            "superlu": _superlu,
            "qdldl": _qdldl, "pypardiso": _pypardiso}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="nefertiti@0,ogre@1")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results"))
    args = ap.parse_args(argv)
    lines = [f"# sparse Cholesky backends; python {platform.python_version()}, "
             f"{platform.machine()}, ddgkit {ddg.__version__}", "",
             "`K = A + h^2 W`; warm medians in ms. cvxopt's factor = convert + AMD order + "
             "symbolic + numeric (a matrix of the same pattern skips the order); qdldl's "
             "refactor reuses its analysis. `err` = max |x - x_cholespy| / max |x_cholespy|.",
             "",
             "| mesh | unknowns | backend | factor | detail | solve 1 col | solve 3 col | err |",
             "|---|---:|---|---:|---|---:|---:|---:|"]
    rng = np.random.default_rng(0)
    for name in args.sizes.split(","):
        V, F = _meshes.load(name)
        K = _system(V, F)
        n = K.shape[0]
        b1, b3 = rng.standard_normal(n), rng.standard_normal((n, 3))
        ref = None
        for bname, fn in BACKENDS.items():
            try:
                res = fn(K, b1, b3, args.repeats)
            except ImportError:
                lines.append(f"| {name} | {n:,} | {bname} | not installed | | | | |")
                continue
            except Exception as exc:  # a backend that fails on this matrix
                lines.append(f"| {name} | {n:,} | {bname} | failed: {type(exc).__name__} "
                             "| | | | |")
                continue
            x = res.pop("x")
            ref = x if ref is None else ref
            err = float(np.abs(x - ref).max() / np.abs(ref).max())
            detail = ", ".join(f"{k} {v:.0f}" if v >= 10 else f"{k} {v:.1f}" for k, v in res.items()
                               if k not in ("factor", "solve1", "solve3"))
            lines.append(f"| {name} | {n:,} | {bname} | {res['factor']:.0f} | {detail} "
                         f"| {res['solve1']:.1f} | {res['solve3']:.1f} | {err:.1e} |")
            print(lines[-1], flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "solver_backends.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out / 'solver_backends.md'}")


if __name__ == "__main__":
    main()
