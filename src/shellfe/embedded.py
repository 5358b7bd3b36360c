"""Pair interaction between points embedded in two shell walls (a discrete interaction, no contact law).

Each wall carries a cloud of material points at fixed reference coordinates ``t = (theta1 [nm], theta2 [rad])``
of its surface; they move with the wall: ``x = Rot(alpha) (X(t) + d(t; q)) + u e1``, with the wall's
displacement ``d`` linear in its dofs (``x = x0 + B q``, :meth:`shellfe.space.ShellSpace.point_operator`) and the
wall's frame ``(u [nm], alpha [rad])`` about ``+e1`` as in :mod:`shellfe.wallcontact`. Every pair of points,
one on each wall, closer than the potential's cutoff interacts through a central pair potential ``phi(r)``::

    Pi = sum_(a, b) w_a w_b phi(|x_b - x_a|)        [nN nm]

with weights ``w`` (1 when each point stands for one particle). Gradient and tangent are exact: the pair
Hessian ``phi'' n n^T + (phi'/r)(1 - n n^T)`` (``n`` the unit pair vector) assembled over the particles and
mapped to the walls' dofs, ``K = B^T H B``. The frame forces are ``dPi/du`` (the sum of the axial forces on a
wall's points) and ``dPi/dalpha`` (the sum of their moments about ``e1``).

The points are the particles' own positions, so the interaction is whatever the particles' potential gives:
the split of a periodic forcing between the walls, curvature, moire and coincidences of the two clouds'
harmonics come with it. The engine knows nothing of what the points are. An axially ``period`` [nm] makes the
pair search use the minimum image along ``e1`` (a periodic cell).
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sps
from scipy.spatial import cKDTree

from .space import ShellSpace

#: ``phi(r) -> (phi, phi', phi'')`` vectorized over r [nm]: [nN nm], [nN], [nN/nm]
PairFunction = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class PairPotential:
    """A central pair potential ``phi(r)`` cut at ``cutoff`` [nm] (``phi`` zero beyond it)."""

    function: PairFunction
    cutoff: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.cutoff) and self.cutoff > 0):
            raise ValueError(f"cutoff must be positive and finite (got {self.cutoff} nm)")


def lennard_jones(epsilon: float, sigma: float, cutoff: float, switch_on: float | None = None) -> PairPotential:
    """``4 epsilon [(sigma/r)^12 - (sigma/r)^6]`` (epsilon [nN nm], sigma [nm]) cut at ``cutoff`` [nm]: plainly,
    or, with ``switch_on`` [nm], times ``S = 1 - t^2 (3 - 2 t)``, ``t = (r - switch_on) / (cutoff - switch_on)``,
    between the two (the switch of AIREBO's LJ, from 2.16 sigma to 3 sigma in LAMMPS' ``pair_style airebo``)."""
    if not (epsilon > 0 and sigma > 0):
        raise ValueError(f"epsilon and sigma must be positive (got {epsilon} nN nm, {sigma} nm)")
    if switch_on is not None and not (0 < switch_on < cutoff):
        raise ValueError(f"switch_on must lie in (0, cutoff = {cutoff}) nm (got {switch_on} nm)")

    def lj(r):
        s6 = (sigma / r) ** 6
        s12 = s6 * s6
        return (4 * epsilon * (s12 - s6), 4 * epsilon * (-12 * s12 + 6 * s6) / r,
                4 * epsilon * (156 * s12 - 42 * s6) / r ** 2)

    if switch_on is None:
        return PairPotential(lj, cutoff)
    width = cutoff - switch_on

    def phi(r):
        v, dv, d2v = lj(r)
        t = np.clip((r - switch_on) / width, 0.0, 1.0)
        inside = (t > 0) & (t < 1)
        S = 1 - t * t * (3 - 2 * t)
        dS = np.where(inside, -6 * t * (1 - t) / width, 0.0)
        d2S = np.where(inside, -6 * (1 - 2 * t) / width ** 2, 0.0)
        return v * S, dv * S + v * dS, d2v * S + 2 * dv * dS + v * d2S

    return PairPotential(phi, cutoff)


def _rot(alpha: float) -> np.ndarray:
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _point_matrix(space: ShellSpace, t: np.ndarray) -> sps.csr_matrix:
    """(3m, n_dofs): the Cartesian displacement of each point ``t`` in turn from the space's dofs."""
    dofs, M = space.point_operator(t)
    m, _, k = M.shape
    rows = np.repeat(np.arange(3 * m).reshape(m, 3), k, axis=1).reshape(m, 3, k)
    cols = np.broadcast_to(dofs[:, None, :], (m, 3, k))
    return sps.csr_matrix((M.ravel(), (rows.ravel(), cols.ravel())), shape=(3 * m, space.n_dofs))


class EmbeddedCloud:
    """Points at reference coordinates ``t`` (m, 2) of one wall's ``space``, each with a weight (default 1).

    ``basis_signs`` (m,) of +1 or -1: the points form a two-point basis, and a second field ``s`` (an inner
    displacement) on ``inner_space`` (default ``space``; the same surface's parameters, e.g. a coarser mesh)
    moves them apart, ``x = X + B_u q_u +- B_s q_s``; the cloud's dofs are then ``(q_u, q_s)`` (:attr:`n_dofs`)."""

    def __init__(self, space: ShellSpace, t: np.ndarray, weights: np.ndarray | None = None,
                 basis_signs: np.ndarray | None = None, inner_space: ShellSpace | None = None) -> None:
        t = np.atleast_2d(np.asarray(t, float))
        if t.ndim != 2 or t.shape[1] != 2 or not np.isfinite(t).all():
            raise ValueError(f"t must be finite reference coordinates of shape (m, 2) (got {t.shape})")
        self.space, self.t = space, t
        self.weights = np.ones(len(t)) if weights is None else np.asarray(weights, float)
        if self.weights.shape != (len(t),):
            raise ValueError(f"weights needs one value per point ({len(t)}), got shape {self.weights.shape}")
        #: displacement operator: (3m, n_dofs), Cartesian components of each point in turn
        self.B = _point_matrix(space, t)
        m = len(t)
        if basis_signs is not None:
            sign = np.asarray(basis_signs, float)
            if sign.shape != (m,) or not np.all(np.abs(sign) == 1):
                raise ValueError(f"basis_signs needs +1 or -1 for each of the {m} points (got shape {sign.shape})")
            Bs = self.B if inner_space is None else _point_matrix(inner_space, t)
            self.B = sps.hstack([self.B, sps.diags(np.repeat(sign, 3)) @ Bs], format="csr")
        #: the cloud's dofs: the wall's, then (with ``basis_signs``) the inner field's
        self.n_dofs = self.B.shape[1]
        self.X = space.surface.evaluate(t).X

    def __len__(self) -> int:
        return len(self.t)

    def positions(self, q: np.ndarray, frame: tuple[float, float]) -> np.ndarray:
        """Current positions (m, 3) [nm] for the wall's dofs ``q`` and frame ``(u, alpha)``."""
        x = self.X + (self.B @ np.asarray(q, float)).reshape(-1, 3)
        u, alpha = frame
        if alpha:
            x = x @ _rot(alpha).T
        x[:, 0] += u
        return x


class EmbeddedPairTerm:
    """The interaction of two clouds (:class:`EmbeddedCloud`) through ``potential``; ``period`` [nm] or None."""

    def __init__(self, a: EmbeddedCloud, b: EmbeddedCloud, potential: PairPotential,
                 period: float | None = None) -> None:
        if period is not None and not (period > 2 * potential.cutoff):
            raise ValueError(f"period must exceed twice the cutoff ({2 * potential.cutoff} nm), got {period} nm")
        self.a, self.b, self.potential, self.period = a, b, potential, period

    def pairs(self, xa: np.ndarray, xb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Indices (i in a, j in b) of the pairs within the cutoff and their vectors ``x_b - x_a`` [nm]."""
        return pair_search(xa, xb, self.potential.cutoff, self.period)

    def evaluate(self, qa: np.ndarray, qb: np.ndarray, frame_a: tuple[float, float], frame_b: tuple[float, float],
                 order: int = 2) -> dict:
        """``energy`` [nN nm]; for ``order >= 1`` ``grad_a``, ``grad_b`` (dofs, [nN]), ``frame_a``, ``frame_b``
        ((dPi/du [nN], dPi/dalpha [nN nm]) of each wall); for ``order >= 2`` ``tangent`` (sparse, the dofs of a
        then of b, [nN/nm]) and ``n_pairs``."""
        A, Bc = self.a, self.b
        xa, xb = A.positions(qa, frame_a), Bc.positions(qb, frame_b)
        i, j, d = self.pairs(xa, xb)
        r = np.linalg.norm(d, axis=1)
        w = A.weights[i] * Bc.weights[j]
        e, de, d2e = self.potential.function(r)
        out: dict = {"energy": float(w @ e), "n_pairs": int(len(r))}
        if order < 1:
            return out
        n = d / r[:, None]
        fb = (w * de)[:, None] * n                        # dPi/dx_b of each pair (and -dPi/dx_a)
        ga = -np.stack([np.bincount(i, fb[:, c], len(A)) for c in range(3)], 1)
        gb = np.stack([np.bincount(j, fb[:, c], len(Bc)) for c in range(3)], 1)
        Ra, Rb = _rot(frame_a[1]), _rot(frame_b[1])
        out["grad_a"] = A.B.T @ (ga @ Ra).ravel()          # d x / d q = Rot B
        out["grad_b"] = Bc.B.T @ (gb @ Rb).ravel()
        out["frame_a"] = (float(ga[:, 0].sum()), float(np.sum(xa[:, 1] * ga[:, 2] - xa[:, 2] * ga[:, 1])))
        out["frame_b"] = (float(gb[:, 0].sum()), float(np.sum(xb[:, 1] * gb[:, 2] - xb[:, 2] * gb[:, 1])))
        if order < 2:
            return out
        nn = n[:, :, None] * n[:, None, :]
        H = (w * d2e)[:, None, None] * nn + (w * de / r)[:, None, None] * (np.eye(3) - nn)     # (p,3,3)
        ma = len(A)
        ia, jb = 3 * i[:, None] + np.arange(3), 3 * (ma + j)[:, None] + np.arange(3)   # the pair's position rows
        blocks = [(ia, ia, 1.0), (jb, jb, 1.0), (ia, jb, -1.0), (jb, ia, -1.0)]        # [H, -H; -H, H]
        rows = np.concatenate([np.broadcast_to(r_[:, :, None], H.shape).ravel() for r_, _, _ in blocks])
        cols = np.concatenate([np.broadcast_to(c_[:, None, :], H.shape).ravel() for _, c_, _ in blocks])
        vals = np.concatenate([sign * H.ravel() for _, _, sign in blocks])              # H is symmetric
        m = 3 * (ma + len(Bc))
        Hx = sps.csr_matrix((vals, (rows, cols)), shape=(m, m))
        Bfull = sps.block_diag([sps.kron(sps.eye(ma), Ra) @ A.B, sps.kron(sps.eye(len(Bc)), Rb) @ Bc.B], "csr")
        out["tangent"] = (Bfull.T @ Hx @ Bfull).tocsr()
        return out


def pair_search(xa: np.ndarray, xb: np.ndarray, rc: float, period: float | None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Indices (i in a, j in b) of the pairs of points closer than ``rc`` [nm] and their vectors ``x_b - x_a``;
    with an axial ``period`` [nm], by the minimum image along ``e1``."""
    if period is None:
        i, j = _sparse_pairs(cKDTree(xa), cKDTree(xb), rc)
        return i, j, xb[j] - xa[i]
    L = period
    lo = np.minimum(xa[:, 1:].min(0), xb[:, 1:].min(0)) - rc
    span = float(max(np.maximum(xa[:, 1:].max(0), xb[:, 1:].max(0)).max() - lo.min(), 0)) + 2 * rc
    box = np.array([L, 2 * span, 2 * span])

    def wrap(x):
        y = x.copy()
        y[:, 0] = np.mod(y[:, 0], L)
        y[y[:, 0] >= L, 0] = 0.0                     # mod of a tiny negative number can round to L
        y[:, 1:] -= lo.min()
        return y

    i, j = _sparse_pairs(cKDTree(wrap(xa), boxsize=box), cKDTree(wrap(xb), boxsize=box), rc)
    d = xb[j] - xa[i]
    d[:, 0] -= L * np.round(d[:, 0] / L)
    return i, j, d


def _sparse_pairs(ta: cKDTree, tb: cKDTree, rc: float) -> tuple[np.ndarray, np.ndarray]:
    sd = ta.sparse_distance_matrix(tb, rc, output_type="ndarray")
    return sd["i"].astype(np.int64), sd["j"].astype(np.int64)
