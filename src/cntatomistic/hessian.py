"""A sparse Hessian of a LAMMPS scene by coloured finite differences, and the preconditioner made from it.

The stiffness of a carbon lattice is short-ranged: REBO couples atoms up to three bonds apart, and the
interlayer potentials are stiffest at the nearest interlayer neighbours (0.34 nm). Atoms farther apart than
twice a ``cutoff`` share no row of the cut-off Hessian, so all of them can be displaced at once and each
column read from the force change near its own atom (Curtis-Powell-Reid colouring): a whole tube pair's
Hessian costs ``3 x colours`` force evaluations (about 200 for 2.2 nm of a (15,15)@(20,20) pair, 68 colours
at 0.4 nm), not ``3 N``. Couplings beyond the cutoff (LJ's tail, the holds' whole-wall springs) are aliased
into the entries kept or dropped: the matrix is a preconditioner, not the Hessian. The holds' springs enter
exactly as rank-one terms (Sherman-Morrison-Woodbury).

Units: LAMMPS metal (A, eV/A, eV/A^2).
"""
from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from scipy.spatial import cKDTree


def _tree(positions: np.ndarray, period: float | None) -> cKDTree:
    """A KD-tree of ``positions`` [A], periodic along ``x`` with ``period`` [A] where given."""
    p = np.asarray(positions, float).copy()
    span = float(np.ptp(p, axis=0).max()) + 1.0
    p -= p.min(axis=0)
    if period is None:
        return cKDTree(p)
    p[:, 0] = np.mod(p[:, 0], period)
    return cKDTree(p, boxsize=[period, 4.0 * span, 4.0 * span])


def colouring(positions: np.ndarray, separation: float, period: float | None = None) -> np.ndarray:
    """A colour per atom such that atoms of one colour are at least ``separation`` [A] apart (greedy, in atom
    order; minimum image along ``x`` where ``period`` [A] is given)."""
    if not separation > 0:
        raise ValueError(f"separation must be > 0 A, got {separation!r}")
    n = len(positions)
    pairs = _tree(positions, period).query_pairs(separation, output_type="ndarray")
    adj = sp.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)).tocsr()
    adj = (adj + adj.T).tocsr()
    colour = np.full(n, -1)
    for i in range(n):                   # set-up, once per Hessian: O(N x neighbours)
        taken = set(colour[adj.indices[adj.indptr[i]:adj.indptr[i + 1]]].tolist())
        c = 0
        while c in taken:
            c += 1
        colour[i] = c
    return colour


def coloured_hessian(positions: np.ndarray, forces: Callable[[np.ndarray], np.ndarray], cutoff: float = 4.0,
                     period: float | None = None, step: float = 1e-3, central: bool = False) -> tuple[sp.csr_matrix, int]:
    """The Hessian [eV/A^2] of the scene whose forces [eV/A, flat, 3N] at displacement ``d`` (flat, [A]) are
    ``forces(d)``, cut off at atom distance ``cutoff`` [A], by one-sided (``central``: central) differences of step
    ``step`` [A] of colour groups displaced together, symmetrized. Returns it and the force evaluations spent."""
    if not cutoff > 0 or not step > 0:
        raise ValueError(f"cutoff and step must be > 0 A, got {cutoff!r}, {step!r}")
    x = np.asarray(positions, float)
    n = len(x)
    colour = colouring(x, 2.0 * cutoff, period)
    pairs = _tree(x, period).query_pairs(cutoff, output_type="ndarray")
    rows = np.concatenate([pairs[:, 0], pairs[:, 1], np.arange(n)])     # atom k feels atom j
    cols = np.concatenate([pairs[:, 1], pairs[:, 0], np.arange(n)])
    f0 = None if central else forces(np.zeros(3 * n))
    r_all, c_all, v_all = [], [], []
    for c in range(int(colour.max()) + 1):
        mine = colour[cols] == c
        k, j = rows[mine], cols[mine]
        for a in range(3):
            d = np.zeros(3 * n)
            d[3 * np.flatnonzero(colour == c) + a] = step
            column = (-(forces(d) - forces(-d)) / (2 * step) if central else -(forces(d) - f0) / step)
            for b in range(3):
                r_all.append(3 * k + b)
                c_all.append(3 * j + a)
                v_all.append(column[3 * k + b])
    H = sp.coo_matrix((np.concatenate(v_all), (np.concatenate(r_all), np.concatenate(c_all))),
                      shape=(3 * n, 3 * n)).tocsr()
    return (0.5 * (H + H.T)).tocsr(), 3 * (int(colour.max()) + 1) * (2 if central else 1) + (0 if central else 1)


def rigid_modes(positions: np.ndarray, rotation: bool) -> np.ndarray:
    """An orthonormal basis (3N x 3 or 4) of the rigid translations and, with ``rotation``, the rotation about
    ``x``: the modes along which the forces of a free scene vanish by construction."""
    x = np.asarray(positions, float)
    n = len(x)
    modes = [np.tile(e, n) for e in np.eye(3)]
    if rotation:
        rot = np.zeros((n, 3))
        rot[:, 1], rot[:, 2] = -x[:, 2], x[:, 1]
        modes.append(rot.ravel())
    return np.linalg.qr(np.array(modes).T)[0]


class Preconditioner:
    """``v -> P (H + shift I + sum_k s_k g_k g_k^T)^-1 v`` with ``P`` the projection off ``modes``: one sparse LU
    of the shifted Hessian ``H`` [eV/A^2], and the rank-one terms ``(s_k [eV/A^2], g_k [3N, 1/1])`` of the holds
    by Woodbury (:meth:`with_terms`, cheap to renew when a hold moves)."""

    def __init__(self, H: sp.spmatrix, modes: np.ndarray, shift: float = 1e-3) -> None:
        if not shift > 0:
            raise ValueError(f"shift must be > 0 eV/A^2, got {shift!r}")
        self.lu = sla.splu(sp.csc_matrix(H + shift * sp.identity(H.shape[0])))
        self.modes = np.asarray(modes)
        self.with_terms(())

    def project(self, v: np.ndarray) -> np.ndarray:
        return v - self.modes @ (self.modes.T @ v)

    def with_terms(self, terms: Sequence[tuple[float, np.ndarray]]) -> "Preconditioner":
        """Set the rank-one terms (replacing any before); returns self."""
        G = np.array([g for _, g in terms]).T.reshape(self.lu.shape[0], -1)
        self.G, self.Z = G, (self.lu.solve(G) if G.size else G)
        s = np.array([k for k, _ in terms], float)
        self.small = np.diag(1.0 / s) + G.T @ self.Z if G.size else None
        return self

    def __call__(self, v: np.ndarray) -> np.ndarray:
        y = self.lu.solve(np.asarray(v, float))
        if self.small is not None:
            y = y - self.Z @ np.linalg.solve(self.small, self.G.T @ y)
        return self.project(y)
