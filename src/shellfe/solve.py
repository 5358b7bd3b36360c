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
* predictor (``predictor=True``, off by default): the last converged increment
  is extrapolated linearly; if Newton fails from there, the step restarts
  from the last converged state;
* line search: a full step is taken when the directional derivative
  ``dz . r(alpha)`` drops below ``eta`` times its start value, or the residual
  and the energy both decrease; otherwise ``alpha`` moves to the secant zero of
  ``dz . r(alpha)`` (halved on law errors; at most ``max_backtracks``);
* step cutting: a step that fails (``max_iter`` reached, non-finite values or a
  law error such as a GapError) is retried from the last converged state with
  half the increment, down to ``min_increment``.

Only converged steps are stored in :class:`PathResult`; a step that finally
fails is reported in ``PathResult.failure`` with its residual history, and
``PathResult.converged`` is False.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np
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
    predictor: bool = False
    max_iter: int = 25
    max_backtracks: int = 8
    eta: float = 0.5
    min_increment: float = 1e-4
    max_cuts: int = 8
    progress: bool = False

    def __post_init__(self) -> None:
        for name in ("rtol", "atol", "min_increment"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0 (got {getattr(self, name)})")
        if self.max_iter < 1:
            raise ValueError(f"max_iter must be >= 1 (got {self.max_iter})")


def _linsolve(A: sp.spmatrix, b: np.ndarray) -> np.ndarray:
    """Sparse LU (SuperLU); minimum-degree ordering on A^T + A with symmetric pivoting first
    (about 10x faster than COLAMD for shell tangents), COLAMD as fallback."""
    A = sp.csc_matrix(A)
    try:
        return spla.splu(A, permc_spec="MMD_AT_PLUS_A", options=dict(SymmetricMode=True)).solve(b)
    except RuntimeError:
        return spla.splu(A, permc_spec="COLAMD").solve(b)


def newton_step(problem: StaticProblem, q0: np.ndarray, s: float, opt: NewtonOptions) -> tuple[np.ndarray, StepInfo]:
    """Solve one load step from the initial guess ``q0``."""
    P, g, free = problem.constraints(s)
    PT = P.T.tocsr()
    z = np.asarray(q0, float)[free].copy()
    info = StepInfo(s, False, 0, [], [], [])
    q = P @ z + g
    r_ref = None
    scale = float(problem.reference_force(s)) if hasattr(problem, "reference_force") else 0.0
    for it in range(opt.max_iter + 1):
        t0 = time.perf_counter()
        try:
            E, R, K = problem.evaluate(q, s, 2)
        except (ValueError, FloatingPointError, ArithmeticError) as exc:
            info.message = f"evaluation failed: {type(exc).__name__}: {exc}"
            return q, info
        r = PT @ R
        info.time_assembly += time.perf_counter() - t0
        rn = float(np.linalg.norm(r))
        if not np.isfinite(rn) or not np.isfinite(E):
            info.message = "non-finite residual or energy"
            return q, info
        info.residuals.append(rn)
        if r_ref is None:
            r_ref = max(rn, scale)
        if (it > 0 and rn <= opt.rtol * r_ref) or rn <= opt.atol:
            info.converged = True
            info.iterations = it
            return q, info
        if it == opt.max_iter:
            break
        t0 = time.perf_counter()
        Kr = (PT @ K @ P).tocsc()
        try:
            dz = -_linsolve(Kr, r)
        except RuntimeError as exc:
            info.message = f"singular tangent: {exc}"
            return q, info
        info.time_solve += time.perf_counter() - t0
        info.energy_norms.append(abs(float(dz @ r)))
        alpha, phi0 = 1.0, float(dz @ r)
        for _ in range(opt.max_backtracks + 1):
            qt = P @ (z + alpha * dz) + g
            try:
                Et, Rt, _ = problem.evaluate(qt, s, 1)
                rt_vec = PT @ Rt
                rt = float(np.linalg.norm(rt_vec))
                phi = float(dz @ rt_vec)
                finite = np.isfinite(rt) and np.isfinite(Et)
            except (ValueError, FloatingPointError, ArithmeticError):
                finite = False
            if not finite:
                alpha *= 0.5
                continue
            # accept: the directional derivative dropped enough (or the residual decreased and the
            # energy did not rise); otherwise the secant zero of phi(alpha) = dz . r(alpha)
            if abs(phi) <= opt.eta * abs(phi0) or (rt < rn and Et <= E + 1e-4 * alpha * phi0):
                break
            denom = phi0 - phi
            a_new = alpha * phi0 / denom if denom != 0 else 0.5 * alpha
            alpha = float(np.clip(a_new, 0.1 * alpha, 0.9 * alpha)) if a_new < alpha else 0.5 * alpha
        else:
            info.message = "line search failed"
            info.step_lengths.append(alpha)
            return q, info
        info.step_lengths.append(alpha)
        z = z + alpha * dz
        q = P @ z + g
    info.iterations = opt.max_iter
    info.message = f"no convergence in {opt.max_iter} iterations"
    return q, info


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
    for s_target in loads:
        s_from = s_last if s_last is not None else s_target
        ds = s_target - s_from
        s_cur = s_from
        cuts = 0
        while True:
            s_try = s_target if abs(s_target - (s_cur + ds)) < 1e-14 * max(1.0, abs(s_target)) else s_cur + ds
            guess = q
            if opt.predictor and len(res.states) >= 2 and res.loads[-1] != res.loads[-2]:
                dq = res.states[-1] - res.states[-2]
                guess = q + dq * (s_try - res.loads[-1]) / (res.loads[-1] - res.loads[-2])
                if np.abs(s_try - s_cur) < abs(s_target - s_from) - 1e-14:
                    guess = q                   # sub-steps after a cut: no extrapolation
            qn, info = newton_step(problem, guess, s_try, opt)
            if not info.converged and guess is not q:
                qn, info = newton_step(problem, q, s_try, opt)
            info.message = (info.message + f" (increment cut {cuts}x)").strip() if cuts else info.message
            if info.converged:
                q, s_cur = qn, s_try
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
