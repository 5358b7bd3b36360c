"""Newton-Raphson with load stepping, backtracking line search and step cutting.

A :class:`StaticProblem` gives, for a load parameter ``s`` in [0, 1]
(or any monotone path), the constraints ``q = P z + g(s)`` and the total energy
``Pi(q; s)`` with gradient and tangent. :func:`solve_path` walks the load
steps; each step is solved by Newton's method on the free dofs ``z``:

* convergence: ``||r|| <= max(atol, rtol * r_ref)`` after at least one
  correction, with ``r_ref`` the larger of the first residual of the step and
  the problem's force scale (``problem.reference_force(s)`` when defined, e.g.
  the norm of the external load or of the contact forces; so that a tiny
  increment is not asked to beat round-off), and ``atol`` an absolute force
  floor in the problem's units (nN for nanotubes);
* predictor (``predictor=True``, the default): the polynomial through the last
  (up to four) converged states is extrapolated to the new load; if Newton fails
  from there, the step restarts from the last converged state;
* kept tangent (``reuse_tangent=True``, the default): the last tangent of a
  stable state is kept, factorized, for the next steps; a step is solved with it
  (residual evaluations only) while it converges in at most two corrections that
  each contract the residual by ``reuse_contraction``, and with a fresh tangent
  otherwise (:class:`KeptTangent`; ``StepInfo.reused``);
* line search only when the full step fails its test: the full step is
  evaluated once (order 1) and taken when the directional derivative
  ``dz . r(alpha)`` drops below ``eta`` times its start value, or the residual
  and the energy both decrease; that trial evaluation is also the convergence
  test of the new state, so a step that converges in one correction costs one
  tangent and one residual evaluation. Otherwise ``alpha`` moves to the secant
  zero of ``dz . r(alpha)`` (halved on law errors; at most ``max_backtracks``).
  ``StepInfo.evaluations`` counts the evaluations of each step;
* step cutting: a step that fails (``max_iter`` reached, non-finite values or a
  law error such as a GapError) is retried from the last converged state with
  half the increment, down to ``min_increment``;
* stability (``stabilize=True``, default): the tangent is factorized with
  diagonal pivoting, an ``L D L^T`` of the symmetric tangent, so the number of
  negative pivots is its number of negative eigenvalues (Sylvester's law of
  inertia; ``StepInfo.negative_pivots``, -1 where SuperLU had to pivot off the
  diagonal). Where the tangent is indefinite (or the Newton direction is not a
  descent direction of the energy) the direction is computed from the shifted
  tangent ``K + mu diag|K|`` with the smallest ``mu`` of ``shift_start * 10^k``
  that makes it positive definite (``StepInfo.shifts``), and ``mu`` grows
  tenfold when the line search fails. Newton's method otherwise walks to the
  nearest equilibrium whatever its stability, and from an unstable one (e.g. a
  long nanotube at an energy maximum of the interlayer corrugation) its
  direction climbs the energy and the line search fails; the shifted direction
  descends to a stable state (a quasi-static snap), and near a stable state
  the shift is off, so the quadratic convergence is kept.

Only converged steps are stored in :class:`PathResult`; a step that finally
fails is reported in ``PathResult.failure`` with its residual history, and
``PathResult.converged`` is False.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla


class StaticProblem(Protocol):
    n_dofs: int

    def constraints(self, s: float) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]: ...

    def evaluate(self, q: np.ndarray, s: float, order: int) -> tuple[float, np.ndarray | None, sp.csr_matrix | None]: ...


@dataclass
class StepInfo:
    s: float
    converged: bool
    iterations: int
    residuals: list[float]
    energy_norms: list[float]
    step_lengths: list[float]
    time_assembly: float = 0.0
    time_solve: float = 0.0
    message: str = ""
    negative_pivots: int = -1
    shifts: list[float] = field(default_factory=list)
    factorizations: int = 0
    evaluations: int = 0
    contraction: float | None = None   #: observed C in r_{k+1} ~ C r_k^2 (seeds the next step's trial order)
    reused: int = 0                    #: corrections made with a tangent kept from an earlier state
    tangent_evaluations: int = 0       #: evaluations with the tangent (order 2), included in ``evaluations``


@dataclass
class PathResult:
    steps: list[StepInfo] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)
    loads: list[float] = field(default_factory=list)
    failure: StepInfo | None = None

    @property
    def converged(self) -> bool:
        return self.failure is None

    @property
    def q(self) -> np.ndarray:
        if not self.states:
            raise RuntimeError("no converged state")
        return self.states[-1]


@dataclass
class NewtonOptions:
    rtol: float = 1e-8
    atol: float = 1e-12
    predictor: bool = True
    max_iter: int = 25
    max_backtracks: int = 8
    eta: float = 0.5
    min_increment: float = 1e-4
    max_cuts: int = 8
    progress: bool = False
    stabilize: bool = True
    shift_start: float = 1e-8
    shift_max: float = 1e2
    reuse_tangent: bool = True
    reuse_contraction: float = 0.25


    def __post_init__(self) -> None:
        if not 0 < self.shift_start <= self.shift_max:
            raise ValueError(f"need 0 < shift_start <= shift_max (got {self.shift_start}, {self.shift_max})")
        for name in ("rtol", "atol", "min_increment"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0 (got {getattr(self, name)})")
        if self.max_iter < 1:
            raise ValueError(f"max_iter must be >= 1 (got {self.max_iter})")
        if not 0 < self.reuse_contraction < 1:
            raise ValueError(f"reuse_contraction must lie in (0, 1) (got {self.reuse_contraction})")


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
#: is installed (extra ``[pardiso]``): single-threaded 2.6x (five walls, 30 nm, 8596 rows) and 1.8x (100 nm,
#: 26866 rows) faster than SuperLU with a quarter of its memory, and it factorizes the 1 um five-wall
#: tangent, which SuperLU (32-bit work arrays) cannot
PARDISO_MIN_DOFS = 2000

#: a reverse Cuthill-McKee ordering is used when its envelope holds at most this many times the entries
#: of the matrix (measured on shell tangents: long finite tubes fill 1.3-3.5x in that envelope and factorize
#: 1.5-2.3x faster than with minimum degree; short periodic cells with many elements around fill 7-8x,
#: where minimum degree is as fast or faster)
RCM_FILL = 5.0


def _band_ordering(A: sp.csc_matrix) -> np.ndarray | None:
    """A reverse Cuthill-McKee permutation of the symmetric ``A`` where its envelope is small (see
    :data:`RCM_FILL`), else None (minimum degree). A long tube is a one-dimensional chain of cross-sections:
    its banded ordering fills only inside the band, which minimum degree does not find."""
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    n = A.shape[0]
    if n < 2 or A.nnz == 0:
        return None
    perm = reverse_cuthill_mckee(sp.csr_matrix(A), symmetric_mode=True)
    B = sp.csr_matrix(A)[perm][:, perm]
    B.sort_indices()
    rows = np.flatnonzero(np.diff(B.indptr) > 0)
    first = B.indices[B.indptr[rows]]
    envelope = n + 2 * int(np.maximum(rows - first, 0).sum())
    return perm if envelope <= RCM_FILL * A.nnz else None


def _pardiso_factor(A: sp.csc_matrix):
    """(solve, negative eigenvalues) from MKL PARDISO's symmetric indefinite ``L D L^T`` (``mtype = -2``, nested
    dissection ordering, Bunch-Kaufman pivoting; the inertia is its ``iparm(23)``), or None where the optional
    ``pypardiso`` is not installed, the factorization fails or it perturbed pivots (inertia then uncertain)."""
    try:
        import pypardiso
    except ImportError:
        return None
    import weakref

    U = _upper_csr(A)
    try:
        ps = pypardiso.PyPardisoSolver(mtype=-2)       # matrices above its size limit are hashed, not copied
        ps.factorize(U)
    except Exception:                                 # noqa: BLE001  (any failure: the SuperLU path)
        return None
    weakref.finalize(ps, ps.free_memory, True)        # PARDISO's memory goes with the solver object
    if ps.get_iparm(14) > 0:                          # perturbed pivots: the inertia is not certain
        return None

    def solve(b: np.ndarray) -> np.ndarray:
        """Triangular solves with the kept factors (PARDISO phase 33), one or several right-hand sides."""
        ps.set_phase(33)
        return ps._call_pardiso(U, np.asfortranarray(np.asarray(b, float)))

    return solve, int(ps.get_iparm(23))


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

    MKL PARDISO where installed (:func:`_pardiso_factor`, from :data:`PARDISO_MIN_DOFS` rows); otherwise
    SuperLU with diagonal pivoting on a symmetric ordering: a banded (reverse Cuthill-McKee) one where
    it fills little (long tubes, :func:`_band_ordering`), else minimum degree on A^T + A (about 10x faster
    than COLAMD for shell tangents). For symmetric A this is ``L D L^T`` (``perm_r == perm_c``), whose
    negative pivots count the negative eigenvalues (law of inertia). If that factorization fails or is
    inaccurate (relative residual > 1e-8 on a probe, possible for indefinite A), threshold pivoting
    (symmetric mode first, then COLAMD) is used and the inertia is unknown (-1)."""
    A = sp.csc_matrix(A)
    probe = np.cos(np.arange(A.shape[0], dtype=float))
    fast = _pardiso_factor(A) if A.shape[0] >= PARDISO_MIN_DOFS else None
    if fast is not None:
        x = fast[0](probe)
        if np.all(np.isfinite(x)) and float(np.linalg.norm(A @ x - probe)) <= 1e-8 * float(np.linalg.norm(probe)):
            return fast
    try:
        perm = _band_ordering(A)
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

    def _factorize(self, mu: float):
        M = self.A if self.split else self.Kr
        if mu > 0:
            d = np.abs(self.diagonal())
            d[d == 0] = d.max() if d.max() > 0 else 1.0
            M = M + mu * (np.diag(d) if isinstance(M, np.ndarray) else sp.diags(d, format="csc"))
        solve_A, n_neg = _factor_dense(M) if isinstance(M, np.ndarray) else _factor_sparse(M)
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


def _shifted_direction(Kred: "ReducedTangent", r: np.ndarray, mu: float, opt: "NewtonOptions", info: "StepInfo"):
    """Descent direction from ``K_r + mu D`` with the smallest ``mu = shift_start * 10^k >= mu``
    that is positive definite (known inertia 0) and gives ``dz . r < 0``; (dz, mu) or (None, mu)."""
    mu = max(mu, opt.shift_start)
    while mu <= opt.shift_max * (1 + 1e-12):
        info.factorizations += 1
        try:
            dz, n_neg = Kred.solve(-r, mu)
        except (RuntimeError, np.linalg.LinAlgError):
            dz, n_neg = None, 1
        if dz is not None and n_neg <= 0 and float(dz @ r) < 0:    # inertia 0, or unknown and descent
            return dz, mu
        mu *= 10.0
    return None, mu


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


def newton_step(problem: StaticProblem, q0: np.ndarray, s: float, opt: NewtonOptions,
                contraction: float | None = None, kept: KeptTangent | None = None) -> tuple[np.ndarray, StepInfo]:
    """Solve one load step from the initial guess ``q0``.

    ``contraction`` is the quadratic contraction observed on an earlier step (``StepInfo.contraction``),
    which decides whether the first trial evaluation needs its tangent. ``kept`` (with
    ``opt.reuse_tangent``) is the tangent of an earlier state: while it is stable (no negative pivot)
    and each correction with it contracts the residual by at least ``opt.reuse_contraction``, the step
    is solved with it, residual evaluations only (``StepInfo.reused`` counts those corrections);
    otherwise the tangent at the current state is evaluated and kept for later steps."""
    P, g, free = problem.constraints(s)
    PT = P.T.tocsr()
    z = np.asarray(q0, float)[free].copy()
    info = StepInfo(s, False, 0, [], [], [])
    q = P @ z + g
    r_ref = None
    mu_last = 0.0
    scale = float(problem.reference_force(s)) if hasattr(problem, "reference_force") else 0.0
    trial = None                      # (E, r, rn, K or None) of the accepted full step
    reuse = bool(opt.reuse_tangent and kept is not None and not kept.disabled and kept.matches(P))
    if reuse and kept.skip > 0:        # stale on recent steps: fresh tangents for a while (backoff)
        kept.skip -= 1
        reuse = False
    if reuse:
        try:
            Kr_kept = kept.reduced(PT, P)
            _, n_kept = Kr_kept.solve(np.zeros(len(z)))          # factorizes once, then cached
        except (RuntimeError, np.linalg.LinAlgError, ValueError):
            n_kept = -1
        reuse = n_kept == 0 or (n_kept > 0 and not opt.stabilize)
        if not reuse:
            kept.clear()
    fresh_last = False                # the last correction used a tangent of its own state

    def evaluate_at(q, order):
        """(E, reduced residual, tangent or None) at q, or None with the failure in info.message."""
        t0 = time.perf_counter()
        try:
            E, R, K = problem.evaluate(q, s, order)
        except (ValueError, FloatingPointError, ArithmeticError) as exc:
            info.message = f"evaluation failed: {type(exc).__name__}: {exc}"
            return None
        info.evaluations += 1
        info.tangent_evaluations += int(order >= 2)
        info.time_assembly += time.perf_counter() - t0
        return E, PT @ R, (K if order >= 2 else None)

    for it in range(opt.max_iter + 1):
        if trial is not None and it > 0:
            E, r, rn, K = trial
        else:
            ev = evaluate_at(q, 1 if reuse else 2)
            if ev is None:
                return q, info
            E, r, K = ev
            rn = float(np.linalg.norm(r))
        if not np.isfinite(rn) or not np.isfinite(E):
            info.message = "non-finite residual or energy"
            return q, info
        info.residuals.append(rn)
        if fresh_last and len(info.residuals) >= 2 and info.residuals[-2] > 0 and rn > 0:
            contraction = rn / info.residuals[-2] ** 2
        if r_ref is None:
            r_ref = max(rn, scale)
        # a state that already meets the test against the problem's own force scale needs no correction
        if (it > 0 and rn <= opt.rtol * r_ref) or rn <= opt.atol or (it == 0 and rn <= opt.rtol * scale):
            info.converged = True
            info.iterations = it
            info.contraction = contraction
            if kept is not None and info.reused and not fresh_last:
                kept.stale = 0                     # the kept tangent did the step
            if kept is not None and K is not None and opt.reuse_tangent:
                kept.keep(P, K=K)                  # the tangent of the converged state, for the next step
            return q, info
        if it == opt.max_iter:
            break
        if reuse:
            tol = max(opt.atol, opt.rtol * r_ref)
            if it > 0:
                kept.rho = rn / info.residuals[-2]
                if kept.rho > opt.reuse_contraction:
                    reuse = False                  # the kept tangent no longer contracts: a fresh one,
                    kept.clear()                   # and fresh ones for the next 2^k - 1 steps
                    kept.stale += 1
                    kept.skip = 2 ** kept.stale - 1
                elif it >= 2 or rn * kept.rho > tol:
                    reuse = False                  # the tolerance needs more corrections than reuse saves
                    kept.disabled = True
            elif kept.rho is not None and rn * kept.rho ** 2 > tol:
                reuse = False
                kept.disabled = True
        t0 = time.perf_counter()
        dz = None
        if reuse:
            try:
                dz, n_neg = Kr_kept.solve(-r)
            except (RuntimeError, np.linalg.LinAlgError):
                dz = None
            if dz is None or not float(dz @ r) < 0:
                reuse = False
                kept.clear()
        info.time_solve += time.perf_counter() - t0
        if reuse:
            Kr, trial_order = Kr_kept, 1
            info.reused += 1
            fresh_last = False
        else:
            if K is None:             # an order-1 evaluation did not converge: the tangent at this state
                ev = evaluate_at(q, 2)
                if ev is None:
                    return q, info
                E, r, K = ev
            # the full step's trial evaluation doubles as the next tangent unless it is expected to converge
            tol = max(opt.atol, opt.rtol * r_ref)
            trial_order = 1 if (contraction is not None and contraction * rn * rn <= 0.1 * tol) else 2
            t0 = time.perf_counter()
            Kr = ReducedTangent(PT, K, P)
            info.factorizations += 1
            try:
                dz, n_neg = Kr.solve(-r)
            except (RuntimeError, np.linalg.LinAlgError) as exc:
                info.message = f"singular tangent: {exc}"
                return q, info
            info.time_solve += time.perf_counter() - t0
            if kept is not None and opt.reuse_tangent:
                kept.keep(P, Kr=Kr)
            fresh_last = True
        trial = None
        info.negative_pivots = n_neg
        mu = 0.0
        t0 = time.perf_counter()
        if opt.stabilize and (n_neg > 0 or not float(dz @ r) < 0):
            dz, mu = _shifted_direction(Kr, r, mu_last / 10, opt, info)
        info.time_solve += time.perf_counter() - t0
        while True:
            if dz is None:
                info.message = f"no descent direction (tangent shift up to {opt.shift_max:g})"
                return q, info
            alpha, ok, trial = _line_search(problem, P, g, PT, z, dz, r, s, E, rn, opt, shifted=mu > 0, info=info,
                                            first_order=trial_order)
            if ok or not opt.stabilize or mu >= opt.shift_max:
                break
            t0 = time.perf_counter()
            dz, mu = _shifted_direction(Kr, r, max(10 * mu, opt.shift_start), opt, info)     # shorter, steeper
            info.time_solve += time.perf_counter() - t0
        if mu > 0:
            info.shifts.append(mu)
            mu_last = mu
        info.energy_norms.append(abs(float(dz @ r)))
        info.step_lengths.append(alpha)
        if not ok:
            info.message = "line search failed"
            return q, info
        z = z + alpha * dz
        q = P @ z + g
    info.iterations = opt.max_iter
    info.message = f"no convergence in {opt.max_iter} iterations"
    return q, info


def _line_search(problem, P, g, PT, z, dz, r, s, E, rn, opt, shifted: bool = False,
                 info: StepInfo | None = None, first_order: int = 1) -> tuple[float, bool, tuple | None]:
    """Step length along ``dz`` from ``z`` (residual ``r``, norm ``rn``, energy ``E``);
    (alpha, accepted, (energy, reduced residual, its norm, tangent or None) at the accepted point or None).

    The full step is evaluated at ``first_order`` (2: its tangent is kept for the next iteration),
    backtracking trials at order 1.

    Accept when the directional derivative ``phi = dz . r(alpha)`` dropped below ``eta`` times its
    start value, or the residual decreased and the energy did not rise (for a ``shifted`` direction,
    which leaves an unstable state, the residual may grow: sufficient decrease of the energy alone);
    otherwise move to the secant zero of ``phi(alpha)`` (halve on law errors), at most
    ``max_backtracks`` times."""
    alpha, phi0 = 1.0, float(dz @ r)
    for k in range(opt.max_backtracks + 1):
        qt = P @ (z + alpha * dz) + g
        order = first_order if k == 0 else 1
        if info is not None:
            info.evaluations += 1
            info.tangent_evaluations += int(order >= 2)
        Kt = None
        try:
            Et, Rt, Kt = problem.evaluate(qt, s, order)
            rt_vec = PT @ Rt
            rt = float(np.linalg.norm(rt_vec))
            phi = float(dz @ rt_vec)
            finite = np.isfinite(rt) and np.isfinite(Et)
        except (ValueError, FloatingPointError, ArithmeticError):
            finite = False
        if not finite:
            alpha *= 0.5
            continue
        if abs(phi) <= opt.eta * abs(phi0) or ((rt < rn or shifted) and Et <= E + 1e-4 * alpha * phi0):
            return alpha, True, (Et, rt_vec, rt, Kt)
        denom = phi0 - phi
        a_new = alpha * phi0 / denom if denom != 0 else 0.5 * alpha
        alpha = float(np.clip(a_new, 0.1 * alpha, 0.9 * alpha)) if a_new < alpha else 0.5 * alpha
    return alpha, False, None


#: converged states the predictor interpolates (4: cubic, error O(ds^4) on a smooth path)
PREDICTOR_POINTS = 4


def _extrapolate(loads: list[float], states: list[np.ndarray], s: float, q: np.ndarray) -> np.ndarray:
    """Predictor: the Lagrange polynomial through the last (up to ``PREDICTOR_POINTS``) converged states, at ``s``.

    Cubic once four distinct loads are known (error O(ds^4) on a smooth path: at 24 steps per force period
    its first residual is a third of the quadratic one's), quadratic with three, linear with two;
    ``q`` (the last state) otherwise."""
    pts = []
    for sk, qk in zip(reversed(loads), reversed(states)):
        if all(abs(sk - sj) > 1e-14 * max(1.0, abs(sk)) for sj, _ in pts):
            pts.append((sk, qk))
        if len(pts) == PREDICTOR_POINTS:
            break
    if len(pts) < 2:
        return q
    guess = np.zeros_like(q)
    for i, (si, qi) in enumerate(pts):
        w = 1.0
        for j, (sj, _) in enumerate(pts):
            if j != i:
                w *= (s - sj) / (si - sj)
        guess += w * qi
    return guess


def solve_path(problem: StaticProblem, loads, q0: np.ndarray | None = None,
               options: NewtonOptions | None = None, s0: float = 0.0,
               callback: Callable[[float, np.ndarray, StepInfo], None] | None = None) -> PathResult:
    """Walk the load values ``loads`` from ``s0`` (where ``q0`` is the state); cut failing increments."""
    opt = options or NewtonOptions()
    loads = [float(s) for s in loads]
    q = np.zeros(problem.n_dofs) if q0 is None else np.array(q0, float)
    res = PathResult()
    bar = None
    if opt.progress:
        try:
            from tqdm.auto import tqdm
            bar = tqdm(total=len(loads), desc="load steps", leave=False)
        except ImportError:  # progress is optional
            bar = None
    s_last = float(s0)
    contraction = None                  # quadratic contraction observed on the last converged step
    kept = KeptTangent()                # the last tangent, for the next steps (opt.reuse_tangent)
    for s_target in loads:
        s_from = s_last if s_last is not None else s_target
        ds = s_target - s_from
        s_cur = s_from
        cuts = 0
        while True:
            s_try = s_target if abs(s_target - (s_cur + ds)) < 1e-14 * max(1.0, abs(s_target)) else s_cur + ds
            guess = q
            if opt.predictor and np.abs(s_try - s_cur) >= abs(s_target - s_from) - 1e-14:   # not after a cut
                guess = _extrapolate(res.loads, res.states, s_try, q)
            qn, info = newton_step(problem, guess, s_try, opt, contraction, kept)
            if not info.converged and guess is not q:
                qn, info = newton_step(problem, q, s_try, opt, contraction, kept)
            info.message = (info.message + f" (increment cut {cuts}x)").strip() if cuts else info.message
            if info.converged:
                q, s_cur = qn, s_try
                contraction = info.contraction if info.contraction is not None else contraction
                if abs(s_cur - s_target) <= 1e-14 * max(1.0, abs(s_target)):
                    break
                continue
            cuts += 1
            if cuts > opt.max_cuts or abs(ds) / 2 < opt.min_increment * max(1.0, abs(s_target - s_from)) or ds == 0:
                res.failure = info
                if bar is not None:
                    bar.close()
                return res
            ds *= 0.5
        res.steps.append(info)
        res.states.append(q.copy())
        res.loads.append(s_target)
        s_last = s_target
        if callback is not None:
            callback(s_target, q, info)
        if bar is not None:
            bar.update(1)
            bar.set_postfix(it=info.iterations, r=f"{info.residuals[-1]:.2e}")
    if bar is not None:
        bar.close()
    return res
