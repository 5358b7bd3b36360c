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

import logging
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .problem import StaticProblem  # noqa: F401  (the protocol the solver walks)
from .linalg import KeptTangent, ReducedTangent, reduce_tangent  # noqa: F401  (reduce_tangent: this module's API)


log = logging.getLogger("shellfe.solve")   #: INFO per converged load step, WARNING per failed one (quiet by default)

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

    def to_dataset(self, coord: str, values, max_iter: int, force_units: str = "1", coord_attrs=None):
        """The converged steps as a labeled dataset (:func:`shellfe.results.path_dataset`)."""
        from .results import path_dataset

        return path_dataset(self, coord, values, max_iter, force_units, coord_attrs)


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


def _shifted_direction(Kred: "ReducedTangent", r: np.ndarray, mu: float, opt: "NewtonOptions", info: "StepInfo", n_neg=0):
    """Descent direction from ``K_r + mu D``, ``mu = shift_start * 10^k >= mu`` (or :meth:`ReducedTangent.shift_estimate`
    for ``n_neg`` negative pivots), positive definite (inertia 0) with ``dz . r < 0``; (dz, mu) or (None, mu)."""
    mu = max(mu, opt.shift_start, (Kred.shift_estimate(n_neg) if n_neg > 0 else None) or 0.0)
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
            # the last factorization goes before the next is made (a large tangent's factors are gigabytes)
            Kr = Kr_kept = None
            if kept is not None:
                kept.K = kept.Kr = None           # (kept.keep below stores the new one; its statistics stay)
            Kr = ReducedTangent(PT, K, P)
            K = None                  # reduced: the assembled tangent is no longer needed in this iteration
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
            dz, mu = _shifted_direction(Kr, r, mu_last / 10, opt, info, n_neg)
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
                log.warning("load step to %.6g did not converge: %s (residuals %s)", s_target, info.message,
                            [f"{r:.3g}" for r in info.residuals])
                if bar is not None:
                    bar.close()
                return res
            ds *= 0.5
        res.steps.append(info)
        res.states.append(q.copy())
        res.loads.append(s_target)
        s_last = s_target
        log.info("load step %d to %.6g: %d iterations, %d evaluations, residual %.3g, %d negative pivots",
                 len(res.steps), s_target, info.iterations, info.evaluations, info.residuals[-1], info.negative_pivots)
        if callback is not None:
            callback(s_target, q, info)
        if bar is not None:
            bar.update(1)
            bar.set_postfix(it=info.iterations, r=f"{info.residuals[-1]:.2e}")
    if bar is not None:
        bar.close()
    return res
