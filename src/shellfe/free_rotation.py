"""Pull-out with the walls free to turn (``WallsModel(relative_rotation="free")``): each wall's frame rotation about
the axis ``alpha_k`` [rad], but the outermost's (the gauge of the joint rotation, which has no energy), is an
unknown beside the elastic state, where the interaction's moment on that wall vanishes, ``M_k = dPi/dalpha_k = 0``.

The elastic fields keep their net rotation tied (:class:`~shellfe.walls.WallSystem`), so a wall turns by a rigid
motion of its frame, exactly. Turning it through its displacement field instead is a rotation to first order only
(``x = X + T u`` with the reference frame ``T``): it stretches the circumference, and the hoop stress of a wall
relaxed against its neighbour resists that with about the stress times the wall's area, far more than the
registry's own torsional stiffness (LJ between CNT(10,10) and CNT(15,15): the walls turned half as far as the
moment asks, and the pull-out force stayed 5 % low).

:class:`FreeRotation` is the walls with the turns appended to their dofs, a problem for
:func:`~shellfe.solve.solve_path` like any other: the gradient gains the moments, the tangent the columns
``d(grad, M)/dalpha`` by forward differences of the gradient (one more evaluation per free wall and tangent; the
block is symmetrized, since ``dM/dq = d grad/dalpha``, and its diagonal stiffened by :data:`TANGENT_MARGIN`). The
residual is exact, so the differences and the margin only set how fast Newton converges.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sps

from .linalg import KeptTangent
from .solve import NewtonOptions, PathResult, _extrapolate, newton_step, solve_path

#: the turn [rad] of the forward differences (the moments' curvature in the turn changes over 1e-2 rad)
PROBE = 1e-6
#: each free wall's moment is balanced to this share of the largest the walls felt held, at the held solution of
#: a step (beyond the solver's norm test, which leaves one moment at rtol times the force scale: 5 % of the moment
#: on CNT(10,10) in CNT(15,15))
MOMENT_RTOL = 1e-3
#: added to the turns' own stiffness in the tangent only, relative to it (the residual, so the solution, is
#: unchanged): where the registry has no torque the relaxed torsional stiffness is zero to rounding, and its sign
#: would decide between a cheap Newton step and the stabilized solver's shifts (KC z10-19: 50 times slower)
TANGENT_MARGIN = 1e-3


class FreeRotation:
    """``system`` (a :class:`~shellfe.walls.WallSystem`) with the frame rotations of its walls but the last as dofs
    ``q[system.n_dofs:]`` [rad] (see the module docstring)."""

    def __init__(self, system) -> None:
        self.system = system
        self.n_free = len(system.models) - 1
        self.n_dofs = system.n_dofs + self.n_free

    def reference_force(self, s: float) -> float:
        return self.system.reference_force(s)

    def split(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(the walls' elastic dofs, every wall's frame rotation [rad], the outermost's its current one)."""
        q = np.asarray(q, float)
        turns = self.system.frame_rotations.copy()
        turns[:self.n_free] = q[self.system.n_dofs:]
        return q[:self.system.n_dofs], turns

    def constraints(self, s: float):
        P, g, free = self.system.constraints(s)
        n, k = self.system.n_dofs, self.n_free
        return (sps.block_diag([P, sps.identity(k)], format="csr"), np.r_[g, np.zeros(k)],
                np.r_[free, n + np.arange(k)])

    def _at(self, q: np.ndarray, turns: np.ndarray, s: float, order: int):
        self.system.turn(turns)
        E, f, K, d = self.system.evaluate(q, s, order, details=True)
        return E, f, K, np.asarray(d["frame_forces"][:self.n_free, 1], float)

    def evaluate(self, q: np.ndarray, s: float, order: int):
        x, turns = self.split(q)
        E, f, K, M = self._at(x, turns, s, order)
        if order < 1:
            return E, None, None
        grad = np.r_[f, M]
        if order < 2:
            return E, grad, None
        cols, diag = [], np.empty((self.n_free, self.n_free))
        for j in range(self.n_free):                      # d(grad, M)/dalpha_j by forward differences
            t = turns.copy()
            t[j] += PROBE
            _, fj, _, Mj = self._at(x, t, s, 1)
            cols.append((fj - f) / PROBE)
            diag[:, j] = (Mj - M) / PROBE
        self.system.turn(turns)
        C = sps.csr_matrix(np.array(cols).T)
        D = 0.5 * (diag + diag.T)
        D = D + TANGENT_MARGIN * np.diag(np.abs(np.diag(D)))
        K = K if sps.issparse(K) else sps.csr_matrix(K)
        return E, grad, sps.bmat([[K, C], [C.T, sps.csr_matrix(D)]], format="csr")


def solve_free_path(system, loads, q0: np.ndarray, options: NewtonOptions | None = None,
                    s0: float = 0.0) -> tuple[PathResult, list[np.ndarray]]:
    """Walk ``loads`` from ``s0`` (``q0``: the walls' elastic state there) with the walls free to turn; (the path of
    elastic states, each step's frame rotations of every wall [rad]).

    Each step first solves the walls held at the turns extrapolated from the last two steps (the held solver's
    kept tangent: residual evaluations only), then Newton on :class:`FreeRotation` from there, where only the
    moments are left to balance. Straight from the last step, the turns' coupling to the walls made the full
    Newton stall on KC's lattice walls (25 iterations, 193 evaluations, before a cut)."""
    opt = options or NewtonOptions()
    quiet = dataclasses.replace(opt, progress=False)
    free = FreeRotation(system)
    res, turns = PathResult(), []
    q, s_prev = np.asarray(q0, float), float(s0)
    held_kept, free_kept = KeptTangent(), KeptTangent()
    history: list[tuple[float, np.ndarray]] = []
    scale = 0.0                                       # the largest moment the held walls felt so far
    bar = _bar(len(loads)) if opt.progress else None
    for s in (float(x) for x in loads):
        alpha = system.frame_rotations[:free.n_free].copy()
        if len(history) >= 2 and history[-1][0] != history[-2][0]:
            (s1, a1), (s2, a2) = history[-2], history[-1]
            alpha = a2 + (a2 - a1) * (s - s2) / (s2 - s1)
        system.turn(np.r_[alpha, system.frame_rotations[free.n_free:]])
        guess = _extrapolate(res.loads, res.states, s, q) if opt.predictor else q
        q_held, info = newton_step(system, guess, s, quiet, None, held_kept)
        spent = [info]
        if not info.converged:                          # an increment that needs cutting
            path = solve_path(system, [s], q0=q, options=quiet, s0=s_prev)
            spent += path.steps + ([path.failure] if path.failure is not None else [])
            if not path.converged:
                res.failure = path.failure
                break
            q_held = path.q
        z = np.r_[q_held, alpha]
        P_ext = free.constraints(s)[0]
        r = P_ext.T @ free.evaluate(z, s, 1)[1]        # the held state's residual: the moments are new in it
        scale = max(scale, float(np.abs(r[-free.n_free:]).max()))
        m_tol = max(MOMENT_RTOL * scale, 0.1 * opt.rtol * free.reference_force(s))
        info = dataclasses.replace(info, iterations=0, evaluations=1)
        spent.append(info)
        # the norm test alone would leave one moment at rtol times the force scale: it is tightened to the moment's
        step_opt = dataclasses.replace(quiet, rtol=min(quiet.rtol, m_tol / free.reference_force(s)))
        if not (float(np.linalg.norm(r)) <= quiet.rtol * free.reference_force(s)
                and np.abs(r[-free.n_free:]).max() <= m_tol):          # else balanced (no torque: zigzag walls)
            z0 = z
            z, info = newton_step(free, z0, s, step_opt, None, free_kept)
            spent.append(info)
            if not info.converged and step_opt.rtol < quiet.rtol:   # the tighter balance is below the noise
                z, info = newton_step(free, z0, s, quiet, None, free_kept)
                spent.append(info)
        if not info.converged:
            path = solve_path(free, [s], q0=np.r_[q_held, alpha], options=step_opt, s0=s)
            spent += path.steps + ([path.failure] if path.failure is not None else [])
            if not path.converged:
                res.failure = path.failure
                break
            z, info = path.q, path.steps[-1]
        q, full = free.split(z)
        system.turn(full)
        res.steps.append(dataclasses.replace(info, iterations=sum(x.iterations for x in spent),
                                             evaluations=sum(x.evaluations for x in spent)))
        res.states.append(q.copy())
        res.loads.append(s)
        turns.append(full)
        history.append((s, full[:free.n_free].copy()))
        s_prev = s
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return res, turns


def _bar(n: int):
    try:
        from tqdm.auto import tqdm
    except ImportError:  # progress is optional
        return None
    return tqdm(total=n, desc="load steps (walls free to turn)", leave=False)
