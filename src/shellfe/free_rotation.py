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
block is symmetrized, since ``dM/dq = d grad/dalpha``). The residual is exact, so the differences only set how
fast Newton converges.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sps

#: the turn [rad] of the forward differences (the moments' curvature in the turn changes over 1e-2 rad)
PROBE = 1e-6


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
        K = K if sps.issparse(K) else sps.csr_matrix(K)
        return E, grad, sps.bmat([[K, C], [C.T, sps.csr_matrix(D)]], format="csr")
