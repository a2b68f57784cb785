r"""Sparse symmetric positive-definite solvers: factorise once, solve many times.

Every ddgkit method whose cost is a linear solve (implicit smoothing, heat
diffusion, fairing, shift-invert eigensolves, the heat method) builds one of
these objects and reuses its factorisation for every query (STYLE.md 4.2 b
and 4.6). Each backend is a package used through its documented interface
only.

Backends
--------
``"cholmod"``
    ``cholespy.CholeskySolverD``: CHOLMOD's simplicial ``L L^T`` with a
    nested-dissection ordering (METIS). The fastest triangular solves; the
    default of a solver object that is built to be reused. It takes no given
    ordering (``ordering=`` is ignored, :attr:`SPDSolver.ordering` is
    ``None``). On a matrix that is not positive definite, cholespy's CHOLMOD
    prints its own one-line warning on the C-level standard output before
    ddgkit raises; ddgkit does not redirect the process's descriptors.
``"cvxopt"``
    ``cvxopt.cholmod``: an approximate-minimum-degree ordering
    (``cvxopt.amd.order``), then ``symbolic`` / ``numeric`` (supernodal) and
    ``solve``. It factorises several times faster than ``"cholmod"`` and
    takes a given ordering (reusable for every matrix of one sparsity
    pattern), but solves slower: the default where each factorisation serves
    only a few solves (``few_solves=True``: the one-off functions, loops that
    rebuild their matrix every step).
``"superlu"``
    :func:`scipy.sparse.linalg.splu` with a symmetric minimum-degree ordering
    (``MMD_AT_PLUS_A``), diagonal pivots (``diag_pivot_thresh=0``) and
    ``SymmetricMode``: an ``L D L^T``-like factorisation. No other package
    needed; never chosen by ``"auto"``.
``"auto"`` (default)
    ``"cvxopt"`` with ``few_solves=True``, else ``"cholmod"``.

Cost: for the cotan matrices of a surface mesh with ``n`` vertices, nested
dissection and minimum degree give factors of ``O(n log n)`` entries, a
factorisation of ``O(n^1.5)`` operations and a solve of ``O(n log n)`` per
right-hand side. Measured times are in ``benchmarks/README.md``.

Complex Hermitian positive-definite matrices (the vector heat method's
``A + tL``, ``L`` the connection Laplacian) are factorised as they are by
``"cvxopt"`` (CHOLMOD's complex ``L L^H``) and ``"superlu"`` (complex LU);
cholespy is real only, so ``"cholmod"`` factorises the real symmetric
``(2n, 2n)`` form of the matrix (each entry ``a + ib`` the block
``[[a, -b], [b, a]]``), which has twice the unknowns and four times the
entries: its solves read about twice the memory of a complex factor's.
``"auto"`` takes ``"cvxopt"`` for a complex matrix.

Singular and indefinite matrices are detected: SuperLU's pivots (the
diagonal of ``U``) must all be positive and not negligible against the
largest; CHOLMOD refuses a non-positive pivot itself, and a singular matrix
it accepts is caught by a probe solve (a large residual, or a solution that
grows by more than 1.35e14 = 0.03 / eps in the Jacobi-scaled system
``D^(-1/2) M D^(-1/2)``, ``D`` the diagonal of ``M``; scaled, so that a few
huge rows, such as a mollified sliver's in a bilaplacian, are not taken for
singularity). Either way a :class:`~ddgkit.errors.DDGError` explains what
happened.

cvxopt keeps one CHOLMOD workspace and one options dictionary per process:
ddgkit serialises its calls into it with a lock and restores the options
afterwards, so concurrent threads and the caller's own cvxopt code are safe.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator
from typing import Any, Literal

import cvxopt
import cvxopt.amd
import cvxopt.cholmod
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from cholespy import CholeskySolverD, MatrixType
from scipy.sparse.csgraph import connected_components

from ._typing import ArrayLike, FloatArray, IndexArray
from ._validate import as_indices, as_option, as_vertex_values
from .errors import DDGError, ParameterError

__all__ = [
    "SPDSolver",
    "DirichletSPDSolver",
    "cholmod_available",
    "choose_backend",
    "real_embedding",
    "add_diagonal",
    "abs_row_sums",
    "FEW_SOLVES",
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
#: (pivot = rounding) grows by about 1 / (c eps) with c of order 1-10; the SPD systems
#: ddgkit builds stay far below (the worst, a bilaplacian pinned at only 3 of 200k
#: vertices, about 4e11, growing about as n^3)
_GROWTH_MAX = 0.03 / np.finfo(np.float64).eps

_SINGULAR_HINT = (
    "a cotan Laplacian W on a closed mesh needs nullspace='constant' or pinned vertices"
)


def cholmod_available() -> bool:
    """Whether the ``"cholmod"`` backend works (``cholespy`` is a core dependency).

    Returns
    -------
    bool
        Always ``True`` in a correct installation; kept for scripts that ask.

    Examples
    --------
    >>> cholmod_available()
    True
    """
    return True


def choose_backend(backend: str, few_solves: bool = False) -> str:
    """The backend ``backend="auto"`` stands for (any other name is checked and returned).

    Parameters
    ----------
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        The requested backend.
    few_solves : bool
        Whether each factorisation serves only a few solves (a one-off
        function, a loop that rebuilds its matrix every step): ``"auto"``
        then takes ``"cvxopt"`` (fastest factorisation), otherwise
        ``"cholmod"`` (fastest solves).

    Returns
    -------
    str
        ``"superlu"``, ``"cholmod"`` or ``"cvxopt"``.

    Raises
    ------
    ParameterError
        On an unknown name (the message lists the choices).

    Examples
    --------
    >>> choose_backend("auto"), choose_backend("auto", few_solves=True)
    ('cholmod', 'cvxopt')
    """
    as_option(backend, _BACKENDS, "backend")
    if backend == "auto":
        return "cvxopt" if few_solves else "cholmod"
    return backend


#: up to this many solves per factorisation, the one-off functions take ``few_solves=True``
#: (where cvxopt's faster factorisation outweighs cholespy's faster solves; the break-even
#: measured in benchmarks/README.md lies between about 100 and 700 one-column solves)
FEW_SOLVES = 100

#: cvxopt's CHOLMOD has one workspace (cholmod_common) and one options dict per process
_CVXOPT_LOCK = threading.Lock()


@contextlib.contextmanager
def _cvxopt_cholmod(postorder: bool = True) -> Iterator[Any]:
    """cvxopt.cholmod with ddgkit's options, under the lock; the caller's options return after."""
    cm = cvxopt.cholmod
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


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.flags.writeable = False
    return a


def _as_square_symmetric(M: Any, name: str, symmetry_rtol: float) -> sp.csr_array:
    """Validate a sparse (or dense) square symmetric (complex: Hermitian) finite matrix.

    Returns a canonical csr_array of float64, or of complex128 when ``M`` is complex.
    """
    if sp.issparse(M):
        cplx = np.issubdtype(M.dtype, np.complexfloating)
        S = sp.csr_array(M, dtype=np.complex128 if cplx else np.float64)
    else:
        try:
            a = np.asarray(M)
            cplx = np.iscomplexobj(a)
            a = np.asarray(a, dtype=np.complex128 if cplx else np.float64)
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
    S.sum_duplicates()
    if not np.isfinite(S.data).all():
        r = int(np.repeat(np.arange(S.shape[0]), np.diff(S.indptr))[~np.isfinite(S.data)][0])
        raise ParameterError(f"`{name}` row {r} holds a non-finite entry", parameter=name, index=r)
    if S.nnz and np.isfinite(symmetry_rtol):  # an infinite tolerance skips the check
        big = float(abs(S).max())
        asym = S - (S.T.conj() if cplx else S.T)
        err = float(abs(asym).max()) if asym.nnz else 0.0
        if err > symmetry_rtol * big:
            what, mt = ("Hermitian", "M^H") if cplx else ("symmetric", "M.T")
            raise ParameterError(
                f"`{name}` is not {what}: max |M - {mt}| = {err:.3g} is more than "
                f"{symmetry_rtol:g} x max |M| = {big:.3g}",
                parameter=name,
            )
    S.eliminate_zeros()
    S.sort_indices()
    return S


def _pattern_components(S: sp.csr_array) -> tuple[int, IndexArray, IndexArray]:
    """``(count, labels, first)``: the pieces of ``S``'s graph and each one's lowest index.

    ``S`` symmetric. Labels as ``connected_components(S, directed=False)``,
    whose pieces are numbered in the order of their lowest index (int64).
    """
    n = S.shape[0]
    count, lab = connected_components(S, directed=False)
    labels = lab.astype(np.int64)
    # piece c first appears where the running maximum of the labels reaches c
    top = np.maximum.accumulate(labels)
    first = np.flatnonzero(np.diff(top, prepend=-1) > 0)
    if first.size != count or not np.array_equal(labels[first], np.arange(count)):
        first = np.full(count, n, dtype=np.int64)  # another numbering: the lowest index
        np.minimum.at(first, labels, np.arange(n, dtype=np.int64))
    return int(count), labels, first


def add_diagonal(S: Any, d: ArrayLike, *, scale: float = 1.0) -> sp.csr_array:
    r"""``scale * S + diag(d)`` as a CSR array, on ``S``'s own sparsity pattern.

    The matrix of an implicit step (``A + dt W`` for a lumped ``A``) and of a
    grounded Laplacian, without a general sparse sum: when ``S`` is canonical
    CSR (sorted, no duplicates) and stores every diagonal entry (a cotan ``W``
    of a mesh whose vertices all have faces), the result shares its pattern
    (indices copied) and costs one pass over the entries; otherwise it is
    ``scale * S + scipy.sparse.diags_array(d)``. The values are the same either
    way (``scale * s_ij``, plus ``d_i`` on the diagonal); the first route keeps
    stored zeros, the second drops them.

    Parameters
    ----------
    S : (n, n) sparse matrix
        Any square sparse matrix of float or complex.
    d : float or (n,) array_like of float or complex
        The diagonal added.
    scale : float or complex
        Factor of ``S``.

    Returns
    -------
    (n, n) scipy.sparse.csr_array of float64 (complex128 if ``S`` or ``d`` is complex)

    Examples
    --------
    >>> import numpy as np, scipy.sparse as sp
    >>> W = sp.csr_array(np.array([[1.0, -1.0], [-1.0, 1.0]]))
    >>> add_diagonal(W, [2.0, 3.0], scale=0.5).toarray().tolist()
    [[2.5, -0.5], [-0.5, 3.5]]
    """
    dd = np.asarray(d)
    cplx = np.iscomplexobj(dd) or (sp.issparse(S) and np.issubdtype(S.dtype, np.complexfloating))
    dtype = np.complex128 if cplx else np.float64
    S = sp.csr_array(S, dtype=dtype)
    n = S.shape[0]
    if S.shape != (n, n):
        raise ParameterError(f"`S` must be square, got shape {S.shape}", parameter="S")
    if dd.shape not in ((), (n,)) or not np.isfinite(dd).all():
        raise ParameterError(
            f"`d` must be a finite number or ({n},) array, got shape {dd.shape}", parameter="d"
        )
    dd = np.broadcast_to(dd.astype(dtype, copy=False), (n,))
    rows = np.repeat(np.arange(n, dtype=S.indices.dtype), np.diff(S.indptr))
    at = np.flatnonzero(S.indices == rows)  # in row order: at[i] is row i's diagonal
    if at.size == n and S.has_canonical_format:
        data = S.data * scale if scale != 1.0 else S.data.copy()
        data[at] += dd
        return sp.csr_array((data, S.indices.copy(), S.indptr.copy()), shape=(n, n))
    return sp.csr_array(S * scale + sp.diags_array(dd, format="csr"))


def abs_row_sums(S: Any) -> FloatArray:
    r"""``sum_j |s_ij|`` over the stored entries of every row of a CSR matrix, (n,).

    The Gershgorin bound: every eigenvalue of a symmetric ``S`` is at most
    ``max(abs_row_sums(S))`` in magnitude. ``abs(S) @ ones`` without the copy
    of ``S``'s pattern.

    Parameters
    ----------
    S : (n, k) sparse matrix or array_like
        Real or complex.

    Returns
    -------
    (n,) numpy.ndarray of float64

    Examples
    --------
    >>> import numpy as np, scipy.sparse as sp
    >>> abs_row_sums(sp.csr_array(np.array([[2.0, -1.0], [-1.0, 0.0]]))).tolist()
    [3.0, 1.0]
    """
    S = sp.csr_array(S)
    if S.ndim != 2:
        raise ParameterError(f"`S` must be a 2-D matrix, got shape {S.shape}", parameter="S")
    A = sp.csr_array((np.abs(S.data), S.indices, S.indptr), shape=S.shape)
    return np.asarray(A @ np.ones(S.shape[1]), dtype=np.float64)


def _grounded(S: sp.csr_array, pinned: IndexArray) -> sp.csr_array:
    """``S`` with the diagonal entry of each ``pinned`` unknown doubled (1 where it is 0).

    For ``S`` symmetric with zero row sums (a Laplacian) and ``pinned`` one
    unknown per connected component, the result is positive definite, and
    for a ``b`` that sums to zero on every component the solution ``x`` has
    ``x_k = 0`` at each pinned ``k`` (the rows of a component add up to
    ``d_k x_k`` on the left and to 0 on the right), so ``S x = b``. The
    sparsity pattern stays ``S``'s (replacing the pinned rows and columns
    by the identity's would rebuild it).
    """
    d = np.zeros(S.shape[0])
    s = S.diagonal()[pinned]
    d[pinned] = np.where(s > 0, s, 1.0)
    return add_diagonal(S, d)


def _lower_csc(
    M: sp.csr_array, index_type: type = np.int32
) -> tuple[IndexArray, IndexArray, FloatArray]:
    """``(indptr, indices, data)`` of the lower triangle of ``M`` as CSC.

    ``M`` is symmetric CSR with sorted indices: its upper triangle, read as
    CSC, is the lower one (no transpose needed; one compiled pass). For a
    Hermitian ``M`` the upper triangle read as CSC is the conjugate of the
    lower one, so the data are conjugated (complex128). ``indptr`` is int32
    (cholespy's type) and ``indices`` of ``index_type`` (int64 for cvxopt).
    """
    from ._kernels.assembly import upper_as_lower_csc

    n = M.shape[0]
    ip = np.empty(n + 1, dtype=np.int32)
    ix = np.empty(M.nnz, dtype=index_type)
    data = np.empty(M.nnz, dtype=M.data.dtype)
    k = upper_as_lower_csc(M.indptr, M.indices, M.data, ip, ix, data)
    # arrays of their own, not views of the longer buffers: cholespy's CHOLMOD
    # corrupts the heap when given such views
    ix, data = ix[:k].copy(), data[:k].copy()
    if np.iscomplexobj(data):
        np.conj(data, out=data)
    return ip, ix, data


def real_embedding(M: Any) -> sp.csr_array:
    r"""The real symmetric ``(2n, 2n)`` form of a Hermitian ``M``, unknowns interleaved.

    With :math:`x = u + iv`, :math:`Mx = b` is the real system
    :math:`\hat M \hat x = \hat b` for :math:`\hat x = (u_0, v_0, u_1, v_1, ...)`:
    row ``2i`` is the real part and ``2i + 1`` the imaginary part of equation
    ``i``, and entry ``a + ib`` of ``M`` becomes the block ``[[a, -b], [b, a]]``.
    ``M`` Hermitian positive definite makes :math:`\hat M` symmetric positive
    definite (each eigenvalue twice). The form for constraints on the real
    or imaginary part of an unknown alone (fix unknown ``2i + 1``), and what
    ``backend="cholmod"`` factorises for a complex :class:`SPDSolver`. Built
    directly in CSR (row ``i`` of ``M`` gives rows ``2i`` and ``2i + 1``, its
    column order kept), O(nnz).

    Parameters
    ----------
    M : (n, n) sparse matrix or array_like of complex
        Hermitian (checked as :class:`SPDSolver` checks, to 1e-10 of the
        largest entry); a real symmetric ``M`` is taken as complex.

    Returns
    -------
    (2n, 2n) scipy.sparse.csr_array of float64

    Raises
    ------
    ParameterError
        If ``M`` is not square, not finite or not Hermitian.

    Examples
    --------
    >>> import numpy as np, scipy.sparse as sp
    >>> real_embedding(sp.csr_array(np.array([[2.0, 1j], [-1j, 3.0]]))).toarray().tolist()
    [[2.0, 0.0, 0.0, -1.0], [0.0, 2.0, 1.0, 0.0], [0.0, 1.0, 3.0, 0.0], [-1.0, 0.0, 0.0, 3.0]]
    """
    S = _as_square_symmetric(M, "M", 1e-10)
    return real_embedding_unchecked(S)


def real_embedding_unchecked(M: sp.csr_array) -> sp.csr_array:
    """:func:`real_embedding` of a Hermitian csr_array (not checked)."""
    n = M.shape[0]
    M = sp.csr_array(M)
    M.sort_indices()
    p = M.indptr.astype(np.int64)
    cnt = np.diff(p)
    row = np.repeat(np.arange(n, dtype=np.int64), cnt)
    k = np.arange(M.nnz, dtype=np.int64)
    base = 4 * p[row] + 2 * (k - p[row])
    second = base + 2 * cnt[row]  # row 2i + 1 follows row 2i's 2 cnt entries
    nnz = 4 * M.nnz
    it = np.int32 if max(nnz, 2 * n) < 2**31 - 1 else np.int64
    indices = np.empty(nnz, dtype=it)
    data = np.empty(nnz)
    j2 = 2 * M.indices.astype(np.int64)
    a, b = M.data.real, M.data.imag
    for pos, col, val in ((base, j2, a), (base + 1, j2 + 1, -b),
                          (second, j2, b), (second + 1, j2 + 1, a)):
        indices[pos] = col
        data[pos] = val
    indptr = np.empty(2 * n + 1, dtype=it)
    indptr[0] = 0
    indptr[1::2] = 4 * p[:-1] + 2 * cnt
    indptr[2::2] = 4 * p[1:]
    return sp.csr_array((data, indices, indptr), shape=(2 * n, 2 * n))


class _Factor:
    """A factorisation of an SPD matrix by one backend (internal; no validation).

    ``ordering``: a fill-reducing elimination order to use (``"cvxopt"``,
    ``"superlu"``; ignored by ``"cholmod"``). ``probe``: solve once with a
    random right-hand side to catch a singular matrix CHOLMOD accepted. A
    complex (Hermitian) ``M`` is factorised as it is, except by
    ``"cholmod"``, which factorises its real embedding (:func:`real_embedding`).
    """

    def __init__(
        self, M: sp.csr_array, backend: str, ordering: IndexArray | None, probe: bool = True
    ) -> None:
        self.n = M.shape[0]
        self.backend = backend
        self.complex = np.iscomplexobj(M.data)
        self.ordering: IndexArray | None = None
        if self.n == 0:  # an empty system (a mesh without vertices): nothing to factorise
            self.ordering = None if backend == "cholmod" else np.zeros(0, dtype=np.int64)
            return
        if backend == "cholmod":
            K = real_embedding_unchecked(M) if self.complex else M
            ip, ix, data = _lower_csc(K)
            try:
                self._chol = CholeskySolverD(K.shape[0], ip, ix, data, MatrixType.CSC)
            except (ValueError, RuntimeError) as exc:
                raise DDGError(
                    f"the matrix is not positive definite (CHOLMOD: {exc}); {_SINGULAR_HINT}"
                ) from None
        elif backend == "cvxopt":
            self._cvxopt_factor(M, ordering)
        else:
            self._superlu_factor(M, ordering)
            return  # SuperLU's pivots were checked: no probe needed
        if probe:
            self._probe(M)

    def _superlu_factor(self, M: sp.csr_array, ordering: IndexArray | None) -> None:
        if ordering is None:
            Mc = M.tocsc()
            spec = "MMD_AT_PLUS_A"
        else:
            Mc = M[ordering][:, ordering].tocsc()
            spec = "NATURAL"
        try:
            lu = sla.splu(
                Mc, permc_spec=spec, diag_pivot_thresh=0.0, options={"SymmetricMode": True}
            )
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise DDGError(f"the matrix is singular ({exc}); {_SINGULAR_HINT}") from None
        d = lu.U.diagonal().real  # a Hermitian matrix's pivots are real (up to rounding)
        big = float(np.max(np.abs(d)))
        piv = d[lu.perm_c]  # the pivot of row r of Mc is at position perm_c[r]
        bad = (piv <= _PIVOT_RTOL * big) | ~np.isfinite(piv)
        if bad.any() or not np.array_equal(lu.perm_r, lu.perm_c):
            k = int(np.flatnonzero(bad)[0]) if bad.any() else 0
            r = int(ordering[k]) if ordering is not None else k
            kind = "indefinite" if (piv < -_PIVOT_RTOL * big).any() else "singular"
            raise DDGError(
                f"the matrix is {kind}: the pivot of row {r} is {float(piv[k]):.3g} against "
                f"a largest pivot of {big:.3g}; an SPD matrix is needed ({_SINGULAR_HINT})",
                index=r,
            )
        self._lu = lu
        if ordering is None:
            order = np.empty(self.n, dtype=np.int64)
            order[lu.perm_c] = np.arange(self.n)
            self.ordering = order
            self._permuted = False
        else:
            self.ordering = np.asarray(ordering, dtype=np.int64)
            self._permuted = True

    def _cvxopt_factor(self, M: sp.csr_array, ordering: IndexArray | None) -> None:
        ip, ix, data = _lower_csc(M, np.int64)
        cols = np.repeat(np.arange(self.n, dtype=np.int64), np.diff(ip))
        X = cvxopt.spmatrix(
            cvxopt.matrix(data), cvxopt.matrix(ix), cvxopt.matrix(cols),
            (self.n, self.n),
        )
        if ordering is None:
            p = cvxopt.amd.order(X, uplo="L")  # the pattern's order (complex entries too)
            order = np.array(p, dtype=np.int64).ravel()
        else:
            order = np.asarray(ordering, dtype=np.int64)
            p = cvxopt.matrix(order)
        try:
            with _cvxopt_cholmod() as cm:
                Fs = cm.symbolic(X, p=p, uplo="L")
                cm.numeric(X, Fs)
        except ArithmeticError as exc:  # CHOLMOD: a non-positive pivot
            msg, row = self._cvxopt_failure(X, p, order, exc)
            raise DDGError(msg, index=row) from None
        self._cvx = Fs
        self.ordering = order

    @staticmethod
    def _cvxopt_failure(
        X: Any, p: Any, order: IndexArray, exc: ArithmeticError
    ) -> tuple[str, int | None]:
        """Message and row of the failed pivot (found again without postordering)."""
        k = None
        try:
            with _cvxopt_cholmod(postorder=False) as cm:
                Fs = cm.symbolic(X, p=p, uplo="L")
                cm.numeric(X, Fs)
        except ArithmeticError as again:  # its argument: columns factorised before the failure
            k = int(again.args[0]) if again.args and str(again.args[0]).isdigit() else None
        if k is None or not 0 <= k < order.size:
            return (
                f"the matrix is not positive definite (CHOLMOD: {exc}); {_SINGULAR_HINT}"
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
        sd = np.sqrt(np.maximum(M.diagonal().real, np.finfo(np.float64).tiny))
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

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``M^-1 b`` (float64, or complex128 for a complex ``M``)."""
        dt = np.complex128 if self.complex else np.float64
        if self.n == 0:
            return np.zeros(np.shape(b), dtype=dt)
        if self.backend == "cholmod":
            if self.complex:  # the real embedding: rows 2i, 2i + 1 = real, imaginary part
                cols = np.reshape(b, (self.n, -1))
                rb = np.empty((2 * self.n, cols.shape[1]))
                rb[0::2], rb[1::2] = cols.real, cols.imag
                rx = np.empty_like(rb)
                self._chol.solve(rb, rx)
                return (rx[0::2] + 1j * rx[1::2]).reshape(np.shape(b))
            bb = np.ascontiguousarray(b, dtype=np.float64)
            x = np.empty_like(bb)
            self._chol.solve(bb, x)
            return x
        if self.backend == "cvxopt":
            B = cvxopt.matrix(np.asfortranarray(np.reshape(b, (self.n, -1)), dtype=dt))
            with _cvxopt_cholmod() as cm:
                cm.solve(self._cvx, B)
            return np.array(B, dtype=dt, order="C").reshape(np.shape(b))
        if self._permuted:
            q = self.ordering
            x = np.empty_like(b, dtype=np.result_type(b, dt))
            x[q] = self._lu.solve(np.ascontiguousarray(b[q], dtype=x.dtype))
            return x
        return self._lu.solve(np.ascontiguousarray(b, dtype=np.result_type(b, dt)))


def _complex_rhs(b: ArrayLike, n: int, check_finite: bool) -> np.ndarray:
    """``b`` as a C-contiguous complex128 (n,) or (n, k) array; errors name the row."""
    try:
        bb = np.ascontiguousarray(b, dtype=np.complex128)
    except (TypeError, ValueError):
        raise ParameterError("`b` must be an array of numbers", parameter="b") from None
    if bb.ndim not in (1, 2) or bb.shape[0] != n:
        raise ParameterError(
            f"`b` must have {n} rows (one per unknown), got shape {bb.shape}", parameter="b"
        )
    if check_finite:
        fin = np.isfinite(bb) if bb.ndim == 1 else np.isfinite(bb).all(axis=1)
        if not fin.all():
            r = int(np.flatnonzero(~fin)[0])
            raise ParameterError(f"`b` at row {r} is not finite", parameter="b", index=r)
    return bb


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
    M : (n, n) sparse matrix or array_like of float or complex
        Symmetric; positive definite, or positive semi-definite with exactly
        the component-wise constants as null space when
        ``nullspace="constant"``. A complex ``M`` must be Hermitian positive
        definite (``nullspace="none"``); its solves are complex. ``n = 0``
        (the operator of a mesh without vertices) is allowed: every solve
        returns an empty array.
    nullspace : {"none", "constant"}
        ``"constant"`` grounds one vertex (the lowest index) of every connected
        component of ``M``'s sparsity graph: its diagonal entry is doubled,
        which makes ``M`` definite on the same sparsity pattern. ``b`` is
        projected onto the range of ``M`` (zero sum per component), for which
        the grounded system's solution is ``0`` at those vertices and solves
        ``M x = b``; it is then shifted to zero weighted mean per component.
    weights : (n,) array_like of float, optional
        Positive weights of that mean (``nullspace="constant"`` only), e.g.
        ``vertex_areas`` for a zero mean integral.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation library (see the module notes). ``"auto"`` takes
        ``"cholmod"`` (cholespy: the fastest solves), or ``"cvxopt"`` (the
        fastest factorisation) with ``few_solves=True`` or a complex ``M``
        (cholespy is real only and would factorise its real embedding).
    ordering : (n,) array_like of int, optional
        A fill-reducing elimination order to reuse, for instance
        ``other.ordering`` of a solver of a matrix with the same sparsity
        pattern: it skips the ordering analysis. SuperLU factorises the
        symmetrically permuted matrix in the natural order; cvxopt's CHOLMOD
        takes it as its ordering; ``"cholmod"`` (cholespy has no such option)
        ignores it.
    symmetry_rtol : float
        ``M`` is refused when ``max |M - M.T| > symmetry_rtol * max |M|``;
        ``numpy.inf`` skips the check (a matrix symmetric by construction).
    few_solves : bool
        Whether this factorisation serves only a few solves; it decides what
        ``backend="auto"`` means (see :func:`choose_backend`).
    probe : bool
        Solve once with a random right-hand side to catch a singular matrix
        that CHOLMOD factorises (see the module notes; one solve, ``O(nnz(L))``).
        Pass ``False`` only for a matrix that is positive definite with a
        bounded condition number by construction.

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
        ``None`` with ``"cholmod"`` (cholespy does not report its ordering).
    components : (n,) numpy.ndarray of int64 or None
        Component label of each unknown (``nullspace="constant"``).
    pinned : (c,) numpy.ndarray of int64 or None
        The vertex grounded in each component (``nullspace="constant"``).

    Raises
    ------
    ParameterError
        If ``M`` is not square, not finite, or not symmetric (complex: not
        Hermitian); on an unknown option; if ``nullspace="constant"`` but
        ``M``'s rows do not sum to zero or ``M`` is complex; or if
        ``ordering`` is not a permutation.
    DDGError
        If the factorisation meets a zero or negative pivot (``M`` singular
        or indefinite); the message suggests the remedy.

    See Also
    --------
    DirichletSPDSolver : The same with some unknowns prescribed.

    Notes
    -----
    What two matrices of one sparsity pattern can share (the heat method's
    ``A + tW`` and ``W``, or the matrices of a flow rebuilt every step) is the
    fill-reducing ordering, passed as ``ordering=``.

    Safety costs little: reading SuperLU's pivots is ``O(n)``, CHOLMOD's
    probe one solve. Both stand between a singular or indefinite matrix and
    a wrong answer.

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
    >>> (np.round(x, 12) + 0.0).tolist()  # + 0.0: a rounded -0.0 prints as 0.0
    [1.0, 0.0, -1.0]

    A Hermitian positive-definite matrix gives complex solutions:

    >>> H = sp.csr_array(np.array([[2.0, 1j], [-1j, 2.0]]))
    >>> s = SPDSolver(H)
    >>> s.backend, np.round(s.solve([1.0, 1j]), 12).tolist()
    ('cvxopt', [(1+0j), 1j])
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
        few_solves: bool = False,
        probe: bool = True,
    ) -> None:
        as_option(nullspace, _NULLSPACES, "nullspace")
        S = _as_square_symmetric(M, "M", symmetry_rtol)
        self._complex = np.iscomplexobj(S.data)
        used = choose_backend(backend, few_solves or self._complex)
        if self._complex and nullspace != "none":
            raise ParameterError(
                "nullspace='constant' needs a real matrix `M` (got a complex one)",
                parameter="nullspace",
            )
        n = S.shape[0]
        q = _as_ordering(ordering, n)
        self._nullspace = nullspace
        self._components: IndexArray | None = None
        self._pinned: IndexArray | None = None
        self._weights: FloatArray | None = None
        K = S
        if nullspace == "constant":
            ncomp, labels, first = _pattern_components(S)
            rowsum = S @ np.ones(n)
            scale = np.maximum(abs_row_sums(S), np.finfo(np.float64).tiny)
            off = np.abs(rowsum) > 1e-8 * scale
            if off.any():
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
            K = _grounded(S, first)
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
        self._factor = _Factor(K, used, q, probe)
        self._ordering_given = q
        S.data.flags.writeable = False
        self._M = S
        self._n = n
        self._backend = used

    # pickling --------------------------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        """State for :mod:`pickle` and :func:`copy.deepcopy`: everything but the factor.

        The factorisation (a CHOLMOD, cvxopt or SuperLU object) cannot be
        pickled; the matrix, the null-space data and the elimination order
        given are kept, and :meth:`__setstate__` factorises again with the
        same backend. So a solver shipped to another process (a Dask worker)
        costs one factorisation there, and solves as the original does.
        """
        state = self.__dict__.copy()
        del state["_factor"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Restore from :meth:`__getstate__`, factorising the matrix again (no probe)."""
        self.__dict__.update(state)
        S = self._M
        for a in (S.data, self._components, self._pinned):
            if a is not None:
                a.flags.writeable = False  # as built (pickle restores arrays writeable)
        if self._pinned is None:
            K = S
        else:
            K = _grounded(S, self._pinned)
        self._factor = _Factor(K, self._backend, self._ordering_given, probe=False)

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
        """The elimination order (a copy); ``None`` with ``"cholmod"``."""
        o = self._factor.ordering
        return None if o is None else o.copy()

    @property
    def components(self) -> IndexArray | None:
        """Component label per unknown (``nullspace="constant"``), else ``None``."""
        return self._components

    @property
    def pinned(self) -> IndexArray | None:
        """The grounded unknown of each component (``nullspace="constant"``), else ``None``."""
        return self._pinned

    def __repr__(self) -> str:
        return f"SPDSolver(n={self._n}, backend={self._backend!r}, nullspace={self._nullspace!r})"

    # queries ---------------------------------------------------------------
    def solve(self, b: ArrayLike, *, check_finite: bool = True) -> np.ndarray:
        r"""Solution ``x`` of ``M x = b`` for one or several right-hand sides.

        Parameters
        ----------
        b : (n,) or (n, k) array_like of float (complex for a complex ``M``)
            Right-hand side(s), one column per system.
        check_finite : bool
            Check ``b`` for non-finite entries (a copy and a pass, O(n k)).
            ``False`` (as in :func:`scipy.linalg.solve`) is for a caller that
            has checked ``b`` itself; a non-finite ``b`` then gives a
            non-finite ``x``. The shape is checked either way.

        Returns
        -------
        x : (n,) or (n, k) numpy.ndarray of float64 (complex128 for a complex ``M``)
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
        if self._complex:
            return self._factor.solve(_complex_rhs(b, self._n, check_finite))
        if check_finite:
            return self._solve(as_vertex_values(b, self._n, name="b"))
        bb = np.ascontiguousarray(b, dtype=np.float64)
        if bb.ndim not in (1, 2) or bb.shape[0] != self._n:
            as_vertex_values(bb, self._n, name="b")  # raises, naming the shape
        return self._solve(bb)

    def _solve(self, b: FloatArray) -> FloatArray:
        """Solve for validated ``b`` (internal fast path)."""
        if self._nullspace == "none":
            return self._factor.solve(b)
        lab = self._components
        assert lab is not None and self._pinned is not None and self._weights is not None
        cols = b.reshape(self._n, -1)
        if self._ncomp == 1:  # one piece: plain means (a sum and a dot), no bincounts
            rhs = cols - cols.sum(axis=0) / self._counts[0]
            x = self._factor.solve(rhs)  # a new array: shifted in place
            x -= (self._weights @ x) / self._wsum[0]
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
    symmetry_rtol, few_solves : float, bool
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
        few_solves: bool = False,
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
        self._solver = SPDSolver(
            Mff, backend=backend, symmetry_rtol=np.inf, few_solves=few_solves
        )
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
        xc = np.asarray(fixed_values)
        if xc.dtype.kind not in "iuf":
            raise ParameterError(
                f"`fixed_values` must be numbers, got dtype {xc.dtype}", parameter="fixed_values"
            )
        xc = xc.astype(np.float64)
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
