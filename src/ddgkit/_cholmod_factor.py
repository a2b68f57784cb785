"""ddgkit's own triangular solves with the supernodal factor cvxopt's CHOLMOD computes.

Internal to :mod:`ddgkit.solvers` (the ``"cvxopt"`` backend). cvxopt
factorises fast (BLAS-3 supernodes) but its ``cholmod.solve`` is slow: it
solves the columns of a right-hand side one at a time, each through small
BLAS-2 calls. cvxopt hands the factor out as a capsule holding a pointer to
CHOLMOD's ``cholmod_factor`` struct, whose layout is CHOLMOD's public,
documented interface (``cholmod_core.h``). This module reads that struct
with :mod:`ctypes`, checks every field it relies on, views the supernodal
arrays in place (no copy) and solves with the compiled kernels of
:mod:`ddgkit._kernels.cholesky`.

Measured (cotan ``A + h^2 W`` of nefertiti, 49,971 unknowns, 5,774
supernodes, 2.43M stored factor entries), one thread: one column 3.4-3.8 ms
against 4.8-5.6 ms for cvxopt's solve (cholespy, on its own factor: 2.3-3.0
ms); a heat source (one non-zero right-hand side entry) 2.3-2.8 ms, since the
forward solve then visits only the supernodes on the source's
elimination-tree path; three columns, solved together in one pass over the
factor, 5.5-7 ms against 15-17 ms (cholespy 3.5-5 ms). The sweeps are bound
by the per-column latency of the many small supernodes (median 7 columns,
18 rows) and, when the factor is not in cache, by reading it.

Two threads (from ``PARALLEL_MIN`` unknowns, where two CPUs are usable; the
environment variable ``DDGKIT_SOLVE_THREADS=1`` keeps one): the elimination
tree is split into two sets of whole subtrees of about equal work and the
few supernodes above them (:func:`_split`). The forward solve runs the two
sets at once (the second on a copy whose shared rows start at zero, added
in afterwards), then the top; the backward solve the top, then the two
sets. Measured, interleaved with other work in one process (median, 50k /
248k unknowns): one column 3.2 / 17 ms (one thread 4.5 / 25, cholespy 3.7 /
19), three columns 5.3 / 26 ms (7.4 / 40, cholespy 5.1 / 28), a heat source
2.3 / 11 ms (3.2 / 16, cholespy 3.5 / 20). The answer is the one-thread
answer to rounding (the shared rows sum in another order), the same at
every call.

Safety: nothing is read through a pointer before the struct's scalar fields
match what a successful supernodal ``LL^T`` factorisation of a real double
matrix with 64-bit indices holds (a CHOLMOD with another struct layout fails
these checks); then the arrays are checked (supernode bounds, row patterns,
the permutation, positive finite diagonal). Once per process, a small matrix
is solved both ways and compared; any failure means ``None``, and the caller
uses ``cvxopt.cholmod.solve``.
"""

from __future__ import annotations

import ctypes
import os
import threading
from typing import Any

import numpy as np

from ._typing import FloatArray

#: factors of fewer unknowns are solved by cvxopt itself (no numba import for small
#: problems; at 2,000 unknowns the two solves take about the same time)
MIN_UNKNOWNS = 10_000
#: a right-hand side with at most n / SPARSE_RHS non-zero rows takes the path-only
#: forward solve (finding the paths costs about one pass over the supernodes)
SPARSE_RHS = 16

# CHOLMOD's constants (cholmod_core.h)
_CHOLMOD_LONG = 2
_CHOLMOD_REAL = 1
_CHOLMOD_DOUBLE = 0
_CAPSULE_NAME = b"CHOLMOD FACTOR D L"


class _CholmodFactorStruct(ctypes.Structure):
    """``cholmod_factor`` of CHOLMOD 1.7 - 4.x (cholmod_core.h), field for field (also
    read by :mod:`ddgkit._cholmod_direct`: the layout does not depend on the index width)."""

    _fields_ = [
        ("n", ctypes.c_size_t),
        ("minor", ctypes.c_size_t),
        ("Perm", ctypes.c_void_p),
        ("ColCount", ctypes.c_void_p),
        ("IPerm", ctypes.c_void_p),
        ("nzmax", ctypes.c_size_t),
        ("p", ctypes.c_void_p),
        ("i", ctypes.c_void_p),
        ("x", ctypes.c_void_p),
        ("z", ctypes.c_void_p),
        ("nz", ctypes.c_void_p),
        ("next", ctypes.c_void_p),
        ("prev", ctypes.c_void_p),
        ("nsuper", ctypes.c_size_t),
        ("ssize", ctypes.c_size_t),
        ("xsize", ctypes.c_size_t),
        ("maxcsize", ctypes.c_size_t),
        ("maxesize", ctypes.c_size_t),
        ("super", ctypes.c_void_p),
        ("pi", ctypes.c_void_p),
        ("px", ctypes.c_void_p),
        ("s", ctypes.c_void_p),
        ("ordering", ctypes.c_int),
        ("is_ll", ctypes.c_int),
        ("is_super", ctypes.c_int),
        ("is_monotonic", ctypes.c_int),
        ("itype", ctypes.c_int),
        ("xtype", ctypes.c_int),
        ("dtype", ctypes.c_int),
    ]


# private prototypes of the C API calls (setting argtypes on ctypes.pythonapi's shared
# function objects would change them for every other user in the process)
_IS_VALID = ctypes.PYFUNCTYPE(ctypes.c_int, ctypes.py_object, ctypes.c_char_p)(
    ("PyCapsule_IsValid", ctypes.pythonapi)
)
_GET_POINTER = ctypes.PYFUNCTYPE(ctypes.c_void_p, ctypes.py_object, ctypes.c_char_p)(
    ("PyCapsule_GetPointer", ctypes.pythonapi)
)


def _capsule_pointer(capsule: Any) -> int | None:
    """The pointer in a capsule named like cvxopt's real factors, else ``None``."""
    if not _IS_VALID(capsule, _CAPSULE_NAME):
        return None
    ptr = _GET_POINTER(capsule, _CAPSULE_NAME)
    return int(ptr) if ptr else None


def _view(addr: int, count: int, ctype: Any) -> np.ndarray:
    a = np.ctypeslib.as_array((ctype * count).from_address(addr))
    a.flags.writeable = False
    return a


class SupernodalFactor:
    """A supernodal factor ``P M P^T = L L^T`` viewed in place; solves ``M x = b``.

    Build with :meth:`read`; keeps the capsule (the owner of the memory) alive.
    """

    __slots__ = ("n", "_capsule", "perm", "sup", "pi", "px", "ss", "Lx", "parent",
                 "col_super", "_all", "_wmax", "_diag", "_split", "rdiag", "iperm")

    def __init__(self, capsule: Any, n: int, arrays: dict[str, np.ndarray]) -> None:
        self.n = n
        self._capsule = capsule
        self.perm = arrays["perm"]
        self.iperm = np.empty_like(self.perm)
        self.iperm[self.perm] = np.arange(n, dtype=self.perm.dtype)
        self.sup, self.pi, self.px = arrays["sup"], arrays["pi"], arrays["px"]
        self.ss, self.Lx = arrays["ss"], arrays["Lx"]
        self.parent, self.col_super = arrays["parent"], arrays["col_super"]
        self._diag = arrays["diag"]  # where each column's diagonal entry is stored
        self.rdiag = 1.0 / self.Lx[self._diag]  # its reciprocals, for the kernels
        nsuper = self.sup.shape[0] - 1
        self._all = np.arange(nsuper, dtype=np.int64)
        self._wmax = int(np.diff(self.pi).max()) if nsuper else 0
        self._split: Any = None  # the two-thread plan, made at the first solve

    @classmethod
    def read(cls, capsule: Any, n: int) -> SupernodalFactor | None:
        """The factor in ``capsule`` (cvxopt's ``cholmod.symbolic`` + ``numeric``), or ``None``.

        ``None`` unless every check of the module notes passes and this
        process's one-time comparison with cvxopt's own solve did.
        """
        f = cls._read(capsule, n)
        if f is None or not _self_check():
            return None
        return f

    @classmethod
    def _read(cls, capsule: Any, n: int) -> SupernodalFactor | None:
        ptr = _capsule_pointer(capsule)
        if ptr is None or n <= 0:
            return None
        st = _CholmodFactorStruct.from_address(ptr)
        nsuper, ssize, xsize = int(st.nsuper), int(st.ssize), int(st.xsize)
        if not (
            st.n == n
            and st.minor == n  # factorised, and successfully
            and st.is_ll == 1
            and st.is_super == 1
            and st.itype == _CHOLMOD_LONG
            and st.xtype == _CHOLMOD_REAL
            and st.dtype == _CHOLMOD_DOUBLE
            and 1 <= nsuper <= n
            and n <= ssize <= n * n
            and n <= xsize <= n * n
            and all((st.Perm, st.x, st.super, st.pi, st.px, st.s))
        ):
            return None
        i8 = ctypes.c_int64
        perm = _view(st.Perm, n, i8)
        sup = _view(st.super, nsuper + 1, i8)
        pi = _view(st.pi, nsuper + 1, i8)
        px = _view(st.px, nsuper + 1, i8)
        if not (sup[0] == 0 and sup[-1] == n and pi[0] == 0 and pi[-1] == ssize and px[0] == 0):
            return None
        nc, nr = np.diff(sup), np.diff(pi)
        if not ((nc > 0).all() and (nr >= nc).all()):
            return None
        if not (np.array_equal(np.diff(px), nr * nc) and px[-1] <= xsize):
            return None
        ss = _view(st.s, ssize, i8)
        Lx = _view(st.x, xsize, ctypes.c_double)
        if not (((perm >= 0) & (perm < n)).all() and ((ss >= 0) & (ss < n)).all()):
            return None
        seen = np.zeros(n, dtype=bool)
        seen[perm] = True  # n entries hitting all n places: a permutation
        if not seen.all():
            return None
        col_super = np.repeat(np.arange(nsuper, dtype=np.int64), nc)
        cols = np.arange(n, dtype=np.int64)
        offset = cols - np.repeat(sup[:-1], nc)  # column j's place in its supernode
        lead = np.repeat(pi[:-1], nc) + offset
        if not np.array_equal(ss[lead], cols):  # each supernode's own columns first
            return None
        step = np.diff(ss)
        inside = np.ones(ssize - 1, dtype=bool)
        inside[pi[1:-1] - 1] = False  # the step from one supernode's rows to the next's
        if not (step[inside] > 0).all():  # rows increasing within a supernode
            return None
        below = pi[:-1] + nc
        has = below < pi[1:]
        parent = np.full(nsuper, -1, dtype=np.int64)
        parent[has] = col_super[ss[below[has]]]
        if not (parent[has] > np.flatnonzero(has)).all():  # a tree, children first
            return None
        at = np.repeat(px[:-1], nc) + offset * (np.repeat(nr, nc) + 1)
        if not _positive_finite(Lx[at]):
            return None
        arrays = dict(perm=perm, sup=sup, pi=pi, px=px, ss=ss, Lx=Lx, parent=parent,
                      col_super=col_super, diag=at)
        return cls(capsule, n, arrays)

    def refactorised(self) -> SupernodalFactor | None:
        """The view of the capsule's values after CHOLMOD refactorised it in place.

        A refactorisation keeps the symbolic part, so this view's checked
        pattern arrays are shared; only the scalar fields, the values' place
        and the diagonal are checked again (``None`` if anything moved).
        """
        ptr = _capsule_pointer(self._capsule)
        if ptr is None:
            return None
        st = _CholmodFactorStruct.from_address(ptr)
        nsuper = self.sup.shape[0] - 1
        if not (
            st.n == self.n
            and st.minor == self.n
            and (st.is_ll, st.is_super, st.itype, st.xtype, st.dtype)
            == (1, 1, _CHOLMOD_LONG, _CHOLMOD_REAL, _CHOLMOD_DOUBLE)
            and st.nsuper == nsuper
            and st.ssize == self.ss.shape[0]
            and st.x
            and st.super == self.sup.ctypes.data
            and st.s == self.ss.ctypes.data
            and st.Perm == self.perm.ctypes.data
        ):
            return None
        Lx = _view(st.x, int(st.xsize), ctypes.c_double)
        if Lx.shape[0] < self.px[-1] or not _positive_finite(Lx[self._diag]):
            return None
        f = object.__new__(SupernodalFactor)
        for name in self.__slots__:
            setattr(f, name, getattr(self, name))
        f.Lx = Lx
        f.rdiag = 1.0 / Lx[self._diag]
        return f

    def own_values(self) -> None:
        """Keep a copy of the factor's values, so that its memory may be refactorised.

        The pattern arrays stay views (a refactorisation keeps them).
        """
        Lx = np.array(self.Lx)
        Lx.flags.writeable = False
        self.Lx = Lx

    def solve(self, b: FloatArray) -> FloatArray:
        """``M^{-1} b`` for ``b`` of shape (n,) or (n, k); thread-safe (read-only factor)."""
        from ._kernels import cholesky as kc

        n = self.n
        B2 = np.ascontiguousarray(np.reshape(b, (n, -1)), dtype=np.float64)
        k = B2.shape[1]
        Y = np.empty((k, n))  # one right-hand side per row, in the factor's order
        nz = np.empty(n // SPARSE_RHS + 1, dtype=np.int64)
        cnt = kc.gather_rows(B2, self.iperm, Y, nz)
        plan = self._plan()
        if cnt * SPARSE_RHS <= n:
            mark = np.zeros(self._all.shape[0], dtype=np.bool_)
            self._forward(Y, kc.reach(self.parent, self.col_super, nz[:cnt], mark))
        elif plan is None:
            self._forward(Y, self._all)
        else:  # the two parts' subtrees at once, then the top they share
            Yb = Y.copy()
            Yb[:, plan.top_cols] = 0.0  # so that Yb's top rows collect part b's updates alone
            _both(self._forward, (Y, plan.part_a), (Yb, plan.part_b))
            kc.merge_part(Y, Yb, plan.b_cols, plan.top_cols)
            self._forward(Y, plan.top)
        if plan is None:
            self._backward(Y, self._all)
        else:  # the top first, then the two parts (they only read the top's values)
            self._backward(Y, plan.top)
            _both(self._backward, (Y, plan.part_a), (Y, plan.part_b))
        out = np.empty((n, k))
        kc.scatter_rows(Y, self.perm, out)
        return out.reshape(np.shape(b))

    def _forward(self, Y: FloatArray, todo: np.ndarray) -> None:
        self._sweep(Y, todo, forward=True)

    def _backward(self, Y: FloatArray, todo: np.ndarray) -> None:
        self._sweep(Y, todo, forward=False)

    def _sweep(self, Y: FloatArray, todo: np.ndarray, *, forward: bool) -> None:
        """One triangular solve over ``todo``: three right-hand sides per pass, then one by one."""
        from ._kernels import cholesky as kc

        args = (self.sup, self.pi, self.px, self.ss, self.Lx, self.rdiag)
        k = Y.shape[0]
        g = 3 * (k // 3)
        if g:
            w3 = np.empty((3, self._wmax))
            for q0 in range(0, g, 3):
                (kc.forward3 if forward else kc.backward3)(*args, Y, q0, w3, todo)
        if g < k:
            (kc.forward if forward else kc.backward)(*args, Y[g:], np.empty(self._wmax), todo)

    def _plan(self) -> _Plan | None:
        """The two-thread split of this factor (made once), or ``None`` for serial solves."""
        if self._split is None:
            self._split = False
            if self.n >= PARALLEL_MIN and _threads() >= 2:
                self._split = _split(self) or False
        return self._split or None


class _Plan:
    """Two sets of whole subtrees of the elimination tree, and the supernodes above them."""

    __slots__ = ("part_a", "part_b", "top", "b_cols", "top_cols", "speedup")

    def __init__(self, f: SupernodalFactor, group: np.ndarray, speedup: float) -> None:
        self.part_a = np.flatnonzero(group == 0)
        self.part_b = np.flatnonzero(group == 1)
        self.top = np.flatnonzero(group == 2)
        col_group = group[f.col_super]
        self.b_cols = np.flatnonzero(col_group == 1)
        self.top_cols = np.flatnonzero(col_group == 2)
        self.speedup = speedup


def _split(f: SupernodalFactor) -> _Plan | None:
    """Split the elimination tree for two threads (greedy; ``None`` if it would not pay).

    Work of a supernode: its stored entries plus 86 per column (measured: a
    column's fixed cost is about that of 86 entries). Starting from the roots,
    the heaviest subtree is moved to the top (its root solved after the two
    parts) until the best greedy two-way partition of the remaining subtrees
    stops improving the span ``top + max(part)``; a few steps suffice (the
    top is the root separator's chain).
    """
    from ._kernels import cholesky as kc

    nc = np.diff(f.sup)
    work = (np.diff(f.pi) * nc + 86 * nc).astype(np.float64)
    total = float(work.sum())
    sub = kc.subtree_sums(f.parent, work)
    nsuper = nc.shape[0]
    order = np.argsort(f.parent, kind="stable")  # children grouped by parent; roots (-1) first
    first = np.searchsorted(f.parent[order], np.arange(-1, nsuper + 1))

    def children(S: int) -> np.ndarray:  # S = -1: the roots
        return order[first[S + 1] : first[S + 2]]

    cand = list(children(-1))
    top: list[int] = []
    best: tuple[float, list[int], list[int]] | None = None
    for _ in range(64):
        loads = [0.0, 0.0]
        parts: list[list[int]] = [[], []]
        for S in sorted(cand, key=lambda x: -sub[x]):
            i = int(loads[1] < loads[0])
            loads[i] += sub[S]
            parts[i].append(S)
        span = float(work[top].sum()) + max(loads)
        if best is None or span < best[0]:
            best = (span, list(top), parts)
        if not cand:
            break
        S = max(cand, key=lambda x: sub[x])
        cand.remove(S)
        top.append(S)
        cand.extend(children(S).tolist())
    assert best is not None
    span, top, (roots_a, roots_b) = best
    if not roots_a or not roots_b or total / span < 1.25:
        return None
    group = np.full(nsuper, -1, dtype=np.int64)
    group[top] = 2
    group[roots_a] = 0
    group[roots_b] = 1
    kc.inherit_group(f.parent, group)  # each subtree takes its root's part
    return _Plan(f, group, total / span)


#: factors of fewer unknowns solve on one thread (two threads' hand-overs cost about
#: 0.1 ms a solve)
PARALLEL_MIN = 20_000
_POOL: Any = None
_POOL_PID = -1
_POOL_LOCK = threading.Lock()


def _both(fn: Any, here: tuple[Any, ...], there: tuple[Any, ...]) -> None:
    """``fn(*here)`` on this thread while the helper thread runs ``fn(*there)``.

    Whichever thread first claims ``there`` runs it: if the helper has not
    started when this thread is done (the other CPU busy), this thread runs
    it too, and the helper, when it comes, finds it taken (so a busy machine
    costs at most a one-thread solve). Where no helper can run (no thread
    could be started, or the interpreter is shutting down and refuses new
    work), both run here, one after the other.
    """
    claim = threading.Lock()

    def helper() -> None:
        if claim.acquire(blocking=False):
            fn(*there)

    try:
        job = _pool().submit(helper)
    except RuntimeError:
        job = None
    fn(*here)
    if claim.acquire(blocking=False):
        fn(*there)  # the helper had not started it
    elif job is not None:
        job.result()


def _threads() -> int:
    """Threads for a solve: ``DDGKIT_SOLVE_THREADS`` (1 or 2), else 2 where 2 CPUs are usable."""
    env = os.environ.get("DDGKIT_SOLVE_THREADS", "").strip()
    if env in ("1", "2"):
        return int(env)
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        usable = os.cpu_count() or 1
    return 2 if usable >= 2 else 1


def _pool() -> Any:
    """The one helper thread of the parallel solves (made again after a fork)."""
    global _POOL, _POOL_PID
    pid = os.getpid()
    if _POOL is None or _POOL_PID != pid:
        with _POOL_LOCK:
            if _POOL is None or _POOL_PID != pid:
                from concurrent.futures import ThreadPoolExecutor

                _POOL = ThreadPoolExecutor(max_workers=1, thread_name_prefix="ddgkit-solve")
                _POOL_PID = pid
    return _POOL


def _positive_finite(d: np.ndarray) -> bool:
    return bool(np.isfinite(d).all() and (d > 0).all())


_CHECK_LOCK = threading.Lock()
_CHECKED: bool | None = None


def _self_check() -> bool:
    """Once per process: a small factor solved by cvxopt and by ddgkit agree."""
    global _CHECKED
    if _CHECKED is None:
        with _CHECK_LOCK:
            if _CHECKED is None:
                _CHECKED = _compare_on_grid()
    return _CHECKED


def _compare_on_grid(side: int = 24) -> bool:
    """Factor ``I + L`` of a ``side x side`` grid with cvxopt; solve both ways."""
    try:
        import cvxopt
        import cvxopt.amd
        import scipy.sparse as sp

        from .solvers import _cvxopt_cholmod

        g = sp.diags_array([-1.0, 2.0, -1.0], offsets=[-1, 0, 1], shape=(side, side))
        eye = sp.eye_array(side)
        M = sp.tril(sp.kron(g, eye) + sp.kron(eye, g) + 0.5 * sp.eye_array(side * side)).tocoo()
        n = side * side
        X = cvxopt.spmatrix(M.data.tolist(), M.row.tolist(), M.col.tolist(), (n, n))
        rng = np.random.default_rng(1)
        b = rng.standard_normal((n, 2))
        with _cvxopt_cholmod() as cm:
            Fs = cm.symbolic(X, p=cvxopt.amd.order(X, uplo="L"), uplo="L")
            cm.numeric(X, Fs)
            B = cvxopt.matrix(np.asfortranarray(b))
            cm.solve(Fs, B)
        ref = np.array(B)
        f = SupernodalFactor._read(Fs, n)
        if f is None or f.sup.shape[0] < 3:  # the check must cover several supernodes
            return False
        mine = f.solve(b)
        delta = np.zeros(n)
        delta[n // 3] = 1.0  # the path-only forward solve too
        with _cvxopt_cholmod() as cm:
            D = cvxopt.matrix(delta.copy())
            cm.solve(Fs, D)
        ok = np.allclose(mine, ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())
        ok &= np.allclose(f.solve(delta), np.array(D).ravel(), rtol=1e-10, atol=1e-14)
        return bool(ok)
    except Exception:  # any surprise: do not use the in-place route
        return False
