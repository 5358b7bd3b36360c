"""Vectorized global assembly of shell energy, residual and tangent (scipy.sparse).

:class:`ShellModel` holds a :class:`~shellfe.space.ShellSpace`, a material and
optional point/quadrature-point contributions (:class:`PointTerm`, e.g. contact
or dead loads) that add ``psi(x)`` per reference area with gradient and Hessian
in the current position ``x``. Elements are processed in chunks (bounded
memory); within a chunk everything is einsum/matmul over (element, point).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .assembly import BlockAssembler
from .kernel import kinematic_operator, reference_measures, shell_energy
from .materials import ShellMaterial
from .space import ShellSpace


class PointTerm(Protocol):
    """Energy per reference area depending on the current position at quadrature points.

    ``evaluate(x, X, idx, order)`` with x, X (m,3) and flat quadrature-point
    indices ``idx`` (m,) returns (psi (m,), dpsi/dx (m,3) or None,
    d2psi/dx2 (m,3,3) or None).
    """

    def evaluate(self, x: np.ndarray, X: np.ndarray, idx: np.ndarray, order: int): ...


@dataclass
class GravityLoad:
    """Dead load ``b`` per reference area (vector, force/area): psi = -b . (x - X)."""

    b: np.ndarray

    def evaluate(self, x, X, idx, order):
        b = np.asarray(self.b, float)
        psi = -np.einsum("mi,i->m", x - X, b)
        g = None if order < 1 else np.broadcast_to(-b, x.shape)
        H = None if order < 2 else np.zeros(x.shape + (3,))
        return psi, g, H


@dataclass
class ShellModel:
    """Discrete KL shell: total energy Pi(q) = sum_qp w (W(Y) + sum terms psi) - f_ext . q."""

    space: ShellSpace
    material: ShellMaterial
    terms: list = field(default_factory=list)
    chunk: int = 1024
    cache_limit_mb: float = 1024.0
    dense_limit: int = 0          #: tangents of at most this many dofs come back dense (ndarray), else CSR
    compiled: bool | None = None  #: compiled point kernels (None: when numba is installed)

    def __post_init__(self) -> None:
        sp_ = self.space
        ne, nq = sp_.weights.shape
        g = sp_.geo
        self.Yref = np.concatenate([g.X, g.dX.reshape(-1, 6), g.ddX.reshape(-1, 9)], -1)   # (ne*nq,18)
        self.Aref, Ginv, self.Bref = reference_measures(self.Yref)
        self.Cm, self.Cb = self.material.voigt(Ginv)
        self.w = sp_.weights.ravel()
        nloc = sp_.conn.shape[1]
        self.edofs = (3 * sp_.conn[:, :, None] + np.arange(3)).reshape(ne, nloc * 3)
        self.nq = nq
        self._assembler = BlockAssembler(self.n_dofs, dense_limit=self.dense_limit)   # pattern built once
        # the kinematic operator depends on the reference only: the NumPy path caches it when it fits
        # (built on first use; the compiled path works from the basis rows and frames and never forms it)
        self._Bcache = None
        self._B_fits = ne * nq * 18 * nloc * 3 * 8 / 2 ** 20 <= self.cache_limit_mb

    @property
    def n_dofs(self) -> int:
        return self.space.n_dofs

    def _chunks(self):
        ne = self.space.n_elements
        for s in range(0, ne, self.chunk):
            yield np.arange(s, min(ne, s + self.chunk))

    def _B(self, el: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self._Bcache is None and self._B_fits:
            self._Bcache = [self._B_compute(e) for e in self._chunks()]
        if self._Bcache is not None:
            return self._Bcache[el[0] // self.chunk]
        return self._B_compute(el)

    def _use_compiled(self) -> bool:
        from . import compiled as cmp

        return cmp.enabled() if self.compiled is None else bool(self.compiled)

    def _jet(self, q: np.ndarray, el: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Y (m,18) and the flat point indices of the elements ``el`` (compiled path, no B)."""
        from . import compiled as cmp

        sp_, nq = self.space, self.nq
        idx = (el[:, None] * nq + np.arange(nq)).ravel()
        g = sp_.geo
        U = np.repeat(q.reshape(-1, 3)[sp_.conn[el]], nq, axis=0)           # (m, nloc, 3)
        jet = cmp.surface_jet(sp_.N[el].reshape(len(idx), 6, -1), U, g.X[idx], g.dX[idx], g.ddX[idx], g.T[idx],
                              g.dT[idx], g.ddT[idx])
        return jet.reshape(len(idx), 18), idx

    def _B_compute(self, el: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        sp_, nq = self.space, self.nq
        idx = (el[:, None] * nq + np.arange(nq)).ravel()
        g = sp_.geo
        N = sp_.N[el].reshape(len(idx), 6, -1)
        return kinematic_operator(N, g.T[idx], g.dT[idx], g.ddT[idx]), idx

    def evaluate(self, q: np.ndarray, order: int = 2, shell: bool = True, terms: bool = True,
                 element_blocks: np.ndarray | None = None, blocks: bool = False, sink=None, offset: int = 0):
        """Energy (float), gradient (n,) and tangent (csr, or ndarray up to ``dense_limit`` dofs) of the
        internal + term energies at dofs ``q``.

        ``element_blocks`` (n_elements, nd, nd), if given, is added to the element tangents
        (e.g. coupling terms that live on this model's elements), sharing its sparsity pattern.
        ``blocks=True`` returns the element tangents (n_elements, nd, nd) instead of assembling them
        (for a caller that assembles several models into one matrix); ``sink`` (a
        :class:`~shellfe.assembly.BlockSink`) receives them chunk by chunk at dofs shifted by ``offset``
        instead (the tangent comes back as None: the caller owns the sink)."""
        q = np.asarray(q, float)
        if q.shape != (self.n_dofs,):
            raise ValueError(f"q must have shape ({self.n_dofs},), got {q.shape}")
        from . import compiled as cmp

        use_compiled = self._use_compiled()
        E = 0.0
        f = np.zeros(self.n_dofs) if order >= 1 else None
        vals = []
        nd = self.edofs.shape[1]
        for el in self._chunks():
            if use_compiled:
                Y, idx = self._jet(q, el)
            else:
                B, idx = self._B(el)
                qe = q[self.edofs[el]]                                       # (nc, nd)
                Y = self.Yref[idx] + np.matmul(B, np.repeat(qe, self.nq, axis=0)[:, :, None])[:, :, 0]
            m = len(idx)
            W = np.zeros(m)
            G = np.zeros((m, 18)) if order >= 1 else None
            D = np.zeros((m, 18, 18)) if order >= 2 else None
            if shell:
                W0, G0, D0 = shell_energy(Y, self.Aref[idx], self.Bref[idx], self.Cm[idx], self.Cb[idx], order,
                                          compiled=self.compiled)
                W += W0
                if order >= 1:
                    G += G0
                if order >= 2:
                    D += D0
            if terms:
                for t in self.terms:
                    p, g, H = t.evaluate(Y[:, :3], self.Yref[idx, :3], idx, order)
                    W += p
                    if order >= 1:
                        G[:, :3] += g
                    if order >= 2:
                        D[:, :3, :3] += H
            w = self.w[idx]
            E += float(w @ W)
            if order >= 1:
                if use_compiled:
                    g = self.space.geo
                    cmp.kl_forces(G * w[:, None], self.space.N[el].reshape(len(idx), 6, -1), g.T[idx], g.dT[idx],
                                  g.ddT[idx], np.repeat(self.edofs[el], self.nq, axis=0), f)
                else:
                    fe = np.matmul((G * w[:, None])[:, None, :], B)[:, 0].reshape(len(el), self.nq, -1).sum(1)
                    np.add.at(f, self.edofs[el].ravel(), fe.ravel())
            if order >= 2:
                if use_compiled:               # B^T D B through the basis rows and frames, B not formed
                    Ke = np.zeros((len(el), nd, nd))
                    g = self.space.geo
                    cmp.kl_blocks(D * w[:, None, None], self.space.N[el].reshape(len(idx), 6, -1), g.T[idx],
                                  g.dT[idx], g.ddT[idx], idx // self.nq - el[0], Ke)
                else:
                    DB = (np.matmul(D, B) * w[:, None, None]).reshape(len(el), self.nq * 18, nd)
                    Bs = B.reshape(len(el), self.nq * 18, nd)
                    # sum over the element's points inside one product; contiguous B^T keeps matmul on BLAS
                    Ke = np.matmul(np.ascontiguousarray(Bs.transpose(0, 2, 1)), DB)
                if element_blocks is not None:
                    Ke += element_blocks[el]
                if sink is not None:
                    d = self.edofs[el] + offset
                    sink.add(d, d, Ke)
                else:
                    vals.append(Ke.reshape(-1))
        if order < 2 or sink is not None:
            return E, f, None
        Ke = np.concatenate(vals).reshape(self.space.n_elements, *self.edofs.shape[1:], self.edofs.shape[1])
        if blocks:
            return E, f, Ke
        return E, f, self._assembler.assemble([(self.edofs, self.edofs, Ke)], pattern_key="elements")

    def positions(self, q: np.ndarray) -> np.ndarray:
        """Current positions x at all quadrature points (ne*nq, 3)."""
        x = np.empty((len(self.w), 3))
        for el in self._chunks():
            if self._use_compiled():
                Y, idx = self._jet(np.asarray(q, float), el)
                x[idx] = Y[:, :3]
                continue
            B, idx = self._B(el)
            qe = np.repeat(q[self.edofs[el]], self.nq, axis=0)
            x[idx] = self.Yref[idx, :3] + np.matmul(B[:, :3], qe[:, :, None])[:, :, 0]
        return x
