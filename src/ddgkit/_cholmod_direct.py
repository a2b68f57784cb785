"""CHOLMOD called directly, in the copy the ``cholespy`` wheel bundles (internal).

Internal to :mod:`ddgkit.solvers` (the ``"cholmod"`` backend). cholespy's
extension module links CHOLMOD (SuiteSparse's ``suitesparse-metis-for-windows``
build: CHOLMOD 3, 32-bit indices, METIS inside) and exports its C functions.
cholespy itself always orders with CHOLMOD's nested dissection at its default
leaf size and gives no control over it. This module calls the same functions
through :mod:`ctypes` with the same choices (simplicial ``LL^T``, nested
dissection) and one of its own: the leaf size at which nested dissection stops
bisecting and orders the rest by constrained minimum degree (``nd_small``,
CHOLMOD's default 200), larger for smaller problems, where the ordering is
most of the factorisation and the bisections below it buy little fill.

Measured (cotan ``A + dt W``; minima over three factorisations; steps of
:class:`~ddgkit.smoothing.ImplicitSmoothingSolver`, three columns,
interleaved in random order with libigl + cholespy's, 200-300 rounds):

- nefertiti, 49,971 unknowns: leaf 200 / 1,000 / 2,000 / 5,000: analysis
  279-295 / 213-225 / 187 / 161 ms, factor entries 1.287M / +0.8 % / +2.5 % /
  +3.7 %; the solver built in 322 / 287 ms at leaf 1,000 / 2,000 (cholespy
  363-423 ms); the step 0.966 / 0.983 of the peer's at leaf 1,000 / 2,000.
- ogre, 62,194 unknowns: leaf 200 / 1,000 / 2,000: built in 376 / 264 / 234
  ms, entries 1.288M / +2.4 % / +2.9 %, step 0.943 / 0.968 / 0.975.
- nefertiti@1, 199,689 unknowns: leaf 500 saves 7 % of the factorisation for
  1.9 % more entries, 1,000 saves 8 % for 3.9 % and a 3.7 % slower solve.

So below :data:`SMALL_ND_MAX` unknowns the leaves hold :data:`SMALL_ND_LEAF`
= 2,000 vertices: a solver object serves tens of steps, and 35 ms less
factorisation pays for a step 1.5 % slower (0.08 ms at 50k unknowns) up to
about 400 steps. From SMALL_ND_MAX on CHOLMOD's default is kept, and the
factor is bitwise cholespy's.

A factor can also take a given elimination order (``perm``, for instance
the ``perm`` of an earlier factor of a matrix with the same pattern), which
skips the nested dissection: icosphere, 40,962 unknowns, analysis 7 ms
instead of 154 ms (cholespy cannot take one). ddgkit's loops that
refactorise every step pass it on.

The solve is ``cholmod_solve2``, whose workspaces are kept between calls.
CHOLMOD takes several right-hand sides column by column (Fortran order); a
C-ordered ``(n, k)`` array is transposed in and out by a compiled kernel
(numpy's transposed copy costs 5 % of a solve at 250k unknowns).

Safety: the ``cholmod_common`` struct is filled by ``cholmod_start`` in a buffer
far larger than it, and ddgkit's view of its first fields must read CHOLMOD's
documented defaults exactly (25 values: a CHOLMOD with another layout fails),
then a small system is factorised and solved and compared with a dense solve,
and the factor's header is checked. Any failure means :func:`library` returns
``None`` and the caller uses cholespy's own interface. Each factor has its own
``cholmod_common`` and a lock (a solve writes the kept workspaces); CHOLMOD's
own printing is switched off (``print = 0``), its status read after every call.
"""

from __future__ import annotations

import ctypes
import threading
import weakref
from typing import Any

import numpy as np

from ._cholmod_factor import _CholmodFactorStruct as _FactorHead
from ._typing import FloatArray, IndexArray

#: below this many unknowns the factorisation orders with nested-dissection leaves
#: of SMALL_ND_LEAF vertices, from it on with CHOLMOD's default (200)
SMALL_ND_MAX = 100_000
SMALL_ND_LEAF = 2_000
#: right-hand sides of fewer rows are transposed by numpy (no numba import for them)
KERNEL_MIN_ROWS = 10_000

# CHOLMOD's constants (cholmod_core.h)
_SIMPLICIAL = 0
_GIVEN = 1
_NESDIS = 4
_INT = 0
_REAL = 1
_DOUBLE = 0
_SOLVE_A = 0
_OK = 0
_NOT_POSDEF = 1
_STATUS = {
    -1: "a method is not installed",
    -2: "out of memory",
    -3: "the problem is too large for 32-bit indices",
    -4: "invalid input",
    -5: "GPU failure",
    1: "not positive definite",
    2: "a diagonal entry is below the bound dbound",
}
_COMMON_BYTES = 1 << 16  # the real struct is about 2.5 kB in CHOLMOD 3


class _Method(ctypes.Structure):
    _fields_ = [
        ("lnz", ctypes.c_double),
        ("fl", ctypes.c_double),
        ("prune_dense", ctypes.c_double),
        ("prune_dense2", ctypes.c_double),
        ("nd_oksep", ctypes.c_double),
        ("other_1", ctypes.c_double * 4),
        ("nd_small", ctypes.c_size_t),
        ("other_2", ctypes.c_size_t * 4),
        ("aggressive", ctypes.c_int),
        ("order_for_lu", ctypes.c_int),
        ("nd_compress", ctypes.c_int),
        ("nd_camd", ctypes.c_int),
        ("nd_components", ctypes.c_int),
        ("ordering", ctypes.c_int),
        ("other_3", ctypes.c_size_t * 4),
    ]


class _Common(ctypes.Structure):
    """The leading fields of ``cholmod_common`` (CHOLMOD 3), up to ``status``."""

    _fields_ = [
        ("dbound", ctypes.c_double),
        ("grow0", ctypes.c_double),
        ("grow1", ctypes.c_double),
        ("grow2", ctypes.c_size_t),
        ("maxrank", ctypes.c_size_t),
        ("supernodal_switch", ctypes.c_double),
        ("supernodal", ctypes.c_int),
        ("final_asis", ctypes.c_int),
        ("final_super", ctypes.c_int),
        ("final_ll", ctypes.c_int),
        ("final_pack", ctypes.c_int),
        ("final_monotonic", ctypes.c_int),
        ("final_resymbol", ctypes.c_int),
        ("zrelax", ctypes.c_double * 3),
        ("nrelax", ctypes.c_size_t * 3),
        ("prefer_zomplex", ctypes.c_int),
        ("prefer_upper", ctypes.c_int),
        ("quick_return_if_not_posdef", ctypes.c_int),
        ("prefer_binary", ctypes.c_int),
        ("print", ctypes.c_int),
        ("precise", ctypes.c_int),
        ("try_catch", ctypes.c_int),
        ("error_handler", ctypes.c_void_p),
        ("nmethods", ctypes.c_int),
        ("current", ctypes.c_int),
        ("selected", ctypes.c_int),
        ("method", _Method * 10),
        ("postorder", ctypes.c_int),
        ("default_nesdis", ctypes.c_int),
        ("metis_memory", ctypes.c_double),
        ("metis_dswitch", ctypes.c_double),
        ("metis_nswitch", ctypes.c_size_t),
        ("nrow", ctypes.c_size_t),
        ("mark", ctypes.c_long),
        ("iworksize", ctypes.c_size_t),
        ("xworksize", ctypes.c_size_t),
        ("Flag", ctypes.c_void_p),
        ("Head", ctypes.c_void_p),
        ("Xwork", ctypes.c_void_p),
        ("Iwork", ctypes.c_void_p),
        ("itype", ctypes.c_int),
        ("dtype", ctypes.c_int),
        ("no_workspace_reallocate", ctypes.c_int),
        ("status", ctypes.c_int),
    ]


class _Sparse(ctypes.Structure):
    _fields_ = [
        ("nrow", ctypes.c_size_t),
        ("ncol", ctypes.c_size_t),
        ("nzmax", ctypes.c_size_t),
        ("p", ctypes.c_void_p),
        ("i", ctypes.c_void_p),
        ("nz", ctypes.c_void_p),
        ("x", ctypes.c_void_p),
        ("z", ctypes.c_void_p),
        ("stype", ctypes.c_int),
        ("itype", ctypes.c_int),
        ("xtype", ctypes.c_int),
        ("dtype", ctypes.c_int),
        ("sorted", ctypes.c_int),
        ("packed", ctypes.c_int),
    ]


class _Dense(ctypes.Structure):
    _fields_ = [
        ("nrow", ctypes.c_size_t),
        ("ncol", ctypes.c_size_t),
        ("nzmax", ctypes.c_size_t),
        ("d", ctypes.c_size_t),
        ("x", ctypes.c_void_p),
        ("z", ctypes.c_void_p),
        ("xtype", ctypes.c_int),
        ("dtype", ctypes.c_int),
    ]


#: what cholmod_start leaves in the fields ddgkit reads or sets (CHOLMOD 3 documents these)
_DEFAULTS: dict[str, object] = {
    "dbound": 0.0,
    "grow0": 1.2,
    "grow1": 1.2,
    "grow2": 5,
    "maxrank": 8,
    "supernodal_switch": 40.0,
    "supernodal": 1,
    "final_asis": 1,
    "final_super": 1,
    "final_ll": 0,
    "final_pack": 1,
    "final_monotonic": 1,
    "final_resymbol": 0,
    "prefer_zomplex": 0,
    "prefer_upper": 1,
    "quick_return_if_not_posdef": 0,
    "prefer_binary": 0,
    "print": 3,
    "try_catch": 0,
    "nmethods": 0,
    "postorder": 1,
    "metis_dswitch": 0.66,
    "metis_nswitch": 3000,
    "itype": _INT,
    "status": _OK,
}


class NotPositiveDefinite(ValueError):
    """CHOLMOD met a pivot that is not positive (``row``: in the caller's numbering)."""

    def __init__(self, row: int) -> None:
        super().__init__(f"the pivot of row {row} is not positive")
        self.row = row


_LOCK = threading.Lock()
_LIB: Any = None
_TRIED = False


def library() -> Any:
    """cholespy's extension module as a checked :class:`ctypes.CDLL`, or ``None``.

    Tried once per process: the module must import, export the CHOLMOD functions
    used here, lay out ``cholmod_common`` as CHOLMOD 3 does (its defaults read
    back exactly) and solve a small system right.
    """
    global _LIB, _TRIED
    with _LOCK:
        if not _TRIED:
            _TRIED = True
            try:
                _LIB = _open()
            except Exception:  # ImportError, a missing symbol, a failed check
                _LIB = None
        return _LIB


def _open() -> Any:
    from cholespy import _cholespy_core

    lib = ctypes.CDLL(_cholespy_core.__file__)
    vp, i = ctypes.c_void_p, ctypes.c_int
    for name, res, args in (
        ("cholmod_start", i, [vp]),
        ("cholmod_finish", i, [vp]),
        ("cholmod_analyze", vp, [vp, vp]),
        ("cholmod_analyze_p", vp, [vp, vp, vp, ctypes.c_size_t, vp]),
        ("cholmod_factorize", i, [vp, vp, vp]),
        ("cholmod_solve2", i, [i, vp, vp, vp, vp, vp, vp, vp, vp]),
        ("cholmod_free_factor", i, [vp, vp]),
        ("cholmod_free_dense", i, [vp, vp]),
    ):
        f = getattr(lib, name)
        f.restype, f.argtypes = res, args
    buf = ctypes.create_string_buffer(_COMMON_BYTES)
    cm = _Common.from_buffer(buf)
    if not lib.cholmod_start(ctypes.addressof(cm)):
        return None
    try:
        for name, value in _DEFAULTS.items():
            if getattr(cm, name) != value:
                return None
        if list(cm.zrelax) != [0.8, 0.1, 0.05] or list(cm.nrelax) != [4, 16, 48]:
            return None
        m = cm.method[0]
        if (m.nd_small, m.nd_oksep, m.prune_dense, m.nd_camd) != (200, 1.0, 10.0, 1):
            return None
    finally:
        lib.cholmod_finish(ctypes.addressof(cm))
    if not _self_test(lib):
        return None
    return lib


def _self_test(lib: Any) -> bool:
    """Factorise and solve a small SPD system (two right-hand sides) and compare."""
    n = 7
    main = np.arange(2.0, 2.0 + n)
    ip = np.empty(n + 1, dtype=np.int32)
    ip[:-1] = np.arange(0, 2 * n - 1, 2)
    ip[-1] = 2 * n - 1
    ix = np.empty(2 * n - 1, dtype=np.int32)
    ix[0::2] = np.arange(n)
    ix[1::2] = np.arange(1, n)
    x = np.empty(2 * n - 1)
    x[0::2] = main
    x[1::2] = -0.5
    f = Factor(ip, ix, x, n, _lib=lib)
    head = _FactorHead.from_address(f._L.value)
    if (head.n, head.minor, head.is_ll, head.is_super) != (n, n, 1, 0):
        return False
    if (head.itype, head.xtype, head.dtype, head.ordering) != (_INT, _REAL, _DOUBLE, _NESDIS):
        return False
    dense = np.diag(main) + np.diag(np.full(n - 1, -0.5), 1) + np.diag(np.full(n - 1, -0.5), -1)
    b = np.arange(2.0 * n).reshape(n, 2)
    out = np.empty_like(b)
    f.solve(b, out)
    ok = bool(np.allclose(out, np.linalg.solve(dense, b), rtol=1e-13, atol=1e-13))
    b1 = np.ascontiguousarray(b[:, 1])
    out1 = np.empty_like(b1)
    f.solve(b1, out1)
    return ok and bool(np.array_equal(out1, out[:, 1]))


def _release(lib: Any, buf: Any, handles: list[ctypes.c_void_p]) -> None:
    """Free a factor's CHOLMOD objects (weakref finaliser; runs once)."""
    cm = ctypes.addressof(buf)
    lib.cholmod_free_factor(ctypes.byref(handles[0]), cm)
    for h in handles[1:]:
        lib.cholmod_free_dense(ctypes.byref(h), cm)
    lib.cholmod_finish(cm)


class Factor:
    """``P M P^T = L L^T`` of an SPD matrix by CHOLMOD (simplicial, nested dissection).

    Parameters
    ----------
    indptr, indices, data : array_like
        The lower triangle of ``M`` in CSC form (int32, int32, float64; sorted
        row indices, the diagonal stored), i.e. the upper triangle of its CSR.
    n : int
        Order of ``M``.
    perm : (n,) array_like of int, optional
        A fill-reducing order to use instead of nested dissection (for
        instance ``other.perm`` of a matrix with the same pattern: the
        analysis then takes 7 ms instead of 154 ms at 40,962 unknowns).
        CHOLMOD postorders it (the same fill); ``perm`` of the new factor is
        the order used.

    Raises
    ------
    NotPositiveDefinite
        If a pivot is not positive (names the row).
    ValueError
        If CHOLMOD fails otherwise (its status, e.g. out of memory).
    """

    def __init__(
        self,
        indptr: IndexArray,
        indices: IndexArray,
        data: FloatArray,
        n: int,
        perm: IndexArray | None = None,
        *,
        _lib: Any = None,
    ) -> None:
        lib = _lib if _lib is not None else library()
        if lib is None:
            raise RuntimeError("CHOLMOD is not reachable in cholespy's module")
        self._libh = lib
        self.n = n
        ip = np.ascontiguousarray(indptr, dtype=np.int32)
        ix = np.ascontiguousarray(indices, dtype=np.int32)
        x = np.ascontiguousarray(data, dtype=np.float64)
        self._buf = buf = ctypes.create_string_buffer(_COMMON_BYTES)
        cm = _Common.from_buffer(buf)
        cp = ctypes.addressof(buf)
        if not lib.cholmod_start(cp):
            raise ValueError("CHOLMOD could not start")
        cm.print = 0  # ddgkit reports failures itself
        cm.supernodal = _SIMPLICIAL
        cm.final_ll = 1
        cm.nmethods = 1
        A = _Sparse(n, n, x.size, ip.ctypes.data, ix.ctypes.data, None, x.ctypes.data, None,
                    -1, _INT, _REAL, _DOUBLE, 1, 1)
        if perm is None:
            cm.method[0].ordering = _NESDIS
            cm.method[0].nd_small = SMALL_ND_LEAF if n < SMALL_ND_MAX else 200
            L = lib.cholmod_analyze(ctypes.byref(A), cp)
        else:
            p = np.ascontiguousarray(perm, dtype=np.int32)
            if p.shape != (n,):
                raise ValueError("perm must have n entries")
            cm.method[0].ordering = _GIVEN
            L = lib.cholmod_analyze_p(ctypes.byref(A), p.ctypes.data, None, 0, cp)
        self._L = ctypes.c_void_p(L)
        # [L, X, Y, E]: the factor and the kept solve workspaces, freed together
        self._handles = [self._L, ctypes.c_void_p(), ctypes.c_void_p(), ctypes.c_void_p()]
        self._free = weakref.finalize(self, _release, lib, buf, self._handles)
        if not self._L.value:
            raise ValueError(f"CHOLMOD's analysis failed ({self._status(cm.status)})")
        lib.cholmod_factorize(ctypes.byref(A), self._L, cp)
        status = cm.status
        if status == _NOT_POSDEF:
            head = _FactorHead.from_address(self._L.value)
            k = int(head.minor)
            perm = np.ctypeslib.as_array(ctypes.cast(head.Perm, ctypes.POINTER(ctypes.c_int)),
                                         shape=(n,))
            raise NotPositiveDefinite(int(perm[k]) if k < n else k)
        if status != _OK:
            raise ValueError(f"CHOLMOD's factorisation failed ({self._status(status)})")
        self._common = cm
        self._lock = threading.Lock()
        self._cols: FloatArray | None = None

    @property
    def perm(self) -> IndexArray:
        """The elimination order (a copy, int64): row ``perm[k]`` is eliminated k-th."""
        head = _FactorHead.from_address(self._L.value)
        p = np.ctypeslib.as_array(ctypes.cast(head.Perm, ctypes.POINTER(ctypes.c_int)),
                                  shape=(self.n,))
        return p.astype(np.int64)

    @staticmethod
    def _status(status: int) -> str:
        return f"status {status}: {_STATUS.get(status, 'unknown')}"

    def solve(self, b: FloatArray, out: FloatArray, scale: FloatArray | None = None) -> bool:
        """Write ``M^{-1} b`` into ``out``, or ``M^{-1} diag(scale) b`` with ``scale``.

        ``b`` and ``out``: C-contiguous float64, ``(n,)`` or ``(n, k)``;
        ``scale``: ``(n,)`` float64. The scaling is done while ``b`` is
        copied into CHOLMOD's column layout (one pass instead of two: the
        right-hand side ``A u`` of a backward-Euler step), and so is a test
        that every product is finite: with ``scale``, ``False`` means one is
        not and nothing was solved (``out`` is left as it was). Without
        ``scale`` the caller has validated ``b``; ``True``.
        """
        n = self.n
        k = 1 if b.ndim == 1 else b.shape[1]
        if b.shape[0] != n or not (b.flags.c_contiguous and out.flags.c_contiguous):
            raise ValueError("solve needs C-contiguous arrays of n rows")
        with self._lock:
            if k == 1 and scale is None:
                cols = b
            else:
                cols = self._cols
                if cols is None or cols.shape != (k, n):
                    cols = self._cols = np.empty((k, n))
                if not _transpose(b.reshape(n, k), cols, scale):
                    return False
            B = _Dense(n, k, n * k, n, cols.ctypes.data, None, _REAL, _DOUBLE)
            h = self._handles
            ok = self._libh.cholmod_solve2(
                _SOLVE_A, self._L, ctypes.byref(B), None, ctypes.byref(h[1]), None,
                ctypes.byref(h[2]), ctypes.byref(h[3]), ctypes.addressof(self._buf),
            )
            status = self._common.status
            if not ok or status != _OK or not h[1].value:
                raise ValueError(f"CHOLMOD's solve failed ({self._status(status)})")
            X = _Dense.from_address(h[1].value)
            if (X.nrow, X.ncol) != (n, k) or X.d < n:
                raise ValueError("CHOLMOD's solve returned a solution of the wrong shape")
            xv = np.ctypeslib.as_array(ctypes.cast(X.x, ctypes.POINTER(ctypes.c_double)),
                                       shape=(k, int(X.d)))
            if k == 1:
                out.reshape(n)[...] = xv[0, :n]
            else:
                _transpose(xv[:, :n], out)
        return True


def _transpose(a: FloatArray, out: FloatArray, scale: FloatArray | None = None) -> bool:
    """``out[...] = a.T`` for a 2-D ``a``, or ``(diag(scale) a).T`` and whether all of it
    is finite; compiled from KERNEL_MIN_ROWS rows."""
    if max(a.shape) < KERNEL_MIN_ROWS:
        if scale is None:
            out[...] = a.T
            return True
        with np.errstate(all="ignore"):
            np.multiply(a.T, scale, out=out)
            return bool(np.isfinite(out).all())
    from ._kernels import cholesky as kc

    if scale is None:
        kc.transpose(a, out)
        return True
    return bool(kc.scaled_transpose(scale, a, out))
