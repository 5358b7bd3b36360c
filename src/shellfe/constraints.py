"""Affine dof constraints ``q = P z + g``: fixed values and linear ties (multipoint constraints).

``fix(dofs, values)`` prescribes values; ``tie(dependent, masters, coeffs, offset)``
makes ``q[dependent] = sum_j coeffs[j] q[masters[j]] + offset``. Masters must be
free dofs. The reduced unknowns ``z`` are the free dofs in increasing order.
Reactions conjugate to a prescribed parameter follow from the full residual.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp


class Constraints:
    def __init__(self, n_dofs: int) -> None:
        if n_dofs < 1:
            raise ValueError(f"n_dofs must be positive (got {n_dofs})")
        self.n = int(n_dofs)
        self.fixed: dict[int, float] = {}
        self.ties: dict[int, tuple[np.ndarray, np.ndarray, float]] = {}

    def _check(self, dofs: np.ndarray) -> np.ndarray:
        dofs = np.atleast_1d(np.asarray(dofs, int))
        if dofs.size and (dofs.min() < 0 or dofs.max() >= self.n):
            raise ValueError(f"dof index outside [0, {self.n})")
        return dofs

    def fix(self, dofs, values=0.0) -> "Constraints":
        dofs = self._check(dofs)
        vals = np.broadcast_to(np.asarray(values, float), dofs.shape)
        for d, v in zip(dofs.tolist(), vals.tolist()):
            self.ties.pop(d, None)
            self.fixed[d] = v
        return self

    def tie(self, dependent: int, masters, coeffs, offset: float = 0.0) -> "Constraints":
        (dependent,) = self._check([dependent])
        masters = self._check(masters)
        coeffs = np.asarray(coeffs, float)
        if coeffs.shape != masters.shape:
            raise ValueError("coeffs and masters must have the same length")
        if dependent in set(masters.tolist()):
            raise ValueError(f"dof {dependent} cannot depend on itself")
        self.fixed.pop(int(dependent), None)
        self.ties[int(dependent)] = (masters, coeffs, float(offset))
        return self

    def free(self) -> np.ndarray:
        mask = np.ones(self.n, bool)
        mask[list(self.fixed)] = False
        mask[list(self.ties)] = False
        return np.flatnonzero(mask)

    def build(self) -> tuple[sp.csr_matrix, np.ndarray]:
        """(P (n, n_free) sparse, g (n,))."""
        free = self.free()
        col = -np.ones(self.n, int)
        col[free] = np.arange(free.size)
        rows, cols, vals = [free], [np.arange(free.size)], [np.ones(free.size)]
        g = np.zeros(self.n)
        for d, v in self.fixed.items():
            g[d] = v
        for d, (ms, cs, off) in self.ties.items():
            if np.any(col[ms] < 0):
                raise ValueError(f"tie of dof {d}: masters must be free dofs")
            rows.append(np.full(ms.size, d))
            cols.append(col[ms])
            vals.append(cs)
            g[d] = off
        P = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(self.n, free.size))
        return P, g
