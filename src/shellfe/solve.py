"""Newton-Raphson with load stepping, backtracking line search and step cutting.

A :class:`StaticProblem` gives, for a load parameter ``s`` in [0, 1]
(or any monotone path), the constraints ``q = P z + g(s)`` and the total energy
``Pi(q; s)`` with gradient and tangent. :func:`solve_path` walks the load
steps; each step is solved by Newton's method on the free dofs ``z``:

* convergence: ``||r|| <= max(atol, rtol * r_ref)`` **and** the energy norm
  ``|dz . r| <= etol * e_ref`` of the last correction, with ``r_ref`` and
  ``e_ref`` the first residual / energy norm of the step (and ``atol``, an
  absolute force floor in the problem's units, nN for nanotubes);
* line search: a full step is taken when it lowers the residual norm or the
  energy (Armijo); otherwise the step is halved (at most ``max_backtracks``);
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
    rtol: float = 1e-9
    atol: float = 1e-10
    etol: float = 1e-16
    max_iter: int = 25
    max_backtracks: int = 8
    min_increment: float = 1e-4
    max_cuts: int = 8
    progress: bool = False

    def __post_init__(self) -> None:
        for name in ("rtol", "atol", "etol", "min_increment"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0 (got {getattr(self, name)})")
        if self.max_iter < 1:
            raise ValueError(f"max_iter must be >= 1 (got {self.max_iter})")


def _linsolve(A: sp.spmatrix, b: np.ndarray) -> np.ndarray:
    A = sp.csc_matrix(A)
    return spla.splu(A, permc_spec="COLAMD").solve(b)


def newton_step(problem: StaticProblem, q0: np.ndarray, s: float, opt: NewtonOptions) -> tuple[np.ndarray, StepInfo]:
    """Solve one load step from the initial guess ``q0``."""
    P, g, free = problem.constraints(s)
    PT = P.T.tocsr()
    z = np.asarray(q0, float)[free].copy()
    info = StepInfo(s, False, 0, [], [], [])
    q = P @ z + g
    r_ref = e_ref = None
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
            r_ref = rn
        if it > 0 and rn <= max(opt.atol, opt.rtol * r_ref) and info.energy_norms[-1] <= opt.etol * e_ref + 1e-300:
            info.converged = True
            info.iterations = it
            return q, info
        if rn <= opt.atol:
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
        en = abs(float(dz @ r))
        info.energy_norms.append(en)
        if e_ref is None:
            e_ref = en
        alpha = 1.0
        for _ in range(opt.max_backtracks + 1):
            qt = P @ (z + alpha * dz) + g
            try:
                Et, Rt, _ = problem.evaluate(qt, s, 1)
                rt = float(np.linalg.norm(PT @ Rt))
                ok = np.isfinite(rt) and (rt < rn or Et <= E + 1e-4 * alpha * float(dz @ r))
            except (ValueError, FloatingPointError, ArithmeticError):
                ok = False
            if ok:
                break
            alpha *= 0.5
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
               options: NewtonOptions | None = None,
               callback: Callable[[float, np.ndarray, StepInfo], None] | None = None) -> PathResult:
    """Walk the load values ``loads`` (monotone sequence); cut failing increments in half."""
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
    s_last = None
    for s_target in loads:
        s_from = s_last if s_last is not None else s_target
        ds = s_target - s_from
        s_cur = s_from
        cuts = 0
        while True:
            s_try = s_target if abs(s_target - (s_cur + ds)) < 1e-14 * max(1.0, abs(s_target)) else s_cur + ds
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
