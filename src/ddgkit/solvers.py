r"""Sparse symmetric positive-definite solvers: factorise once, solve many times.

Every ddgkit method whose cost is a linear solve (implicit smoothing, heat
diffusion, fairing, shift-invert eigensolves, the heat method) builds one of
these objects in its constructor and reuses the factorisation for every
query (STYLE.md 4.2 b and 4.6).

Backends
--------
``"superlu"``
    :func:`scipy.sparse.linalg.splu` with ``permc_spec="MMD_AT_PLUS_A"``,
    ``diag_pivot_thresh=0`` and ``SymmetricMode=True``: a symmetric
    minimum-degree ordering and diagonal pivots, i.e. an ``L D L^T``-like
    factorisation of an SPD matrix. Always available.
``"cholmod"``
    A simplicial ``L L^T`` factorisation by the CHOLMOD the ``cholespy`` wheel
    bundles (nested-dissection ordering, the fastest triangular solves here).
    ddgkit calls that CHOLMOD's functions directly
    (:mod:`ddgkit._cholmod_direct`), with cholespy's settings except the
    nested-dissection leaf size, 2,000 instead of 200 below 100,000
    unknowns: at 49,971 unknowns the factorisation then takes about 260 ms
    instead of cholespy's 363-423 ms, for 2.5 % more factor entries and a
    solve about 1.5 % slower.
    Where that library fails its checks, cholespy's own interface is used.
    Measured on this machine (icosphere, 40,962 unknowns, ``A + 1e-3 W``):
    factorisation 0.33 s against 1.9 s for SuperLU and a 3-column solve 6 ms
    against 33 ms; the two solutions agree to 3e-15 relative.
``"cvxopt"``
    CHOLMOD again, through the ``cvxopt`` wheel: an approximate-minimum-degree
    ordering computed once (and reusable for every matrix of the same pattern,
    see ``ordering``), then a supernodal numeric factorisation. It factorises
    3-4 times faster than ``"cholmod"``. From 10,000 unknowns on ddgkit solves
    with that factor itself, read in place (:mod:`ddgkit._cholmod_factor`:
    cvxopt's own solve takes the columns one at a time through small BLAS
    calls), on two threads from 20,000 unknowns; below, cvxopt solves.
    Measured, cotan ``A + h^2 W`` at 49,971 / 248,324 unknowns (medians,
    interleaved in one process): factorisation 0.10 / 0.59 s against 0.36 /
    1.8 s for ``"cholmod"``; one column 3.2 / 17 ms against 3.7 / 19 ms
    (cvxopt's own solve 5.5 / 34 ms), three columns 5.3 / 26 ms against 5.1 /
    28 ms, a heat source (one non-zero: only its elimination-tree path in
    the forward solve) 2.3 / 11 ms against 3.5 / 20 ms. It is the right
    choice when each factorisation serves a few solves: ddgkit's one-off
    functions, loops that rebuild the matrix every step and the heat-method
    solver take it under ``"auto"``; the other solver objects, built to be
    reused, keep ``"cholmod"``.
``"auto"`` (default)
    ``"cholmod"`` when ``cholespy`` imports, otherwise ``"superlu"`` (and, in
    the few-solve places just named, ``"cvxopt"`` first when it imports).

Singular and indefinite matrices are detected: SuperLU's pivots (the
diagonal of ``U``) must all be positive and not negligible against the
largest; CHOLMOD refuses a non-positive pivot itself, and a singular matrix
it accepts is caught by a probe solve (a large residual, or a solution that
grows by more than 1.35e14 = 0.03 / eps in the Jacobi-scaled system
``D^(-1/2) M D^(-1/2)``, ``D`` the diagonal of ``M``: a condition number far
beyond the SPD systems ddgkit builds at 200k vertices; scaled, so that a few
huge rows, such as a mollified sliver's in a bilaplacian, are not taken for
singularity). Either way a
:class:`~ddgkit.errors.DDGError` explains what happened.

cvxopt keeps one CHOLMOD workspace and one options dictionary per
process: ddgkit serialises its calls into it with a lock and restores the
options afterwards, so concurrent threads and the caller's own cvxopt code
are safe.

CHOLMOD also prints its own "not positive definite" warning on the C-level
standard output. ddgkit redirects the C-level stdout and stderr (file
descriptors 1 and 2) to a temporary file while CHOLMOD factorises, drops
CHOLMOD's warning lines and writes anything else back afterwards, so the
:class:`~ddgkit.errors.DDGError` is the only report. Output that another
thread writes to those descriptors during a factorisation is delayed, not
lost.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib.util
import os
import sys
import tempfile
import threading
from collections.abc import Iterator
from typing import Any, Literal

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from scipy.sparse.csgraph import connected_components

from . import _cholmod_direct as _cd
from . import _cholmod_factor as _cf
from ._typing import ArrayLike, BoolArray, FloatArray, IndexArray
from ._validate import as_indices, as_option, as_vertex_values
from .errors import DDGError, ParameterError

__all__ = [
    "SPDSolver",
    "DirichletSPDSolver",
    "cholmod_available",
    "Backend",
    "NullSpace",
]

Backend = Literal["auto", "superlu", "cholmod", "cvxopt"]
NullSpace = Literal["none", "constant"]
_BACKENDS = ("auto", "superlu", "cholmod", "cvxopt")
_NULLSPACES = ("none", "constant")

#: a pivot below this fraction of the largest pivot counts as zero
_PIVOT_RTOL = 1e3 * np.finfo(np.float64).eps
#: relative residual above which a factorisation is declared singular (probe)
_PROBE_RTOL = 1e-6
#: growth max|D^(1/2) x| / max|D^(-1/2) b| of the probe solve (its Jacobi-scaled system)
#: above which the matrix counts as singular: a singular matrix CHOLMOD factorises
#: (pivot = rounding) grows by about
#: 1 / (c eps) with c of order 1-10 (5e14 to 3e16 measured); the SPD systems ddgkit builds
#: stay below (shift-invert 1e6-1e9; the worst, a bilaplacian pinned at only 3 of 200k
#: vertices, 4e11, growing about as n^3)
_GROWTH_MAX = 0.03 / np.finfo(np.float64).eps


def cholmod_available() -> bool:
    """Whether the optional CHOLMOD backend (the ``cholespy`` package) imports.

    Returns
    -------
    bool
        ``True`` when ``backend="cholmod"`` (and ``"auto"`` choosing it) works.

    Examples
    --------
    >>> isinstance(cholmod_available(), bool)
    True
    """
    return importlib.util.find_spec("cholespy") is not None


def _cvxopt_available() -> bool:
    """Whether cvxopt (and its CHOLMOD module) imports; tried once per process."""
    global _CVXOPT_OK
    if _CVXOPT_OK is None:
        try:
            import cvxopt.amd  # noqa: F401
            import cvxopt.cholmod  # noqa: F401

            _CVXOPT_OK = True
        except Exception:  # ImportError, or a broken binary wheel
            _CVXOPT_OK = False
    return _CVXOPT_OK


_CVXOPT_OK: bool | None = None
#: cvxopt's CHOLMOD has one workspace (cholmod_common) and one options dict per process
_CVXOPT_LOCK = threading.Lock()


@contextlib.contextmanager
def _cvxopt_cholmod(postorder: bool = True) -> Iterator[Any]:
    """cvxopt.cholmod with ddgkit's options, under the lock; the caller's options return after."""
    import cvxopt.cholmod as cm

    with _CVXOPT_LOCK:
        saved = dict(cm.options)
        cm.options.clear()
        # supernodal always; exactly the ordering given (ddgkit computes it); postorder
        # the elimination tree (slightly faster solves) unless a failing row is wanted
        cm.options.update(supernodal=2, nmethods=1, postorder=postorder)
        try:
            yield cm
        finally:
            cm.options.clear()
            cm.options.update(saved)


def _flush_c_stdio() -> None:
    """Flush every C ``FILE*`` stream of the process (best effort)."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # pragma: no cover - no libc symbol table
        pass


@contextlib.contextmanager
def _quiet_cholmod() -> Iterator[None]:
    """Swallow CHOLMOD's C-level warnings printed during the block (see module notes).

    File descriptors 1 and 2 point at a temporary file inside the block;
    afterwards every line that does not start with ``CHOLMOD`` is written
    back to the descriptor it would have gone to (both go to one file, so
    the rest is written to fd 2, the usual home of diagnostics).
    """
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    _flush_c_stdio()
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # pragma: no cover - no standard descriptors at all
        yield
        return
    with tempfile.TemporaryFile() as tmp:
        try:
            os.dup2(tmp.fileno(), 1)
            os.dup2(tmp.fileno(), 2)
            yield
        finally:
            _flush_c_stdio()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in saved:
                os.close(fd)
            tmp.seek(0)
            text = tmp.read()
            rest = b"".join(
                line for line in text.splitlines(keepends=True) if not line.startswith(b"CHOLMOD")
            )
            if rest:
                with contextlib.suppress(OSError):
                    os.write(2, rest)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.flags.writeable = False
    return a


def _as_square_symmetric(M: Any, name: str, symmetry_rtol: float) -> sp.csr_array:
    """Validate a sparse (or dense) square symmetric finite matrix -> csr_array."""
    if sp.issparse(M):
        S = sp.csr_array(M, dtype=np.float64)
    else:
        try:
            a = np.asarray(M, dtype=np.float64)
        except (TypeError, ValueError):
            raise ParameterError(
                f"`{name}` must be a square sparse or dense matrix of numbers", parameter=name
            ) from None
        if a.ndim != 2:
            raise ParameterError(
                f"`{name}` must be a 2-D square matrix, got shape {a.shape}", parameter=name
            )
        S = sp.csr_array(a)
    if S.ndim != 2 or S.shape[0] != S.shape[1]:
        raise ParameterError(f"`{name}` must be square, got shape {S.shape}", parameter=name)
    if S.shape[0] == 0:
        raise ParameterError(f"`{name}` is empty (0 x 0)", parameter=name)
    S.sum_duplicates()
    if not np.isfinite(S.data).all():
        r = int(np.repeat(np.arange(S.shape[0]), np.diff(S.indptr))[~np.isfinite(S.data)][0])
        raise ParameterError(f"`{name}` row {r} holds a non-finite entry", parameter=name, index=r)
    if S.nnz and np.isfinite(symmetry_rtol):  # an infinite tolerance skips the check
        big = float(abs(S).max())
        asym = S - S.T
        err = float(abs(asym).max()) if asym.nnz else 0.0
        if err > symmetry_rtol * big:
            raise ParameterError(
                f"`{name}` is not symmetric: max |M - M.T| = {err:.3g} is more than "
                f"{symmetry_rtol:g} x max |M| = {big:.3g}",
                parameter=name,
            )
    S.eliminate_zeros()
    S.sort_indices()
    return S


def _pattern_components(S: sp.csr_array) -> tuple[int, IndexArray, IndexArray]:
    """``(count, labels, first)``: the pieces of ``S``'s graph and each one's lowest index.

    ``S`` symmetric. Labels as ``connected_components(S, directed=False)``
    (pieces in the order of their lowest index), int64; a compiled union-find
    for large matrices, the same labels.
    """
    from . import _kernels

    n = S.shape[0]
    if _kernels.use_kernels(n):
        from ._kernels.topology import csr_components

        count, labels, first = csr_components(S.indptr, S.indices, n)
        return int(count), labels, first
    count, lab = connected_components(S, directed=False)
    labels = lab.astype(np.int64)
    first = np.full(count, n, dtype=np.int64)
    np.minimum.at(first, labels, np.arange(n, dtype=np.int64))
    return int(count), labels, first


def _pin_rows(S: sp.csr_array, pinned: IndexArray) -> sp.csr_array:
    """``S`` with the rows and columns of ``pinned`` replaced by those of the identity.

    ``S`` is canonical CSR (sorted, no duplicates); the result is too, with exact
    zeros dropped: the entries of ``D S D + P`` for the 0/1 diagonals ``D`` (kept)
    and ``P = I - D`` (pinned), without the two sparse products.
    """
    n = S.shape[0]
    pin = np.zeros(n, dtype=bool)
    pin[pinned] = True
    rows = np.repeat(np.arange(n, dtype=np.int64), np.diff(S.indptr))
    keep = ~(pin[rows] | pin[S.indices]) & (S.data != 0)
    kr = rows[keep]
    counts = np.bincount(kr, minlength=n)
    counts[pin] = 1  # a pinned row holds its unit diagonal only
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    nk = kr.size
    # kept entries keep their order; each moves up by the pinned rows above it
    dest = np.arange(nk, dtype=np.int64) + np.cumsum(pin)[kr]
    p = np.flatnonzero(pin)
    indices = np.empty(nk + p.size, dtype=S.indices.dtype)
    data = np.empty(nk + p.size)
    indices[dest] = S.indices[keep]
    data[dest] = S.data[keep]
    indices[indptr[p]] = p
    data[indptr[p]] = 1.0
    if indptr.max() <= np.iinfo(np.int32).max:
        indptr = indptr.astype(S.indptr.dtype)
    return sp.csr_array((data, indices, indptr), shape=(n, n))


def _upper_entries(M: sp.csr_array) -> tuple[IndexArray, BoolArray]:
    """``(rows, keep)``: the row of every stored entry of CSR ``M``, and which lie on or
    above the diagonal (the upper triangle; read as CSC, the lower one)."""
    rows = np.repeat(np.arange(M.shape[0], dtype=M.indices.dtype), np.diff(M.indptr))
    return rows, M.indices >= rows


def _upper_triangle(M: sp.csr_array) -> tuple[IndexArray, IndexArray, FloatArray]:
    """``(indptr, indices, data)`` (int32, int32, float64) of the upper triangle of CSR ``M``.

    ``M`` has sorted indices; read as CSC these arrays are its lower triangle.
    """
    n = M.shape[0]
    rows, keep = _upper_entries(M)
    ip = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(np.bincount(rows[keep], minlength=n), out=ip[1:])
    return ip, M.indices[keep].astype(np.int32), np.ascontiguousarray(M.data[keep])


def _pin_values(S: sp.csr_array, pinned: IndexArray) -> sp.csr_array | None:
    """:func:`_pin_rows` keeping the sparsity pattern: the entries leaving store zeros.

    The same matrix as ``_pin_rows(S, pinned)`` with ``S``'s index arrays
    (shared, not copied) and explicit zeros where that one drops entries. For a
    factorisation that reuses the conversion of a matrix with ``S``'s pattern
    (see ``like`` in :class:`_Factor`). ``None`` if a pinned row stores no
    diagonal entry (the pattern would have to change).
    """
    n = S.shape[0]
    pin = np.zeros(n, dtype=bool)
    pin[pinned] = True
    data = S.data.copy()
    data[pin[S.indices]] = 0.0  # the pinned columns
    counts = np.diff(S.indptr)[pinned]
    starts = S.indptr[pinned]
    rows = np.repeat(starts, counts) + (
        np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    )
    data[rows] = 0.0  # the pinned rows
    diag = rows[S.indices[rows] == np.repeat(pinned, counts)]
    if diag.size != pinned.size:
        return None
    data[diag] = 1.0
    K = sp.csr_array((data, S.indices, S.indptr), shape=(n, n), copy=False)
    K.has_sorted_indices = True
    return K


class _Factor:
    """A factorisation of an SPD matrix (internal; no validation).

    ``keep_pattern`` (cvxopt): keep the conversion of ``M`` to cvxopt's format,
    for a factorisation of another matrix with ``M``'s sparsity pattern to
    follow. ``like``: a factor kept so; if ``M`` has its pattern, only the
    values are converted (the matrix is copied and its values replaced), and
    the kept conversion is released.
    """

    def __init__(
        self,
        M: sp.csr_array,
        backend: str,
        ordering: IndexArray | None,
        probe: bool = True,
        *,
        like: _Factor | None = None,
        keep_pattern: bool = False,
    ) -> None:
        self.n = M.shape[0]
        self.backend = backend
        self.ordering: IndexArray | None = None
        self._pre = False
        self._pattern: tuple[Any, ...] | None = None
        if backend == "cholmod":
            # CHOLMOD reads only the lower triangle of a symmetric matrix. The upper
            # triangle of the (symmetric, canonical) CSR M is the lower triangle in
            # CSC form: cholespy then sorts and copies half the entries and skips its
            # CSR -> CSC transpose (10-15 % of the factorisation at 50k unknowns);
            # the factor is bitwise the same.
            ip, ix, data = _upper_triangle(M)
            if _cd.library() is not None:
                # the same CHOLMOD, called directly: a cheaper ordering for small
                # problems (see ddgkit._cholmod_direct)
                try:
                    self._chol = _cd.Factor(ip, ix, data, self.n, ordering)
                except _cd.NotPositiveDefinite as exc:
                    raise DDGError(
                        f"the matrix is not positive definite (CHOLMOD: {exc}); a singular "
                        "cotan Laplacian W needs nullspace='constant' or pinned vertices"
                    ) from None
                except ValueError as exc:
                    raise DDGError(f"CHOLMOD could not factorise the matrix: {exc}") from None
                self.ordering = self._chol.perm
                if probe:
                    self._probe(M)
                return
            from cholespy import CholeskySolverD, MatrixType

            try:
                with _quiet_cholmod():
                    self._chol = CholeskySolverD(self.n, ip, ix, data, MatrixType.CSC)
            except (ValueError, RuntimeError) as exc:
                raise DDGError(
                    f"the matrix is not positive definite (CHOLMOD: {exc}); a singular "
                    "cotan Laplacian W needs nullspace='constant' or pinned vertices"
                ) from None
            if probe:
                self._probe(M)
            return
        if backend == "cvxopt":
            self._cvxopt_factor(M, ordering, like, keep_pattern)
            if probe:
                self._probe(M)
            return
        if ordering is None:
            Mc = M.tocsc()
            spec = "MMD_AT_PLUS_A"
        else:
            Mc = M[ordering][:, ordering].tocsc()
            spec = "NATURAL"
        try:
            lu = sla.splu(
                Mc,
                permc_spec=spec,
                diag_pivot_thresh=0.0,
                options={"SymmetricMode": True},
            )
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise DDGError(
                f"the matrix is singular ({exc}); a cotan Laplacian W on a closed mesh "
                "needs nullspace='constant' or pinned vertices"
            ) from None
        d = lu.U.diagonal()
        big = float(np.max(np.abs(d)))
        # pivot position of each row of Mc is perm_c[row]
        piv = d[lu.perm_c]
        bad = (piv <= _PIVOT_RTOL * big) | ~np.isfinite(piv)
        if bad.any() or not np.array_equal(lu.perm_r, lu.perm_c):
            k = int(np.flatnonzero(bad)[0]) if bad.any() else 0
            r = int(ordering[k]) if ordering is not None else k
            kind = "indefinite" if (piv < -_PIVOT_RTOL * big).any() else "singular"
            raise DDGError(
                f"the matrix is {kind}: the pivot of row {r} is {float(piv[k]):.3g} against "
                f"a largest pivot of {big:.3g}; an SPD matrix is needed (a cotan Laplacian "
                "W on a closed mesh needs nullspace='constant' or pinned vertices)",
                index=r,
            )
        self._lu = lu
        if ordering is None:
            order = np.empty(self.n, dtype=np.int64)
            order[lu.perm_c] = np.arange(self.n)
            self.ordering = order
        else:
            self.ordering = np.asarray(ordering, dtype=np.int64)
        self._pre = ordering is not None

    def _cvxopt_factor(
        self,
        M: sp.csr_array,
        ordering: IndexArray | None,
        like: _Factor | None,
        keep_pattern: bool,
    ) -> None:
        import cvxopt
        import cvxopt.amd

        n = self.n
        kept = like._pattern if like is not None else None
        if kept is not None:
            like._pattern = None  # handed over once
        if (
            kept is not None
            and kept[0].shape == M.indptr.shape
            and kept[1].shape == M.indices.shape
            and np.array_equal(kept[0], M.indptr)
            and np.array_equal(kept[1], M.indices)
        ):
            # the same pattern: copy the converted matrix, replace its values (stored
            # column by column of the lower triangle = row by row of the upper one)
            keep, X = kept[2], +kept[3]
            X.V = cvxopt.matrix(np.ascontiguousarray(M.data[keep]))
        else:
            kept = None  # another pattern: nothing to share
            # the upper triangle of CSR M is the lower triangle, column by column
            rows, keep = _upper_entries(M)
            X = cvxopt.spmatrix(
                cvxopt.matrix(np.ascontiguousarray(M.data[keep])),
                cvxopt.matrix(M.indices[keep].astype(np.int64)),
                cvxopt.matrix(rows[keep].astype(np.int64)),
                (n, n),
            )
        if keep_pattern:
            self._pattern = (M.indptr, M.indices, keep, X)
        if kept is not None and self._refactor(X, ordering, like):
            return
        if ordering is None:
            p = cvxopt.amd.order(X, uplo="L")
            order = np.array(p, dtype=np.int64).ravel()
        else:
            order = np.asarray(ordering, dtype=np.int64)
            p = cvxopt.matrix(order)
        try:
            with _cvxopt_cholmod() as cm, _quiet_cholmod():
                Fs = cm.symbolic(X, p=p, uplo="L")
                cm.numeric(X, Fs)
        except ArithmeticError as exc:  # CHOLMOD: a non-positive pivot
            msg, row = self._cvxopt_failure(X, p, order, exc)
            raise DDGError(msg, index=row) from None
        self._cvx = Fs
        self._sn: Any = None  # ddgkit's in-place view of the factor, made at the first solve
        self.ordering = order

    def _refactor(self, X: Any, ordering: IndexArray | None, like: _Factor | None) -> bool:
        """Factorise ``X`` (``like``'s pattern and ordering) in ``like``'s symbolic factor.

        cvxopt cannot copy a symbolic factorisation, but CHOLMOD refactorises a
        factor in place. Where ddgkit solves with ``like``'s factor itself (its
        in-place view), that view takes its own copy of the values, and the
        factor's memory then holds ``X``'s factorisation: one symbolic analysis
        for the two matrices, and no new factor memory (49,971 unknowns: the
        analysis 22 ms and a fresh factorisation's page faults, 17 ms, against a
        3 ms copy). ``False`` (nothing done) where that does not apply.
        """
        if like is None or like._cvx is None or ordering is None or like.ordering is None:
            return False
        if not np.array_equal(ordering, like.ordering):
            return False
        sn = like._view()
        if not sn:
            return False  # like still needs cvxopt's solve, hence its values
        Fs = like._cvx
        sn.own_values()
        like._cvx = None  # its values are about to be replaced: only its view solves now
        try:
            with _cvxopt_cholmod() as cm, _quiet_cholmod():
                cm.numeric(X, Fs)
        except ArithmeticError as exc:  # CHOLMOD: a non-positive pivot
            import cvxopt

            msg, row = self._cvxopt_failure(X, cvxopt.matrix(ordering), ordering, exc)
            raise DDGError(msg, index=row) from None
        self._cvx = Fs
        self._sn = sn.refactorised() or None  # the checked pattern is shared (else read anew)
        self.ordering = ordering
        return True

    def _view(self) -> Any:
        """The in-place view of the cvxopt factor (made once), or ``False``.

        Always set once ``_cvx`` is released (see :meth:`_refactor`).
        """
        if self._sn is None:
            self._sn = False
            if self.n >= _cf.MIN_UNKNOWNS:
                self._sn = _cf.SupernodalFactor.read(self._cvx, self.n) or False
        return self._sn

    @staticmethod
    def _cvxopt_failure(
        X: Any, p: Any, order: IndexArray, exc: ArithmeticError
    ) -> tuple[str, int | None]:
        """Message and row of the failed pivot (found again without postordering)."""
        k = None
        try:
            with _cvxopt_cholmod(postorder=False) as cm, _quiet_cholmod():
                Fs = cm.symbolic(X, p=p, uplo="L")
                cm.numeric(X, Fs)
        except ArithmeticError as again:  # its argument: columns factorised before the failure
            k = int(again.args[0]) if again.args and str(again.args[0]).isdigit() else None
        if k is None or not 0 <= k < order.size:
            return (
                f"the matrix is not positive definite (CHOLMOD: {exc}); a singular cotan "
                "Laplacian W needs nullspace='constant' or pinned vertices"
            ), None
        r = int(order[k])
        return (
            f"the matrix is not positive definite: CHOLMOD met a non-positive pivot at row "
            f"{r}; an SPD matrix is needed (a cotan Laplacian W on a closed mesh needs "
            "nullspace='constant' or pinned vertices)"
        ), r

    def _probe(self, M: sp.csr_array) -> None:
        rng = np.random.default_rng(0)
        # b = D^(1/2) z for the diagonal D of M: then D^(1/2) x solves the Jacobi-scaled
        # system (unit diagonal) for z, whose growth is measured below
        sd = np.sqrt(np.maximum(M.diagonal(), np.finfo(np.float64).tiny))
        z = rng.standard_normal(self.n)
        b = sd * z
        x = self.solve(b)
        r = M @ x - b
        mmax = float(np.abs(M.data).max()) if M.nnz else 0.0  # abs(M).max() without a copy
        xmax, bmax = float(np.abs(x).max()), float(np.abs(b).max())
        scale = mmax * xmax + bmax
        if not np.isfinite(x).all() or float(np.abs(r).max()) > _PROBE_RTOL * scale:
            raise DDGError(
                "the matrix is singular (CHOLMOD factorised it but a test solve has relative "
                f"residual {float(np.abs(r).max()) / scale:.2g}); a cotan Laplacian W on a "
                "closed mesh needs nullspace='constant' or pinned vertices"
            )
        # A backward-stable factorisation of a singular matrix passes the residual
        # test: its solution explodes instead. max|D^(1/2) x| / max|z| estimates the
        # condition number of the Jacobi-scaled matrix D^(-1/2) M D^(-1/2) from below
        # (its largest entry is its unit diagonal; see _GROWTH_MAX). Scaled, so that a
        # few huge rows (a mollified sliver's cotangents, squared in a bilaplacian) do
        # not count as singularity: van der Sluis, the Jacobi scaling is within a
        # factor n of the best diagonal scaling.
        growth = float(np.abs(sd * x).max()) / float(np.abs(z).max())
        if growth > _GROWTH_MAX:
            raise DDGError(
                "the matrix is singular (CHOLMOD factorised it but a test solve grows by "
                f"{growth:.2g}, a condition number beyond {_GROWTH_MAX:.2g}); a cotan "
                "Laplacian W on a closed mesh needs nullspace='constant' or pinned vertices"
            )

    def solve(self, b: FloatArray) -> FloatArray:
        if self.backend == "cholmod":
            bb = np.ascontiguousarray(b, dtype=np.float64)
            x = np.empty_like(bb)  # both factor types write every entry
            self._chol.solve(bb, x)
            return x
        if self.backend == "cvxopt":
            sn = self._view()
            if sn:
                return sn.solve(b)
            import cvxopt

            B = cvxopt.matrix(np.asfortranarray(np.reshape(b, (self.n, -1)), dtype=np.float64))
            with _cvxopt_cholmod() as cm:
                cm.solve(self._cvx, B)
            return np.array(B, dtype=np.float64, order="C").reshape(b.shape)
        if self._pre:
            q = self.ordering
            x = np.empty_like(b)
            x[q] = self._lu.solve(np.ascontiguousarray(b[q]))
            return x
        return self._lu.solve(np.ascontiguousarray(b))


#: up to this many solves per factorisation the one-off functions take cvxopt (measured
#: 2026-12-21, cotan A + h^2 W with ddgkit's own solves on cvxopt's factor: break-even
#: about 100 three-column or 200 one-column solves at 50k unknowns, 175 and 700 at 250k)
_FEW_SOLVES = 100


def _resolve_backend(backend: str, few_solves: bool = False) -> str:
    """The backend to use; ``few_solves``: each factorisation serves only a few solves."""
    as_option(backend, _BACKENDS, "backend")
    if backend == "auto":
        if few_solves and _cvxopt_available():
            return "cvxopt"
        return "cholmod" if cholmod_available() else "superlu"
    if backend == "cvxopt" and not _cvxopt_available():
        raise ParameterError(
            "backend='cvxopt' needs the package cvxopt (pip install cvxopt); use "
            "backend='cholmod', 'superlu' or 'auto'",
            parameter="backend",
        )
    if backend == "cholmod" and not cholmod_available():
        raise ParameterError(
            "backend='cholmod' needs the optional package cholespy (pip install cholespy); "
            "use backend='superlu' or 'auto'",
            parameter="backend",
        )
    return backend


def _as_ordering(ordering: ArrayLike | None, n: int) -> IndexArray | None:
    if ordering is None:
        return None
    q = np.asarray(ordering)
    if q.ndim != 1 or q.shape[0] != n or q.dtype.kind not in "iu":
        raise ParameterError(
            f"`ordering` must be a permutation of range({n}) (1-D integers)", parameter="ordering"
        )
    seen = np.zeros(n, dtype=bool)
    ok = (q >= 0) & (q < n)
    if ok.all():
        seen[q] = True
    if not ok.all() or not seen.all():
        raise ParameterError(f"`ordering` is not a permutation of range({n})", parameter="ordering")
    return q.astype(np.int64)


class SPDSolver:
    r"""Factorisation of a sparse symmetric positive-(semi)definite matrix, reused.

    Solves :math:`M x = b` for any number of right-hand sides after one
    factorisation. With ``nullspace="constant"`` it also solves the
    singular systems of a Laplacian whose null space is spanned by the
    constants on each connected component (the cotan ``W`` of a closed
    mesh): it returns the solution of

    .. math:: M x = b - \Pi b, \qquad \textstyle\sum_{i \in C} w_i x_i = 0
              \ \text{for every component } C,

    where :math:`\Pi b` removes from ``b`` its mean on each component (the
    part no ``x`` can produce) and ``w`` are the ``weights`` (default all 1).

    Parameters
    ----------
    M : (n, n) sparse matrix or array_like of float
        Symmetric; positive definite, or positive semi-definite with exactly
        the component-wise constants as null space when
        ``nullspace="constant"``.
    nullspace : {"none", "constant"}
        ``"constant"`` pins one vertex (the lowest index) of every connected
        component of ``M``'s sparsity graph to zero, factorises the reduced
        SPD matrix, projects ``b`` onto the range of ``M`` and shifts the
        solution to zero weighted mean per component.
    weights : (n,) array_like of float, optional
        Positive weights of that mean (``nullspace="constant"`` only), e.g.
        ``vertex_areas`` for a zero mean integral.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation library (see the module notes). ``"auto"`` takes
        CHOLMOD through ``cholespy`` when it imports (a solver object is
        built to be reused, and its solves are the fastest).
    ordering : (n,) array_like of int, optional
        A fill-reducing elimination order to reuse (for instance
        ``other.ordering`` of a solver of a matrix with the same sparsity
        pattern). SuperLU factorises the symmetrically permuted matrix in the
        natural order, which skips its minimum-degree analysis; cvxopt's
        CHOLMOD takes it as its ordering, which skips the AMD analysis (about
        a third of its factorisation); ``"cholmod"`` takes it instead of its
        nested dissection, which skips nearly all of its analysis (icosphere,
        40,962 unknowns: 7 ms instead of 154 ms, the numeric part 160 ms).
        With cholespy's own interface (the fallback of ``"cholmod"``) it is
        ignored.
    symmetry_rtol : float
        ``M`` is refused when ``max |M - M.T| > symmetry_rtol * max |M|``.

    Attributes
    ----------
    M : (n, n) scipy.sparse.csr_array
        The validated matrix (read-only data).
    n : int
        Number of unknowns.
    backend : str
        ``"superlu"``, ``"cholmod"`` or ``"cvxopt"``, the backend actually used.
    nullspace : str
        ``"none"`` or ``"constant"``.
    ordering : (n,) numpy.ndarray of int64 or None
        The fill-reducing order used (row ``ordering[k]`` is eliminated
        ``k``-th; CHOLMOD may reorder within it by its elimination tree);
        ``None`` with ``"cholmod"`` through cholespy's own interface.
    components : (n,) numpy.ndarray of int64 or None
        Component label of each unknown (``nullspace="constant"``).
    pinned : (c,) numpy.ndarray of int64 or None
        The vertex pinned in each component (``nullspace="constant"``).

    Raises
    ------
    ParameterError
        If ``M`` is not square, not finite, or not symmetric; on an unknown
        option; if ``nullspace="constant"`` but ``M``'s rows do not sum to
        zero; or if ``ordering`` is not a permutation.
    DDGError
        If the factorisation meets a zero or negative pivot (``M`` singular
        or indefinite); the message suggests the remedy.

    See Also
    --------
    DirichletSPDSolver : The same with some unknowns prescribed.

    Notes
    -----
    Symbolic reuse: what can be reused between two matrices of one pattern
    (the heat method's ``A + tW`` and ``W``, or the matrices of a flow
    rebuilt every step) is the fill-reducing ordering, passed as
    ``ordering=``. SuperLU (no separate symbolic phase): measured on
    icospheres (shared 2-core machine, so +-30 %), no gain at 2,562 and
    10,242 unknowns; at 40,962 factorising ``W`` took 3.6 s instead of 5.8 s
    (another run: 2.2 s instead of 3.2 s). cvxopt: at 49,971 unknowns the
    AMD ordering is 20 of its 67 ms, the symbolic analysis with a given
    ordering 14 ms and the numeric factorisation 27 ms. ``"cholmod"`` (icosphere,
    40,962 unknowns): the nested-dissection analysis 154 ms, the analysis
    with a given ordering 7 ms, the numeric factorisation 160 ms.

    Cost of the safety check: reading SuperLU's pivots (``U.diagonal()``)
    adds about 10 % to a factorisation; with CHOLMOD one probe solve is
    added (1-2 %). Both are a small price for never returning a wrong answer
    from a singular or indefinite matrix. CHOLMOD is handed the lower
    triangle only, in CSC form (the factor is bitwise the same, the copy
    into CHOLMOD about 10 % cheaper).

    Choice of backend (measured on this machine, ``A + dt W`` of real
    meshes, two busy cores): at 49,971 unknowns SuperLU factorises faster
    (0.20-0.23 s against 0.30-0.33 s) but solves 3 columns in 10 ms against
    4.5-6 ms; at 248,324 unknowns CHOLMOD is faster at both (1.85 s against
    2.2 s, 43 ms against 94 ms). ``"auto"`` therefore keeps CHOLMOD at every
    size: a solver exists to be reused, and from about 15 solves on CHOLMOD
    is ahead even at 50k unknowns. ``"cvxopt"`` factorises 4-5 times faster
    than ``"cholmod"`` but loses 1.8 ms per one-column solve at 50k
    unknowns: it is ahead below about 130 one-column (25 three-column)
    solves per factorisation, which is where ddgkit's one-off functions
    use it (module notes).

    Examples
    --------
    >>> import numpy as np
    >>> import scipy.sparse as sp
    >>> M = sp.csr_array(np.array([[4.0, 1.0], [1.0, 3.0]]))
    >>> solver = SPDSolver(M)
    >>> np.round(solver.solve(np.array([1.0, 2.0])), 12).tolist()
    [0.090909090909, 0.636363636364]

    The Laplacian of a path on three vertices is singular; its solution is
    defined up to a constant and returned with zero mean:

    >>> L = sp.csr_array(np.array([[1.0, -1, 0], [-1, 2, -1], [0, -1, 1]]))
    >>> x = SPDSolver(L, nullspace="constant").solve(np.array([1.0, 0, -1]))
    >>> np.round(x, 12).tolist()
    [1.0, 0.0, -1.0]
    """

    def __init__(
        self,
        M: Any,
        *,
        nullspace: NullSpace = "none",
        weights: ArrayLike | None = None,
        backend: Backend = "auto",
        ordering: ArrayLike | None = None,
        symmetry_rtol: float = 1e-10,
    ) -> None:
        as_option(nullspace, _NULLSPACES, "nullspace")
        used = _resolve_backend(backend)
        S = _as_square_symmetric(M, "M", symmetry_rtol)
        q = _as_ordering(ordering, S.shape[0])
        self._setup(S, nullspace, weights, used, q, probe=True)

    @classmethod
    def _trusted(
        cls,
        K: sp.csr_array,
        *,
        backend: Backend = "auto",
        ordering: ArrayLike | None = None,
        probe: bool,
        nullspace: NullSpace = "none",
        like: SPDSolver | None = None,
        keep_pattern: bool = False,
    ) -> SPDSolver:
        """Solver of a matrix ddgkit assembled itself (internal; no symmetry check).

        ``K`` must be a finite, exactly symmetric CSR matrix that is positive
        definite by construction (``A + dt W``, ``W - sigma A`` with a PSD ``W``),
        or, with ``nullspace="constant"``, a PSD matrix whose rows sum to zero by
        construction (a cotan ``W``: the row-sum check is skipped too).
        ``probe=False`` also skips CHOLMOD's residual probe; the caller passes
        it when it has bounded the condition number (a singular ``K`` is then
        impossible). ``keep_pattern`` and ``like`` hand cvxopt's conversion of
        ``K`` on to a solver of a matrix with its pattern, built next (see
        :class:`_Factor`; the heat method's ``A + tW`` and ``W``); a pinned
        ``K`` then keeps its pattern too (:func:`_pin_values`).
        """
        used = _resolve_backend(backend)
        S = sp.csr_array(K, dtype=np.float64)
        S.sum_duplicates()
        S.eliminate_zeros()
        S.sort_indices()
        q = _as_ordering(ordering, S.shape[0])
        self = cls.__new__(cls)
        self._setup(
            S, nullspace, None, used, q, probe=probe, check_rows=False,
            like=like, keep_pattern=keep_pattern,
        )
        return self

    def _setup(
        self,
        S: sp.csr_array,
        nullspace: str,
        weights: ArrayLike | None,
        used: str,
        q: IndexArray | None,
        *,
        probe: bool,
        check_rows: bool = True,
        like: SPDSolver | None = None,
        keep_pattern: bool = False,
    ) -> None:
        n = S.shape[0]
        self._nullspace = nullspace
        self._components: IndexArray | None = None
        self._pinned: IndexArray | None = None
        self._weights: FloatArray | None = None
        K = S
        if nullspace == "constant":
            ncomp, labels, first = _pattern_components(S)
            if check_rows:
                rowsum = S @ np.ones(n)
                scale = np.maximum(abs(S) @ np.ones(n), np.finfo(np.float64).tiny)
                off = np.abs(rowsum) > 1e-8 * scale
            if check_rows and off.any():
                r = int(np.flatnonzero(off)[0])
                raise ParameterError(
                    f"nullspace='constant' needs rows of `M` that sum to zero, but row {r} "
                    f"sums to {float(rowsum[r]):.3g}",
                    parameter="nullspace",
                    index=r,
                )
            if weights is None:
                w = np.ones(n)
            else:
                w = as_vertex_values(weights, n, name="weights")
                if w.ndim != 1 or (w <= 0).any():
                    raise ParameterError("`weights` must be (n,) and positive", parameter="weights")
            share = like is not None and used == "cvxopt" and like._factor._pattern is not None
            Kp = _pin_values(S, first) if share else None
            K = Kp if Kp is not None else _pin_rows(S, first)
            self._components = _readonly(labels)
            self._pinned = _readonly(first)
            self._weights = w
            self._ncomp = ncomp
            self._counts = np.bincount(labels, minlength=ncomp).astype(np.float64)
            self._wsum = np.bincount(labels, weights=w, minlength=ncomp)
        elif weights is not None:
            raise ParameterError(
                "`weights` only applies with nullspace='constant'", parameter="weights"
            )
        self._factor = _Factor(
            K, used, q, probe=probe,
            like=like._factor if like is not None else None, keep_pattern=keep_pattern,
        )
        S.data.flags.writeable = False
        self._M = S
        self._n = n
        self._backend = used
        #: whether _solve_scaled scales the right-hand side inside the solve
        self._fused_scaling = nullspace == "none" and isinstance(
            getattr(self._factor, "_chol", None), _cd.Factor
        )

    # read-only views -------------------------------------------------------
    @property
    def M(self) -> sp.csr_array:
        """The validated matrix (its data array is read-only)."""
        return self._M

    @property
    def n(self) -> int:
        """Number of unknowns."""
        return self._n

    @property
    def backend(self) -> str:
        """The backend in use: ``"superlu"``, ``"cholmod"`` or ``"cvxopt"``."""
        return self._backend

    @property
    def nullspace(self) -> str:
        """``"none"`` or ``"constant"``."""
        return self._nullspace

    @property
    def ordering(self) -> IndexArray | None:
        """The elimination order (a copy); ``None`` with cholespy's own interface."""
        o = self._factor.ordering
        return None if o is None else o.copy()

    @property
    def components(self) -> IndexArray | None:
        """Component label per unknown (``nullspace="constant"``), else ``None``."""
        return self._components

    @property
    def pinned(self) -> IndexArray | None:
        """The pinned unknown of each component (``nullspace="constant"``), else ``None``."""
        return self._pinned

    def __repr__(self) -> str:
        return f"SPDSolver(n={self._n}, backend={self._backend!r}, nullspace={self._nullspace!r})"

    # queries ---------------------------------------------------------------
    def solve(self, b: ArrayLike) -> FloatArray:
        r"""Solution ``x`` of ``M x = b`` for one or several right-hand sides.

        Parameters
        ----------
        b : (n,) or (n, k) array_like of float
            Right-hand side(s), one column per system.

        Returns
        -------
        x : (n,) or (n, k) numpy.ndarray of float64
            Same shape as ``b``. With ``nullspace="constant"``: the solution of
            the projected system with zero weighted mean on each component.

        Raises
        ------
        ParameterError
            If ``b`` has the wrong number of rows or a non-finite entry.

        Examples
        --------
        >>> import numpy as np, scipy.sparse as sp
        >>> x = SPDSolver(sp.eye_array(2, format="csr") * 2.0).solve([[2.0, 4.0], [6.0, 8.0]])
        >>> np.round(x, 12).tolist()
        [[1.0, 2.0], [3.0, 4.0]]
        """
        bb = as_vertex_values(b, self._n, name="b")
        return self._solve(bb)

    def _solve_scaled(self, a: FloatArray, u: FloatArray) -> FloatArray | None:
        """``M^{-1} diag(a) u`` for float64 ``u`` of ``n`` rows and ``(n,)`` float64 ``a``
        (internal: the backward-Euler step ``(A + dt W)^{-1} A u``); a new array, or
        ``None`` if a product ``a_i u_ij`` is not finite (``u`` need not be validated).

        With a direct CHOLMOD factor the products are formed, and tested, while
        ``u`` is copied into CHOLMOD's column layout (one pass over ``u`` instead
        of three: the finiteness test, the product, the copy).
        """
        if self._fused_scaling:
            uu = np.ascontiguousarray(u, dtype=np.float64)
            x = np.empty_like(uu)
            return x if self._factor._chol.solve(uu, x, a) else None
        with np.errstate(all="ignore"):
            b = a * u if u.ndim == 1 else a[:, None] * u
        if not np.isfinite(b).all():
            return None
        return self._solve(b)

    def _solve(self, b: FloatArray) -> FloatArray:
        """Solve for validated ``b`` (internal fast path)."""
        if self._nullspace == "none":
            return self._factor.solve(b)
        lab = self._components
        assert lab is not None and self._pinned is not None and self._weights is not None
        cols = b.reshape(self._n, -1)
        if self._ncomp == 1:  # one piece: plain means (a sum and a dot), no bincounts
            rhs = cols - cols.sum(axis=0) / self._counts[0]
            rhs[self._pinned] = 0.0
            x = self._factor.solve(rhs)
            x = x - (self._weights @ x) / self._wsum[0]
            return x.reshape(b.shape)
        # project b onto range(M): remove its plain mean on each component
        means = (
            np.stack(
                [
                    np.bincount(lab, weights=cols[:, j], minlength=self._ncomp)
                    for j in range(cols.shape[1])
                ],
                axis=1,
            )
            / self._counts[:, None]
        )
        rhs = cols - means[lab]
        rhs[self._pinned] = 0.0
        x = self._factor.solve(rhs)
        w = self._weights
        wmeans = (
            np.stack(
                [
                    np.bincount(lab, weights=w * x[:, j], minlength=self._ncomp)
                    for j in range(x.shape[1])
                ],
                axis=1,
            )
            / self._wsum[:, None]
        )
        x = x - wmeans[lab]
        return x.reshape(b.shape)


class DirichletSPDSolver:
    r"""Solver of an SPD system with some unknowns prescribed (pinned vertices).

    Splitting the unknowns into free ``f`` and fixed ``c`` (with given values
    ``x_c``), it solves the free rows only:

    .. math:: M_{ff}\, x_f = b_f - M_{fc}\, x_c ,

    which minimises :math:`\tfrac12 x^T M x - b^T x` subject to the pins
    (libigl / gpytoolbox ``min_quad_with_fixed`` without linear
    constraints). ``M_ff`` is factorised once in the constructor.

    Parameters
    ----------
    M : (n, n) sparse matrix or array_like of float
        Symmetric positive semi-definite; ``M_ff`` must be definite (for a
        Laplacian: at least one fixed vertex in every connected component).
    fixed : int or (c,) array_like of int
        Indices of the prescribed unknowns (duplicates are ignored).
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        See :class:`SPDSolver`.
    symmetry_rtol : float
        See :class:`SPDSolver`.

    Attributes
    ----------
    M : (n, n) scipy.sparse.csr_array
        The full validated matrix.
    n : int
        Number of unknowns.
    fixed, free : numpy.ndarray of int64
        Sorted indices of the prescribed and free unknowns (read-only).
    backend : str
        The backend in use.

    Raises
    ------
    ParameterError
        As :class:`SPDSolver`; if ``fixed`` holds an index outside ``[0, n)``
        (named) or fixes every unknown.
    DDGError
        If ``M_ff`` is singular or indefinite.

    See Also
    --------
    SPDSolver

    Examples
    --------
    A path of three vertices with its ends held at 0 and 2: the middle
    vertex of the harmonic solution is at 1.

    >>> import numpy as np, scipy.sparse as sp
    >>> L = sp.csr_array(np.array([[1.0, -1, 0], [-1, 2, -1], [0, -1, 1]]))
    >>> solver = DirichletSPDSolver(L, [0, 2])
    >>> np.round(solver.solve(np.zeros(3), [0.0, 2.0]), 12).tolist()
    [0.0, 1.0, 2.0]
    """

    def __init__(
        self,
        M: Any,
        fixed: ArrayLike,
        *,
        backend: Backend = "auto",
        symmetry_rtol: float = 1e-10,
    ) -> None:
        S = _as_square_symmetric(M, "M", symmetry_rtol)
        n = S.shape[0]
        c = np.unique(as_indices(fixed, n, name="fixed"))
        mask = np.zeros(n, dtype=bool)
        mask[c] = True
        free = np.flatnonzero(~mask).astype(np.int64)
        if free.size == 0:
            raise ParameterError(
                "`fixed` pins every unknown; nothing is left to solve", parameter="fixed"
            )
        Sf = S[free]
        Mff = Sf[:, free]
        self._Mfc = Sf[:, c]
        self._solver = SPDSolver(Mff, backend=backend, symmetry_rtol=np.inf)
        S.data.flags.writeable = False
        self._M = S
        self._n = n
        self._fixed = _readonly(c)
        self._free = _readonly(free)

    @property
    def M(self) -> sp.csr_array:
        """The full validated matrix (read-only data)."""
        return self._M

    @property
    def n(self) -> int:
        """Number of unknowns."""
        return self._n

    @property
    def fixed(self) -> IndexArray:
        """Sorted indices of the prescribed unknowns."""
        return self._fixed

    @property
    def free(self) -> IndexArray:
        """Sorted indices of the free unknowns."""
        return self._free

    @property
    def backend(self) -> str:
        """The backend in use."""
        return self._solver.backend

    def __repr__(self) -> str:
        return (
            f"DirichletSPDSolver(n={self._n}, fixed={self._fixed.size}, backend={self.backend!r})"
        )

    def solve(self, b: ArrayLike, fixed_values: ArrayLike) -> FloatArray:
        """Solution with ``x[fixed] = fixed_values`` and free rows of ``M x = b``.

        Parameters
        ----------
        b : (n,) or (n, k) array_like of float
            Right-hand side(s); the rows of fixed unknowns are ignored.
        fixed_values : float, (c,) or (c, k) array_like of float
            Values of the fixed unknowns in the order of :attr:`fixed`
            (sorted indices); a scalar or ``(c,)`` is broadcast over columns.

        Returns
        -------
        x : (n,) or (n, k) numpy.ndarray of float64
            Same shape as ``b``; ``x[fixed]`` equals ``fixed_values``.

        Raises
        ------
        ParameterError
            If the shapes do not match or a value is not finite.

        Examples
        --------
        >>> import numpy as np, scipy.sparse as sp
        >>> s = DirichletSPDSolver(sp.eye_array(3, format="csr"), [1])
        >>> np.round(s.solve([1.0, 0.0, 3.0], 7.0), 12).tolist()
        [1.0, 7.0, 3.0]
        """
        bb = as_vertex_values(b, self._n, name="b")
        c = self._fixed.size
        xc = np.asarray(fixed_values, dtype=np.float64)
        try:
            if bb.ndim == 1:
                xc = np.broadcast_to(xc, (c,))
            else:
                if xc.ndim == 1 and xc.shape[0] == c:
                    xc = xc[:, None]
                xc = np.broadcast_to(xc, (c, bb.shape[1]))
        except ValueError:
            raise ParameterError(
                f"`fixed_values` must have {c} rows (one per fixed unknown), got shape "
                f"{np.shape(fixed_values)}",
                parameter="fixed_values",
            ) from None
        if not np.isfinite(xc).all():
            raise ParameterError(
                "`fixed_values` holds a non-finite value", parameter="fixed_values"
            )
        rhs = bb[self._free] - self._Mfc @ xc
        x = np.empty_like(bb)
        x[self._free] = self._solver._solve(np.ascontiguousarray(rhs))
        x[self._fixed] = xc
        return x
