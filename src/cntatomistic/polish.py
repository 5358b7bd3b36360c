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


def newton_polish(S, ftol: float, rotation_free: bool = True, max_evaluations: int = 1000,
                  probe: float = 1e-4) -> PolishResult:
    """Polish the current configuration of LAMMPS session ``S`` until the 2-norm of all forces is at most ``ftol``
    [eV/A] (LAMMPS' force tolerance) or ``max_evaluations`` force evaluations are spent; the best configuration
    stays.

    ``rotation_free``: project the rotation about the axis ``x`` out too (no hold acts on it: pull-out). ``probe``
    [A]: the largest atom displacement of a difference quotient. Every fix of the session acts on the forces, as
    in its minimization; fixes that zero forces (held atoms) are not supported (their rows of the Hessian are
    zero; :func:`cntatomistic.tubes.tube_statics` polishes only where no atom is held)."""
    import scipy.sparse.linalg as sla

    if not ftol > 0:
        raise ValueError(f"ftol must be > 0 eV/A, got {ftol!r}")
    if max_evaluations < 2:
        raise ValueError(f"max_evaluations must be at least 2, got {max_evaluations!r}")
    lmp, n = S.lmp, S.n
    x0 = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3)).astype(float)
    image = lmp.gather_atoms("image", 0, 1)          # scattered back: an atom wrapped by a trial keeps its image
    buf = np.empty(3 * n)
    count = [0]

    def forces(d: np.ndarray) -> np.ndarray:
        buf[:] = x0 + d
        lmp.scatter_atoms("x", 1, 3, (ctypes.c_double * (3 * n)).from_buffer(buf))
        lmp.scatter_atoms("image", 0, 1, image)
        lmp.command("run 0 post no")
        count[0] += 1
        return project(np.ctypeslib.as_array(lmp.gather_atoms("f", 1, 3)).astype(float))

    xyz = x0.reshape(-1, 3)
    modes = [np.tile(e, n) for e in np.eye(3)]
    if rotation_free:
        rot = np.zeros((n, 3))
        rot[:, 1], rot[:, 2] = -xyz[:, 2], xyz[:, 1]
        modes.append(rot.ravel())
    Q = np.linalg.qr(np.array(modes).T)[0]

    def project(v: np.ndarray) -> np.ndarray:
        return v - Q @ (Q.T @ v)

    d = np.zeros(3 * n)
    f = forces(d)
    before = (float(np.linalg.norm(f)), float(np.abs(f).max()))
    steps = 0
    while np.linalg.norm(f) > ftol and count[0] < max_evaluations:
        def hessian_vector(v: np.ndarray, d=d, f=f) -> np.ndarray:
            vmax = np.abs(v).max()
            if vmax == 0.0:
                return np.zeros_like(v)
            h = probe / vmax
            return -(forces(d + h * v) - f) / h

        A = sla.LinearOperator((3 * n, 3 * n), matvec=hessian_vector, dtype=float)
        budget = max(1, (max_evaluations - count[0]) // 2)
        step = sla.cg(A, f, rtol=1e-3, maxiter=min(300, budget))[0]
        for _ in range(6):                          # accept only a step that lowers the force norm
            trial = forces(d + step)
            if np.linalg.norm(trial) < np.linalg.norm(f):
                break
            step *= 0.5
        else:
            forces(d)                               # leave the session at the best configuration
            break
        d, f, steps = d + step, trial, steps + 1
    return PolishResult(*before, float(np.linalg.norm(f)), float(np.abs(f).max()), steps, count[0])


def residual_forces(S) -> np.ndarray:
    """The forces left in LAMMPS session ``S`` [nN]: their 2-norm and largest component (thermo fnorm, fmax of
    the last run or minimization, every fix included)."""
    from .adapter import EV_PER_A_TO_NN

    return np.array([float(S.lmp.get_thermo(k)) for k in ("fnorm", "fmax")]) * EV_PER_A_TO_NN
