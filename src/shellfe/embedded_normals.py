"""Pair sums whose potential depends on each point's normal (e.g. registry-dependent interlayer potentials).

Each embedded point ``a`` (:class:`shellfe.embedded.EmbeddedCloud`) gets a normal from three neighbour points of
its own wall, the plane through them: ``n_a = c / |c|``, ``c = (x_2 - x_1) x (x_3 - x_1)`` (its sign does not
matter to a potential of ``(n . d)^2``). A pair ``(a, b)`` on two walls, ``d = x_b - x_a``, has the energy
``phi(r, p_a, p_b)`` with ``r = |d|``, ``p_a = n_a . d``, ``p_b = n_b . d``.

Gradient and tangent are exact: per pair the derivatives in ``y = (d, n_a, n_b)`` from those of ``phi`` in
``(r, p_a, p_b)``; the normals' first derivatives ``dn = P dc`` (``P = (1 - n n^T) / |c|``) map them to the
neighbours' positions, and each point's normal-curvature term ``g_n . d2n`` (its 9 x 9 block over its three
neighbours) completes the tangent; positions map to the walls' dofs through each cloud's ``B``. The frame forces
follow from the positions' gradient (a normal moves with its neighbours).
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sps

from .embedded import EmbeddedCloud, _rot, pair_search

#: ``phi(r, p_a, p_b) -> (phi, dphi (n, 3), d2phi (n, 3, 3))``, derivatives in (r, p_a, p_b); [nN nm], nm
NormalPairFunction = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class NormalPairPotential:
    """A pair potential of ``(r, n_a . d, n_b . d)`` cut at ``cutoff`` [nm]."""

    function: NormalPairFunction
    cutoff: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.cutoff) and self.cutoff > 0):
            raise ValueError(f"cutoff must be positive and finite (got {self.cutoff} nm)")


def _cross_matrix(v: np.ndarray) -> np.ndarray:
    """``[v]_x`` with ``[v]_x w = v x w``, for rows of v (m, 3) -> (m, 3, 3)."""
    z = np.zeros(len(v))
    return np.stack([np.stack([z, -v[:, 2], v[:, 1]], -1), np.stack([v[:, 2], z, -v[:, 0]], -1),
                     np.stack([-v[:, 1], v[:, 0], z], -1)], 1)


def normals(x: np.ndarray, nb: np.ndarray, period: float | None) -> dict:
    """Normals of the points ``x`` (m, 3) from their neighbours ``nb`` (m, 3) and what their derivatives need."""
    x1, x2, x3 = x[nb[:, 0]], x[nb[:, 1]], x[nb[:, 2]]
    u, w = x2 - x1, x3 - x1
    if period is not None:                       # minimum image along the axis of a periodic cell
        u[:, 0] -= period * np.round(u[:, 0] / period)
        w[:, 0] -= period * np.round(w[:, 0] / period)
    c = np.cross(u, w)
    s = np.linalg.norm(c, axis=1)
    n = c / s[:, None]
    P = (np.eye(3) - n[:, :, None] * n[:, None, :]) / s[:, None, None]
    A2, A3 = -_cross_matrix(w), _cross_matrix(u)             # dc = A1 dx1 + A2 dx2 + A3 dx3
    C = np.concatenate([-(A2 + A3), A2, A3], axis=2)          # (m, 3, 9)
    return {"n": n, "s": s, "P": P, "C": C, "u": u, "w": w}


def normal_curvature(geo: dict, g: np.ndarray) -> np.ndarray:
    """Per point the 9 x 9 Hessian of ``g . n`` over its three neighbours' positions (``g`` (m, 3) held)."""
    n, s, P, C = geo["n"], geo["s"], geo["P"], geo["C"]
    h = np.einsum("mij,mj->mi", P, g)                         # P g
    a = np.einsum("mki,mk->mi", C, h)                          # C^T P g
    b = np.einsum("mki,mk->mi", C, n)                          # C^T n
    gn = np.einsum("mi,mi->m", g, n)
    Ct = C.transpose(0, 2, 1)
    CPC = Ct @ P @ C
    M = -(a[:, :, None] * b[:, None, :] + b[:, :, None] * a[:, None, :]) / s[:, None, None]
    M -= (gn / s)[:, None, None] * CPC
    eye = np.eye(3)
    Du = np.concatenate([-eye, eye, 0 * eye], 1)               # du = Du dx (3 x 9)
    Dw = np.concatenate([-eye, 0 * eye, eye], 1)
    Q = -(Du.T @ _cross_matrix(h) @ Dw)                       # h . (du x dw) = dx^T Q dx
    return M + Q + Q.transpose(0, 2, 1)


class NormalPairTerm:
    """The interaction of two clouds through a :class:`NormalPairPotential`; ``neighbours_a``, ``neighbours_b``
    (m, 3): each point's three neighbours on its own wall (indices into its cloud); ``period`` [nm] or None."""

    def __init__(self, a: EmbeddedCloud, b: EmbeddedCloud, neighbours_a: np.ndarray, neighbours_b: np.ndarray,
                 potential: NormalPairPotential, period: float | None = None) -> None:
        for name, cl, nb in (("neighbours_a", a, neighbours_a), ("neighbours_b", b, neighbours_b)):
            nb = np.asarray(nb)
            if nb.shape != (len(cl), 3) or nb.min() < 0 or nb.max() >= len(cl):
                raise ValueError(f"{name} needs three neighbour indices per point, shape ({len(cl)}, 3) in "
                                 f"[0, {len(cl)}); got shape {nb.shape}")
        if period is not None and not (period > 2 * potential.cutoff):
            raise ValueError(f"period must exceed twice the cutoff ({2 * potential.cutoff} nm), got {period} nm")
        self.a, self.b, self.potential, self.period = a, b, potential, period
        self.nb = (np.asarray(neighbours_a, int), np.asarray(neighbours_b, int))

    def evaluate(self, qa: np.ndarray, qb: np.ndarray, frame_a: tuple[float, float], frame_b: tuple[float, float],
                 order: int = 2) -> dict:
        """As :meth:`shellfe.embedded.EmbeddedPairTerm.evaluate`."""
        A, B = self.a, self.b
        xa, xb = A.positions(qa, frame_a), B.positions(qb, frame_b)
        ga_, gb_ = normals(xa, self.nb[0], self.period), normals(xb, self.nb[1], self.period)
        i, j, d = pair_search(xa, xb, self.potential.cutoff, self.period)
        na, nb = ga_["n"][i], gb_["n"][j]
        r = np.linalg.norm(d, axis=1)
        pa, pb = np.einsum("pi,pi->p", na, d), np.einsum("pi,pi->p", nb, d)
        e, de, d2e = self.potential.function(r, pa, pb)
        out: dict = {"energy": float(e.sum()), "n_pairs": int(len(r))}
        if order < 1:
            return out
        dhat = d / r[:, None]
        z = np.zeros_like(d)
        # gradients of (r, p_a, p_b) in y = (d, n_a, n_b): (p, 3 scalars, 9)
        S = np.stack([np.concatenate([dhat, z, z], 1), np.concatenate([na, d, z], 1),
                      np.concatenate([nb, z, d], 1)], 1)
        gy = np.einsum("pk,pki->pi", de, S)                    # (p, 9)
        ma, mb = len(A), len(B)
        gx = [np.zeros((ma, 3)), np.zeros((mb, 3))]
        gn = [np.zeros((ma, 3)), np.zeros((mb, 3))]
        for c in range(3):
            gx[0][:, c] -= np.bincount(i, gy[:, c], ma)
            gx[1][:, c] += np.bincount(j, gy[:, c], mb)
            gn[0][:, c] += np.bincount(i, gy[:, 3 + c], ma)
            gn[1][:, c] += np.bincount(j, gy[:, 6 + c], mb)
        gpos = []
        for k, (geo, nbk, m) in enumerate(((ga_, self.nb[0], ma), (gb_, self.nb[1], mb))):
            Jt = (geo["C"].transpose(0, 2, 1) @ (geo["P"] @ gn[k][:, :, None]))[:, :, 0].reshape(m, 3, 3)  # J^T g_n
            g = gx[k].copy()
            for c in range(3):
                np.add.at(g, nbk[:, c], Jt[:, c])
            gpos.append(g)
        Ra, Rb = _rot(frame_a[1]), _rot(frame_b[1])
        out["grad_a"] = A.B.T @ (gpos[0] @ Ra).ravel()
        out["grad_b"] = B.B.T @ (gpos[1] @ Rb).ravel()
        out["frame_a"] = (float(gpos[0][:, 0].sum()),
                          float(np.sum(xa[:, 1] * gpos[0][:, 2] - xa[:, 2] * gpos[0][:, 1])))
        out["frame_b"] = (float(gpos[1][:, 0].sum()),
                          float(np.sum(xb[:, 1] * gpos[1][:, 2] - xb[:, 2] * gpos[1][:, 1])))
        if order < 2:
            return out
        # Hessian in y per pair: sum_kl d2e_kl S_k S_l^T + de_r d2r + de_pa d2pa + de_pb d2pb
        Hy = S.transpose(0, 2, 1) @ (d2e @ S)
        Hy[:, :3, :3] += (de[:, 0] / r)[:, None, None] * (np.eye(3) - dhat[:, :, None] * dhat[:, None, :])
        Hy[:, 0:3, 3:6] += de[:, 1, None, None] * np.eye(3)
        Hy[:, 3:6, 0:3] += de[:, 1, None, None] * np.eye(3)
        Hy[:, 0:3, 6:9] += de[:, 2, None, None] * np.eye(3)
        Hy[:, 6:9, 0:3] += de[:, 2, None, None] * np.eye(3)
        # to the points' (x, n) variables: v = (x_a, n_a, x_b, n_b), d = x_b - x_a
        T = np.zeros((9, 12))
        T[0:3, 0:3], T[0:3, 6:9], T[3:6, 3:6], T[6:9, 9:12] = -np.eye(3), np.eye(3), np.eye(3), np.eye(3)
        Hv = T.T @ Hy @ T                                       # (p, 12, 12)
        # (x, n) variables of a point: 6 per point, wall a first
        base = np.concatenate([6 * i[:, None] + np.arange(6), 6 * (ma + j)[:, None] + np.arange(6)], 1)
        rows = np.broadcast_to(base[:, :, None], Hv.shape).ravel()
        cols = np.broadcast_to(base[:, None, :], Hv.shape).ravel()
        nv = 6 * (ma + mb)
        Hxn = sps.csr_matrix((Hv.ravel(), (rows, cols)), shape=(nv, nv))
        # (x, n) from positions: x rows identity, n rows dn/dx of the neighbours; then positions from dofs
        G = sps.vstack([self._xn_operator(ga_, self.nb[0], ma, 0, ma + mb),
                        self._xn_operator(gb_, self.nb[1], mb, ma, ma + mb)]).tocsr()
        Kpos = G.T @ Hxn @ G
        blocks = []
        for k, (geo, nbk, m, off) in enumerate(((ga_, self.nb[0], ma, 0), (gb_, self.nb[1], mb, ma))):
            M = normal_curvature(geo, gn[k])                    # (m, 9, 9) over the three neighbours
            idx = (3 * (off + nbk))[:, :, None] + np.arange(3)  # (m, 3, 3) position dofs of the neighbours
            idx = idx.reshape(m, 9)
            blocks.append((np.broadcast_to(idx[:, :, None], M.shape).ravel(),
                           np.broadcast_to(idx[:, None, :], M.shape).ravel(), M.ravel()))
        r_, c_, v_ = (np.concatenate(t) for t in zip(*blocks))
        npos = 3 * (ma + mb)
        Kpos = Kpos + sps.csr_matrix((v_, (r_, c_)), shape=(npos, npos))
        Bfull = sps.block_diag([sps.kron(sps.eye(ma), Ra) @ A.B, sps.kron(sps.eye(mb), Rb) @ B.B], "csr")
        out["tangent"] = (Bfull.T @ Kpos @ Bfull).tocsr()
        return out

    @staticmethod
    def _xn_operator(geo: dict, nbk: np.ndarray, m: int, offset: int, total: int) -> sps.csr_matrix:
        """Rows (x, n) of each of the ``m`` points (6 per point) as a linear map of all positions (3 per point)."""
        Jn = geo["P"] @ geo["C"]                                  # (m, 3, 9): dn / d(x1, x2, x3)
        pts = np.arange(m)
        rx = (6 * pts[:, None] + np.arange(3)).ravel()
        cx = (3 * (offset + pts)[:, None] + np.arange(3)).ravel()
        rn = np.broadcast_to((6 * pts[:, None] + 3 + np.arange(3))[:, :, None], Jn.shape).ravel()
        cn_ = ((3 * (offset + nbk))[:, :, None] + np.arange(3)).reshape(m, 9)
        cn = np.broadcast_to(cn_[:, None, :], Jn.shape).ravel()
        rows = np.concatenate([rx, rn])
        cols = np.concatenate([cx, cn])
        vals = np.concatenate([np.ones(len(rx)), Jn.ravel()])
        return sps.csr_matrix((vals, (rows, cols)), shape=(6 * m, 3 * total))
