"""How the tube statics minimize: LAMMPS' CG, or Newton-Krylov preconditioned by a sparse Hessian.

* ``"cg"``: ``minimize`` (CG), then the Newton polish where it stops above ``ftol``
  (:func:`cntatomistic.polish.newton_polish`).
* ``"newton"``: Newton-Krylov steps preconditioned by the scene's coloured sparse Hessian
  (:func:`newton_minimize`), built once, at the first minimization, with the holds released (their springs
  enter it exactly, as rank-one terms). In pull-out the walls' relative rotation, which only the registry holds,
  is kept out of the Newton steps and relaxed apart by secant steps: full Newton steps along it overshot and
  stalled (LJ (6,6)@(11,11)). Where it stops above ``ftol`` this and every later minimization fall back to
  ``"cg"``.

Newton starts from the scene as built or as the last step left it (a CG-first escalation was tried: where 200
CG iterations left the scene, the rotation's force was most of what remained).

Measured side by side (``benchmarks/bench_statics.py``, ``docs/atomistic.md``): with AIREBO, the LJ
(15,15)@(20,20) short box (1260 atoms, 1e-6 eV/A) relaxes in 263 force evaluations besides the Hessian's 206,
where LAMMPS' CG takes 4162 iterations. With KC between REBO walls Newton reaches 6e-5 eV/A and no further
(the relative rotation of (6,6)@(11,11) keeps a force that does not fall as it turns; CG and the polish stop there
too), so ``tube_statics`` uses Newton by default only for periodic AIREBO scenes.

Units: LAMMPS metal (A, eV/A).
"""
from __future__ import annotations

import logging

import numpy as np

from .adapter import EV_PER_A_TO_NN
from .polish import ForceProbe, PolishResult, newton_polish, residual_forces, session_preconditioner

log = logging.getLogger("cntatomistic")

METHODS = ("cg", "newton")


def inner_rotation(S) -> np.ndarray:
    """The inner wall's rigid rotation about ``x`` (flat 3N, by atom id, [A/rad]): in pull-out, with the joint
    rotation free, the walls' relative rotation is held by the registry alone, the scene's softest mode."""
    x = S.positions()
    inner = S.types == 1
    m = np.zeros_like(x)
    m[inner, 1], m[inner, 2] = -x[inner, 2], x[inner, 1]
    return m.ravel()


def newton_minimize(S, ftol: float, preconditioner, rotation_free: bool = True, max_evaluations: int = 2000,
                    soft: np.ndarray | None = None, rounds: int = 30, largest: float = 0.2,
                    step: float = 1e-3) -> PolishResult:
    """Minimize LAMMPS session ``S`` to force 2-norm ``ftol`` [eV/A] by Newton-Krylov steps preconditioned by
    ``preconditioner`` (:func:`cntatomistic.polish.newton_polish`, inner relative residual 1e-2). With a ``soft``
    mode (flat 3N) the Newton steps leave it alone, and in turns (at most ``rounds``) a secant step along it
    relaxes the force the mode feels once the rest is relaxed, at most ``largest`` [A] per atom (the first from
    its rigid curvature, by a difference of ``step`` [A]). Along the walls' relative rotation in pull-out, which
    only the registry holds, full Newton steps overshoot and the force norm stops falling. Returns where it
    stopped (the caller falls back to CG above ``ftol``)."""
    if soft is None:
        return newton_polish(S, ftol, rotation_free, max_evaluations, preconditioner=preconditioner, rtol=1e-2)
    m = soft / np.abs(soft).max()                  # [A per unit]: one unit moves the farthest atom 1 A
    f = ForceProbe(S, rotation_free)(np.zeros(3 * S.n))
    before, spent, steps, history = (float(np.linalg.norm(f)), float(np.abs(f).max())), 1, 0, []
    for _ in range(rounds):
        r = newton_polish(S, 0.5 * ftol, rotation_free, max(2, max_evaluations - spent),
                          preconditioner=preconditioner, rtol=1e-2, deflate=m)
        probe = ForceProbe(S, rotation_free)
        f = probe(np.zeros(3 * S.n))
        steps += r.newton_steps
        if np.linalg.norm(f) <= ftol or spent + r.evaluations + 1 >= max_evaluations:
            spent += r.evaluations + probe.evaluations
            break
        g = float(f @ m)                            # the relaxed force along the mode [eV/A]
        k = (-(g - history[-1][1]) / history[-1][0]) if history and history[-1][0] else None
        if k is None:                               # the rigid curvature: an upper bound of the relaxed one
            k = -float((probe(step * m) - f) @ m) / step
        if k > 0:
            alpha = float(np.clip(g / k, -largest, largest))
        else:                                       # the relaxed curvature is negative: away from a maximum
            alpha = float(np.sign(g) * min(2.0 * abs(history[-1][0]) if history else step, largest))
        probe(alpha * m)                            # the session stays there; the next round relaxes the rest
        spent += r.evaluations + probe.evaluations
        history.append((alpha, g))
    return PolishResult(*before, float(np.linalg.norm(f)), float(np.abs(f).max()), steps, spent)


class Minimizer:
    """Minimize LAMMPS session ``S`` to force 2-norm ``ftol`` [eV/A] by ``method`` (one of :data:`METHODS`);
    ``hold`` (an :class:`~cntatomistic.holds.AxialHold` or :class:`~cntatomistic.holds.TwistHold`, or None)
    is what loads the scene, ``rotation_free`` whether the rotation about the axis is free (pull-out)."""

    def __init__(self, S, method: str, ftol: float, max_iter: int, polish: bool, hold=None,
                 rotation_free: bool = True) -> None:
        if method not in METHODS:
            raise ValueError(f"minimizer must be one of {METHODS}, got {method!r}")
        if method != "cg" and hold is None:
            raise ValueError(f"minimizer={method!r} needs a hold (loading='distributed'): held atoms keep zero forces")
        self.S, self.method, self.ftol, self.max_iter, self.polish = S, method, ftol, max_iter, polish
        self.hold, self.rotation_free = hold, rotation_free
        self.preconditioner = None
        self.polished: list[int] = []
        self.newton = dict(minimizations=0, evaluations=0, hessian=0, fallbacks=0)

    def _converged(self) -> bool:
        return residual_forces(self.S)[0] <= self.ftol * EV_PER_A_TO_NN

    def _cg(self, iterations: int) -> None:
        self.S.cmd(f"minimize 0.0 {self.ftol} {iterations} {10 * iterations}")

    def _newton(self, target: float) -> bool:
        if self.preconditioner is None:
            self.hold.release()
            self.preconditioner, self.newton["hessian"] = session_preconditioner(self.S, self.rotation_free)
            self.hold.apply(target)
        r = newton_minimize(self.S, self.ftol, self.preconditioner.with_terms(self.hold.rank_one()),
                            rotation_free=self.rotation_free,
                            soft=inner_rotation(self.S) if self.rotation_free else None)
        self.newton["minimizations"] += 1
        self.newton["evaluations"] += r.evaluations
        log.info("Newton-Krylov: force norm %.3g -> %.3g eV/A in %d steps, %d force evaluations",
                 r.fnorm_before, r.fnorm, r.newton_steps, r.evaluations)
        self.S.lmp.command("run 0 post no")                    # thermo (fnorm) of where it stopped
        if r.fnorm <= self.ftol:
            return True
        self.newton["fallbacks"] += 1
        return False

    def __call__(self, target: float) -> None:
        """Minimize with the hold at ``target`` (its step: [nm] or [rad]) applied."""
        if self.method == "newton" and not self.newton["fallbacks"] and self._newton(target):
            return
        self._cg(self.max_iter)
        if self.polish and not self._converged():
            self.polished.append(newton_polish(self.S, self.ftol, rotation_free=self.rotation_free).evaluations)

    def describe_polish(self, minimizations: int) -> str:
        """How many of ``minimizations`` the polish took on, for the dataset's attributes."""
        if not self.polish:
            return "off"
        return f"{len(self.polished)} of {minimizations} minimizations polished, {sum(self.polished)} force evaluations"

    def describe(self) -> str:
        """What was done, for the dataset's attributes."""
        if self.method == "cg":
            return "cg"
        n = self.newton
        return (f"newton: Newton-Krylov preconditioned by the coloured sparse Hessian; {n['minimizations']} Newton "
                f"minimizations, {n['evaluations']} force evaluations, the Hessian {n['hessian']}, "
                f"{n['fallbacks']} fallbacks to CG")
