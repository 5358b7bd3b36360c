"""Newton polish of a LAMMPS minimization: drive the forces to a tolerance where CG's line search stops.

LAMMPS' CG stops with "linesearch alpha is zero" once the energy no longer resolves its steps. In tube statics of
a few thousand atoms that happens at force norms of 1e-3 eV/A, where the tiny interlayer loads of armchair pairs are
not yet converged: a 10 nm LJ (15,15)@(20,20) box left 1.1e-3 eV/A and its pull-out amplitude 5 % high, the balance
of the spring's pull and the interlayer force 2-3 % off. The polish uses forces only: inexact Newton steps
``H s = f`` solved by conjugate gradients (the projected Hessian is positive definite at a minimum), with
Hessian-vector products from one-sided differences of the LAMMPS forces (``H v = -(f(x + h v) - f(x)) / h``), and
a step accepted only where it lowers the force norm. The rigid modes
along which the total force vanishes by construction (translations; the rotation about the axis where no hold acts
on it) are projected out of forces and products.

Unpreconditioned, the inner CG needs hundreds of products per step (the lattice's stiff bonds against its soft
bending). With a :class:`~cntatomistic.hessian.Preconditioner` (the scene's coloured sparse Hessian, about 200
force evaluations for 1300 atoms) it needs 5-20. :func:`cntatomistic.minimize.newton_minimize` relaxes the
(15,15)@(20,20) pair from its ideal lattice to ftol 1e-6 eV/A in 263 evaluations besides the Hessian's 206
(14 s), where LAMMPS' CG takes 4162 iterations (149 s).

Units: LAMMPS metal inside (A, eV/A); the returned norms in eV/A.
"""
from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PolishResult:
    """Forces before and after [eV/A] (2-norm, largest component, of the projected forces), Newton steps taken
    and force evaluations spent."""

    fnorm_before: float
    fmax_before: float
    fnorm: float
    fmax: float
    newton_steps: int
    evaluations: int


class ForceProbe:
    """The forces [eV/A, flat 3N, by atom id] of LAMMPS session ``S`` at displacements ``d`` [A] from its current
    positions, with the rigid modes (translations; the rotation about ``x`` with ``rotation_free``) and the modes
    ``deflate`` (columns, flat 3N) projected out.
    The image flags are scattered back with the positions: an atom wrapped by a trial keeps its image, so the
    unwrapped centres of mass (the holds' springs) do not jump. Counts its evaluations."""

    def __init__(self, S, rotation_free: bool = True, deflate: np.ndarray | None = None) -> None:
        from .hessian import rigid_modes

        self.lmp, self.n = S.lmp, S.n
        self.x0 = np.ctypeslib.as_array(self.lmp.gather_atoms("x", 1, 3)).astype(float)
        self.image = self.lmp.gather_atoms("image", 0, 1)
        self.modes = rigid_modes(self.x0.reshape(-1, 3), rotation_free)
        if deflate is not None:                      # further modes held out (the caller relaxes them apart)
            self.modes = np.linalg.qr(np.column_stack([self.modes, np.asarray(deflate).reshape(3 * self.n, -1)]))[0]
        self._buf = np.empty(3 * self.n)
        self.evaluations = 0

    def project(self, v: np.ndarray) -> np.ndarray:
        return v - self.modes @ (self.modes.T @ v)

    def raw(self, d: np.ndarray) -> np.ndarray:
        """The forces at ``x0 + d``, not projected."""
        self._buf[:] = self.x0 + d
        self.lmp.scatter_atoms("x", 1, 3, (ctypes.c_double * (3 * self.n)).from_buffer(self._buf))
        self.lmp.scatter_atoms("image", 0, 1, self.image)
        self.lmp.command("run 0 post no")
        self.evaluations += 1
        return np.ctypeslib.as_array(self.lmp.gather_atoms("f", 1, 3)).astype(float)

    def __call__(self, d: np.ndarray) -> np.ndarray:
        return self.project(self.raw(d))


def newton_polish(S, ftol: float, rotation_free: bool = True, max_evaluations: int = 1000,
                  probe: float = 1e-4, preconditioner=None, rtol: float = 1e-3,
                  deflate: np.ndarray | None = None) -> PolishResult:
    """Polish the current configuration of LAMMPS session ``S`` until the 2-norm of all forces is at most ``ftol``
    [eV/A] (LAMMPS' force tolerance) or ``max_evaluations`` force evaluations are spent; the best configuration
    stays.

    ``rotation_free``: project the rotation about the axis ``x`` out too (no hold acts on it: pull-out). ``probe``
    [A]: the largest atom displacement of a difference quotient. ``preconditioner``: a callable ``v -> M v``
    approximating the inverse Hessian [A^2/eV] (:class:`cntatomistic.hessian.Preconditioner`), for the inner
    CG (preconditioned CG then needs a few products per Newton step, where the plain one needs hundreds);
    ``rtol``: the inner CG's relative residual; ``deflate``: modes (columns) projected out of forces, products
    and preconditioned vectors, so that the steps leave them alone. Every fix of the session acts on the forces, as in its
    minimization; fixes that zero forces (held atoms) are not supported (their rows of the Hessian are zero;
    :func:`cntatomistic.tubes.tube_statics` polishes only where no atom is held)."""
    import scipy.sparse.linalg as sla

    if not ftol > 0:
        raise ValueError(f"ftol must be > 0 eV/A, got {ftol!r}")
    if max_evaluations < 2:
        raise ValueError(f"max_evaluations must be at least 2, got {max_evaluations!r}")
    forces = ForceProbe(S, rotation_free, deflate)
    n = forces.n
    M = None if preconditioner is None else sla.LinearOperator(
        (3 * n, 3 * n), matvec=lambda v: forces.project(preconditioner(v)), dtype=float)
    d = np.zeros(3 * n)
    f = forces(d)
    before = (float(np.linalg.norm(f)), float(np.abs(f).max()))
    steps = 0
    while np.linalg.norm(f) > ftol and forces.evaluations < max_evaluations:
        def hessian_vector(v: np.ndarray, d=d, f=f) -> np.ndarray:
            vmax = np.abs(v).max()
            if vmax == 0.0:
                return np.zeros_like(v)
            h = probe / vmax
            return -(forces(d + h * v) - f) / h

        A = sla.LinearOperator((3 * n, 3 * n), matvec=hessian_vector, dtype=float)
        budget = max(1, (max_evaluations - forces.evaluations) // 2)
        step = sla.cg(A, f, rtol=rtol, maxiter=min(300, budget), M=M)[0]
        for _ in range(6):                          # accept only a step that lowers the force norm
            trial = forces(d + step)
            if np.linalg.norm(trial) < np.linalg.norm(f):
                break
            step *= 0.5
        else:
            forces(d)                               # leave the session at the best configuration
            break
        d, f, steps = d + step, trial, steps + 1
    return PolishResult(*before, float(np.linalg.norm(f)), float(np.abs(f).max()), steps, forces.evaluations)


def session_preconditioner(S, rotation_free: bool = True, cutoff: float = 4.0):
    """A :class:`~cntatomistic.hessian.Preconditioner` from the coloured sparse Hessian (cut off at ``cutoff``
    [A]) of LAMMPS session ``S`` at its current positions (left as they were); returns it and the force
    evaluations spent. Every fix of the session enters the differences; the holds' springs, which couple whole
    walls, should be added exactly as rank-one terms (:meth:`~cntatomistic.hessian.Preconditioner.with_terms`)."""
    from .hessian import Preconditioner, coloured_hessian

    probe = ForceProbe(S, rotation_free)
    lo, hi, *_, periodicity, _ = S.lmp.extract_box()
    period = float(hi[0] - lo[0]) if periodicity[0] else None
    H, evaluations = coloured_hessian(probe.x0.reshape(-1, 3), probe.raw, cutoff, period)
    probe.raw(np.zeros(3 * probe.n))                # back to where it was
    return Preconditioner(H, probe.modes), evaluations + 1


def residual_forces(S) -> np.ndarray:
    """The forces left in LAMMPS session ``S`` [nN]: their 2-norm and largest component (thermo fnorm, fmax of
    the last run or minimization, every fix included)."""
    from .adapter import EV_PER_A_TO_NN

    return np.array([float(S.lmp.get_thermo(k)) for k in ("fnorm", "fmax")]) * EV_PER_A_TO_NN
