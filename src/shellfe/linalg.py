"""Linear algebra of the Newton solver: symmetric factorizations that report their inertia.

* :func:`_factor_dense`: LAPACK Bunch-Kaufman ``L D L^T`` (small problems; inertia from the pivot blocks);
* :func:`_factor_sparse`: MKL PARDISO's symmetric indefinite ``L D L^T`` where the optional ``pypardiso`` is
  installed (:func:`_pardiso_factor`), else SuperLU with diagonal pivoting on a banded (reverse
  Cuthill-McKee, :func:`_band_ordering`) or minimum-degree ordering; negative pivots = negative eigenvalues;
* :class:`ReducedTangent`: ``P^T K P`` for the ties ``q = P z + g``, with dense tie rows split off and solved
  by the Woodbury identity (the inertia by Haynsworth's formula), factorized once and kept; a few full border
  columns (:func:`_factor_bordered`) by their Schur complement;
* :class:`KeptTangent`: a factorized tangent kept for the next load steps (modified Newton).
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def _inertia_ldl(A: np.ndarray) -> int:
    """Negative eigenvalues of a dense symmetric ``A`` from its Bunch-Kaufman ``L D L^T`` (LAPACK sytrf):
    the 1x1 and 2x2 pivot blocks of D have the inertia of A (Sylvester's law of inertia)."""
    _, d, _ = sla.ldl(A, lower=True, check_finite=False)
    diag, off = np.diag(d).copy(), np.diag(d, -1).copy()
    n_neg, i, n = 0, 0, len(diag)
    while i < n:
        if i + 1 < n and off[i] != 0.0:
            det = diag[i] * diag[i + 1] - off[i] ** 2
            n_neg += 1 if det < 0 else (2 if diag[i] < 0 else 0)
            i += 2
        else:
            n_neg += int(diag[i] < 0)
            i += 1
    return n_neg


def _factor_dense(A: np.ndarray):
    """(solve, negative eigenvalues) of a dense symmetric ``A``: Cholesky when A is positive definite,
    else Bunch-Kaufman for the inertia and a symmetric solve."""
    try:
        c = sla.cho_factor(A, lower=True, check_finite=False)
        return (lambda b: sla.cho_solve(c, b, check_finite=False)), 0
    except np.linalg.LinAlgError:
        pass
    n_neg = _inertia_ldl(A)
    lu = sla.lu_factor(A, check_finite=False)

    def solve(b):
        x = sla.lu_solve(lu, b, check_finite=False)
        if not np.all(np.isfinite(x)):
            raise RuntimeError("singular dense tangent")
        return x
    return solve, n_neg


#: sparse tangents of at least this many rows are factorized by MKL PARDISO where the optional ``pypardiso``
#: is installed (extra ``[pardiso]``), unless their banded envelope is narrow (:data:`PARDISO_ENVELOPE`)
PARDISO_MIN_DOFS = 2000

#: a reverse Cuthill-McKee ordering is used when its envelope holds at most this many times the entries
#: of the matrix (measured on shell tangents: long finite tubes fill 1.3-3.5x in that envelope and factorize
#: 1.5-2.3x faster than with minimum degree; short periodic cells with many elements around fill 7-8x,
#: where minimum degree is as fast or faster)
RCM_FILL = 5.0

#: a narrow band (envelope at most this many times the entries, and at most :data:`SUPERLU_MAX_ENVELOPE`
#: entries) stays with banded SuperLU even where PARDISO is installed: two walls (1.3x) factorize about as
#: fast that way (300 nm: 0.9 s against 1.0-1.4 s); five coupled walls (3.4-3.5x) factorize 1.5-2.6x faster with PARDISO, at a quarter of
#: the memory, and at a micrometre only PARDISO does (SuperLU's 32-bit work arrays run out)
PARDISO_ENVELOPE = 2.0

#: tangents of at least this many rows get their stabilizing shift estimated (ARPACK on the kept factorization)
#: instead of searched tenfold, one factorization per try (60-90 s each for five walls at a micrometre)
SHIFT_ESTIMATE_MIN_DOFS = 20000
SUPERLU_MAX_ENVELOPE = 1.5e8


def _rcm_envelope(A: sp.csc_matrix) -> tuple[np.ndarray | None, int]:
    """A reverse Cuthill-McKee permutation of the symmetric ``A`` and the number of entries in the envelope of
    the permuted matrix (what a banded factorization fills at most); (None, 0) for an empty matrix."""
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    n = A.shape[0]
    if n < 2 or A.nnz == 0:
        return None, 0
    perm = reverse_cuthill_mckee(sp.csr_matrix(A), symmetric_mode=True)
    B = sp.csr_matrix(A)[perm][:, perm]
    B.sort_indices()
    rows = np.flatnonzero(np.diff(B.indptr) > 0)
    first = B.indices[B.indptr[rows]]
    return perm, n + 2 * int(np.maximum(rows - first, 0).sum())


def _band_ordering(A: sp.csc_matrix, rcm: tuple | None = None) -> np.ndarray | None:
    """A reverse Cuthill-McKee permutation of the symmetric ``A`` where its envelope is small (see
    :data:`RCM_FILL`), else None (minimum degree); ``rcm``: the ``_rcm_envelope(A)`` already computed.
    A long tube is a one-dimensional chain of cross-sections: its banded ordering fills only inside the band,
    which minimum degree does not find."""
    perm, envelope = _rcm_envelope(A) if rcm is None else rcm
    return perm if perm is not None and envelope <= RCM_FILL * A.nnz else None


class _PardisoFactors:
    """MKL PARDISO's factors of one matrix, released when this object goes (PARDISO keeps them in its own memory,
    which no Python reference counts: without the release every factorization of a Newton run would stay)."""

    def __init__(self, U: sp.csr_matrix) -> None:
        import pypardiso

        self.U = U
        self.solver = pypardiso.PyPardisoSolver(mtype=-2)      # matrices above its size limit are hashed, not copied
        _remember_mkl(self.solver)
        self.solver.factorize(U)

    def solve(self, b: np.ndarray) -> np.ndarray:
        """Triangular solves with the kept factors (PARDISO phase 33), one or several right-hand sides."""
        self.solver.set_phase(33)
        return self.solver._call_pardiso(self.U, np.asfortranarray(np.asarray(b, float)))

    def __del__(self) -> None:
        try:
            self.solver.free_memory(everything=True)
        except Exception:                               # noqa: BLE001  (interpreter shutdown)
            pass


def _remember_mkl(solver) -> None:
    """Tell later PyPardisoSolvers where MKL's runtime is (``PYPARDISO_MKL_RT``): where ``find_library`` does not
    find it (a virtual environment), each new solver searches the whole ``sys.prefix`` tree for it, 0.6 s per
    factorization here."""
    import os

    path = getattr(getattr(solver, "libmkl", None), "_name", None)
    if path and "PYPARDISO_MKL_RT" not in os.environ and os.path.isabs(str(path)):
        os.environ["PYPARDISO_MKL_RT"] = str(path)


def _pardiso_factor(A: sp.csc_matrix):
    """(solve, negative eigenvalues) from MKL PARDISO's symmetric indefinite ``L D L^T`` (``mtype = -2``, nested
    dissection ordering, Bunch-Kaufman pivoting; the inertia is its ``iparm(23)``), or None where the optional
    ``pypardiso`` is not installed, the factorization fails or it perturbed pivots (inertia then uncertain)."""
    try:
        import pypardiso  # noqa: F401
    except ImportError:
        return None
    try:
        f = _PardisoFactors(_upper_csr(A))
    except Exception:                                 # noqa: BLE001  (any failure: the SuperLU path)
        return None
    if f.solver.get_iparm(14) > 0:                    # perturbed pivots: the inertia is not certain
        return None
    return f.solve, int(f.solver.get_iparm(23))


def _upper_csr(A: sp.csc_matrix) -> sp.csr_matrix:
    """The upper triangle (diagonal included) of a symmetric ``A`` as a sorted CSR matrix, from its CSC arrays
    (which are the CSR arrays of ``A^T = A``) without a coordinate-format copy."""
    A = sp.csc_matrix(A)
    A.sort_indices()
    n = A.shape[0]
    row = np.repeat(np.arange(n, dtype=np.int32), np.diff(A.indptr))
    keep = A.indices >= row
    indptr = np.concatenate([[0], np.cumsum(np.bincount(row[keep], minlength=n))])
    del row
    return sp.csr_matrix((A.data[keep], A.indices[keep], indptr), shape=A.shape)


def _factor_sparse(A) -> tuple:
    """(solve, negative eigenvalues or -1) of a symmetric sparse ``A``.

    MKL PARDISO where installed (:func:`_pardiso_factor`, from :data:`PARDISO_MIN_DOFS` rows, unless the band
    is narrow: :data:`PARDISO_ENVELOPE`); otherwise SuperLU with diagonal pivoting on a symmetric ordering: a banded (reverse Cuthill-McKee) one where
    it fills little (long tubes, :func:`_band_ordering`), else minimum degree on A^T + A (about 10x faster
    than COLAMD for shell tangents). For symmetric A this is ``L D L^T`` (``perm_r == perm_c``), whose
    negative pivots count the negative eigenvalues (law of inertia). If that factorization fails or is
    inaccurate (relative residual > 1e-8 on a probe, possible for indefinite A), threshold pivoting
    (symmetric mode first, then COLAMD) is used and the inertia is unknown (-1)."""
    A = sp.csc_matrix(A)
    probe = np.cos(np.arange(A.shape[0], dtype=float))
    perm, envelope = _rcm_envelope(A)
    narrow = envelope <= PARDISO_ENVELOPE * A.nnz and envelope <= SUPERLU_MAX_ENVELOPE
    fast = _pardiso_factor(A) if A.shape[0] >= PARDISO_MIN_DOFS and not narrow else None
    if fast is not None:
        x = fast[0](probe)
        if np.all(np.isfinite(x)) and float(np.linalg.norm(A @ x - probe)) <= 1e-8 * float(np.linalg.norm(probe)):
            return fast
    perm = _band_ordering(A, (perm, envelope))         # None for a wide envelope: minimum degree fills less
    try:
        Ap = A if perm is None else sp.csc_matrix(sp.csr_matrix(A)[perm][:, perm])
        lu = spla.splu(Ap, permc_spec="MMD_AT_PLUS_A" if perm is None else "NATURAL", diag_pivot_thresh=0.0,
                       options=dict(SymmetricMode=True))
        x = lu.solve(probe)
        if np.all(np.isfinite(x)) and float(np.linalg.norm(Ap @ x - probe)) <= 1e-8 * float(np.linalg.norm(probe)):
            n_neg = int((lu.U.diagonal() < 0).sum()) if np.array_equal(lu.perm_r, lu.perm_c) else -1
            return (lu.solve if perm is None else _permuted(lu.solve, perm)), n_neg
    except RuntimeError:
        pass
    try:
        return spla.splu(A, permc_spec="MMD_AT_PLUS_A", options=dict(SymmetricMode=True)).solve, -1
    except RuntimeError:
        return spla.splu(A, permc_spec="COLAMD").solve, -1


#: a column of a sparse tangent with entries in more than this share of its rows is a border (a rigid motion
#: coupled to every dof, e.g. a free wall's turn, :mod:`shellfe.free_rotation`), eliminated by its Schur
#: complement instead of filling the sparse factor
BORDER_SHARE = 0.9
#: at most this many border columns (more: the matrix is dense, factorized as it is)
MAX_BORDER = 8


def _factor_bordered(A) -> tuple:
    """(solve, negative eigenvalues or -1) of a symmetric sparse ``A = [[S, C], [C^T, D]]`` whose few border
    columns (:data:`BORDER_SHARE`) are full: :func:`_factor_sparse` of ``S`` and the small Schur complement
    ``D - C^T S^-1 C``, whose negative eigenvalues add to ``S``'s (Haynsworth)."""
    A = sp.csc_matrix(A)
    n = A.shape[0]
    border = np.flatnonzero(np.diff(A.indptr) > BORDER_SHARE * n)
    if border.size == 0 or border.size > MAX_BORDER or n < 4 * MAX_BORDER:
        return _factor_sparse(A)
    rest = np.setdiff1d(np.arange(n), border)
    Ar = sp.csr_matrix(A)[rest]
    solve_S, n_neg = _factor_sparse(sp.csc_matrix(Ar[:, rest]))
    C = Ar[:, border].toarray()
    SiC = solve_S(C)
    schur = A[border][:, border].toarray() - C.T @ SiC
    if n_neg >= 0:
        n_neg += int((np.linalg.eigvalsh(0.5 * (schur + schur.T)) < 0).sum())
    lu = sla.lu_factor(schur, check_finite=False)

    def solve(b):
        b = np.asarray(b, float)
        y = sla.lu_solve(lu, b[border] - C.T @ solve_S(b[rest]), check_finite=False)
        x = np.empty_like(b)
        x[border] = y
        x[rest] = solve_S(b[rest] - C @ y)
        return x
    return solve, n_neg


def _permuted(solve, perm: np.ndarray):
    """The solve of ``A`` from the solve of ``A[perm][:, perm]``."""
    def solve_A(b: np.ndarray) -> np.ndarray:
        x = np.empty_like(np.asarray(b, float))
        x[perm] = solve(np.asarray(b, float)[perm])
        return x
    return solve_A


def _solve_inertia(A, b: np.ndarray) -> tuple[np.ndarray, int]:
    """Solve ``A x = b`` for a symmetric ``A`` (sparse, or dense ndarray for small problems); returns
    (x, number of negative eigenvalues of A or -1 where unknown). See :func:`_factor_sparse`."""
    solve, n_neg = _factor_dense(A) if isinstance(A, np.ndarray) else _factor_sparse(A)
    return solve(b), n_neg


def _linsolve(A: sp.spmatrix, b: np.ndarray) -> np.ndarray:
    """Sparse LU solve of ``A x = b`` (see :func:`_solve_inertia`)."""
    return _solve_inertia(A, b)[0]


def reduce_tangent(PT: sp.csr_matrix, K, P: sp.csr_matrix):
    """``P^T K P`` for a sparse (csc result) or dense (ndarray result) tangent ``K``."""
    if isinstance(K, np.ndarray):
        return np.asarray((P.T @ (PT @ K).T).T) if sp.issparse(P) else PT @ K @ P
    return (PT @ K @ P).tocsc()


#: a constraint row of P with more entries than this is a dense tie (e.g. a mean-displacement tie)
DENSE_TIE_ROW = 64


class ReducedTangent:
    """The reduced tangent ``K_r = P^T K P`` of ``q = P z + g``, factorized for solves with its inertia.

    Ties such as "the mean axial displacement of a wall is zero" express one dof through all the
    others, a dense row of ``P`` that makes ``P^T K P`` dense. For a sparse ``K`` those k rows ``D``
    are split off: ``P = P_s + S_D W^T`` (``P_s`` the rest of P, ``W = P[D]^T``), so
    ``K_r = A + U M U^T`` with the sparse ``A = P_s^T K P_s`` (the tangent with the k dependent dofs
    held, nonsingular when the ties remove the zero-energy modes), ``U = [P_s^T K S_D, W]`` and
    ``M = [[0, I], [I, K_DD]]``. Solves use the Woodbury identity with one sparse factorization of
    ``A`` and a 2k x 2k capacitance matrix; the inertia follows from Haynsworth's formula,
    ``n_-(K_r) = n_-(A) + n_-(-M^-1 - U^T A^-1 U) - n_-(-M^-1)``. The shift of the stabilized
    Newton is ``mu diag|K_r|`` in the dense and plain cases and ``mu diag|A|`` in the split case.
    """

    def __init__(self, PT: sp.csr_matrix, K, P: sp.csr_matrix) -> None:
        self.split = False
        self._plain = None            # (solve, inertia) of the unshifted K_r once factorized
        if isinstance(K, np.ndarray) or not sp.issparse(P):
            self.Kr = reduce_tangent(PT, K, P)
            return
        P = sp.csr_matrix(P)
        dense_rows = np.flatnonzero(np.diff(P.indptr) > DENSE_TIE_ROW)
        if dense_rows.size == 0:
            self.Kr = reduce_tangent(PT, K, P)
            return
        self.split = True
        keep = np.ones(P.shape[0])
        keep[dense_rows] = 0.0
        Ps = (sp.diags(keep) @ P).tocsr()
        Ps.eliminate_zeros()
        K = sp.csr_matrix(K)
        KD = K[:, dense_rows]
        self.A = (Ps.T @ K @ Ps).tocsc()
        B = np.asarray((Ps.T @ KD).todense())
        W = np.asarray(P[dense_rows].todense()).T
        Kdd = np.asarray(KD[dense_rows].todense())
        k = dense_rows.size
        self.U = np.hstack([B, W])
        self.Minv = np.block([[-Kdd, np.eye(k)], [np.eye(k), np.zeros((k, k))]])

    @property
    def size(self) -> int:
        """Rows of the reduced tangent."""
        return (self.A if self.split else self.Kr).shape[0]

    def diagonal(self) -> np.ndarray:
        M = self.A if self.split else self.Kr
        return np.diag(M).copy() if isinstance(M, np.ndarray) else M.diagonal()

    def solve(self, b: np.ndarray, mu: float = 0.0) -> tuple[np.ndarray, int]:
        """``(K_r + mu D) x = b``: (x, negative eigenvalues of the shifted K_r, -1 where unknown).

        The factorization of the unshifted ``K_r`` is kept: later solves with ``mu = 0`` (a tangent
        reused by a later load step, see :func:`newton_step`) cost only the triangular solves."""
        if mu == 0 and self._plain is not None:
            solve, n_neg = self._plain
            return solve(b), n_neg
        solve, n_neg = self._factorize(mu)
        if mu == 0:
            self._plain = (solve, n_neg)
        return solve(b), n_neg

    def shift_estimate(self, n_neg: int, safety: float = 1.5) -> float | None:
        """The smallest shift ``mu`` with ``K_r + mu D`` positive definite, estimated from the eigenvalues of the
        pencil ``(K_r, D)`` nearest zero (ARPACK shift-invert with the kept unshifted factorization: solves
        only), times ``safety``; None for dense tangents, without a factorization, or when ARPACK fails. Saves
        the tenfold shift search its factorizations on large indefinite tangents."""
        M = self.A if self.split else self.Kr
        if (isinstance(M, np.ndarray) or self._plain is None or n_neg <= 0 or M.shape[0] < SHIFT_ESTIMATE_MIN_DOFS
                or M.shape[0] < 4 * (n_neg + 4)):
            return None
        d = np.abs(self.diagonal())
        d[d == 0] = d.max() if d.max() > 0 else 1.0
        solve = self._plain[0]
        n = M.shape[0]
        if self.split:
            U, Minv = self.U, self.Minv
            matvec = lambda x: M @ x + U @ np.linalg.solve(Minv, U.T @ x)          # noqa: E731
        else:
            matvec = lambda x: M @ x                                                 # noqa: E731
        try:
            lam = spla.eigsh(spla.LinearOperator((n, n), matvec=matvec, dtype=float), k=n_neg + 2,
                             M=sp.diags(d, format="csr"), sigma=0.0,
                             OPinv=spla.LinearOperator((n, n), matvec=solve, dtype=float), which="LM",
                             tol=1e-4, maxiter=50 * (n_neg + 2), return_eigenvectors=False)
        except (spla.ArpackNoConvergence, spla.ArpackError, RuntimeError, ValueError):
            return None
        lam_min = float(np.min(lam))
        return safety * -lam_min if lam_min < 0 else None

    def _factorize(self, mu: float):
        M = self.A if self.split else self.Kr
        if mu > 0:
            d = np.abs(self.diagonal())
            d[d == 0] = d.max() if d.max() > 0 else 1.0
            M = M + mu * (np.diag(d) if isinstance(M, np.ndarray) else sp.diags(d, format="csc"))
        solve_A, n_neg = _factor_dense(M) if isinstance(M, np.ndarray) else _factor_bordered(M)
        if not self.split:
            return solve_A, n_neg
        AiU = solve_A(self.U)
        C = self.Minv + self.U.T @ AiU                         # capacitance M^-1 + U^T A^-1 U
        if n_neg >= 0:
            ev_schur = np.linalg.eigvalsh(-0.5 * (C + C.T))        # -M^-1 - U^T A^-1 U
            ev_m = np.linalg.eigvalsh(-self.Minv)
            n_neg = n_neg + int((ev_schur < 0).sum()) - int((ev_m < 0).sum())
        C_lu = sla.lu_factor(C, check_finite=False)
        U = self.U

        def solve(b):
            Aib = solve_A(b)
            return Aib - AiU @ sla.lu_solve(C_lu, U.T @ Aib, check_finite=False)
        return solve, n_neg


class KeptTangent:
    """The tangent of an earlier state, kept for the next corrections of a path (modified Newton).

    Holds either an assembled tangent ``K`` (reduced and factorized when first used) or a
    :class:`ReducedTangent` whose factorization is already cached, with the ``P`` it belongs to.
    :func:`newton_step` uses it only for the same constraints and only while its inertia is zero
    (a stable state), and drops it when a correction with it contracts the residual by less than
    ``NewtonOptions.reuse_contraction`` (and then tries it again only after 1, 3, 7, ... steps while
    it keeps being stale: a strongly nonlinear path). Reuse pays while a step converges in at most two
    corrections with it (residual evaluations only); when the path's tolerance asks for more, reuse is
    switched off for the rest of the path (``disabled``)."""

    def __init__(self) -> None:
        self.P = None
        self.K = None
        self.Kr: ReducedTangent | None = None
        self.rho: float | None = None       #: residual ratio of the last correction made with it
        self.disabled = False               #: the path's tolerance needs more than two such corrections
        self.stale = 0                      #: consecutive steps on which a kept tangent was found stale
        self.skip = 0                       #: steps left before a kept tangent is tried again

    def clear(self) -> None:
        """Forget the tangent (the path's reuse statistics stay)."""
        self.P = self.K = self.Kr = self.rho = None

    def keep(self, P, *, K=None, Kr: ReducedTangent | None = None) -> None:
        self.P, self.K, self.Kr = P, K, Kr

    def matches(self, P) -> bool:
        Q = self.P
        if Q is None:
            return False
        if Q is P:
            return True
        if not (sp.issparse(Q) and sp.issparse(P)) or Q.shape != P.shape or Q.nnz != P.nnz:
            return False
        return (Q != P).nnz == 0

    def reduced(self, PT, P) -> ReducedTangent:
        if self.Kr is None:
            self.Kr, self.K = ReducedTangent(PT, self.K, P), None
        return self.Kr
