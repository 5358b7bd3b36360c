"""A static shell problem: model + load-dependent constraints + proportional external load."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np
import scipy.sparse as sp

from .assemble import ShellModel
from .constraints import Constraints


class StaticProblem(Protocol):
    """What :func:`shellfe.solve.solve_path` walks: ties ``q = P z + g(s)`` and the energy with its derivatives
    at load parameter ``s`` (``reference_force(s)``, where defined, sets the convergence scale)."""

    n_dofs: int

    def constraints(self, s: float) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]: ...

    def evaluate(self, q: np.ndarray, s: float, order: int) -> tuple[float, np.ndarray | None, sp.csr_matrix | None]: ...


@dataclass
class ShellProblem:
    """``Pi(q; s) = Pi_model(q) - s f_ext . q`` with constraints ``constraints_at(s)``.

    ``constraints_at`` maps the load parameter to a :class:`Constraints`
    (default: the fixed ``constraints`` for every s).
    """

    model: ShellModel
    constraints_fixed: Constraints | None = None
    f_ext: np.ndarray | None = None
    constraints_at: Callable[[float], Constraints] | None = None
    force_scale: float | None = None
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def n_dofs(self) -> int:
        return self.model.n_dofs

    def constraints(self, s: float):
        c = self.constraints_at(s) if self.constraints_at is not None else self.constraints_fixed
        if c is None:
            c = Constraints(self.n_dofs)
        key = (id(c), s if self.constraints_at is not None else None)
        if key not in self._cache:
            self._cache.clear()
            P, g = c.build()
            self._cache[key] = (P, g, c.free())
        return self._cache[key]

    def reference_force(self, s: float) -> float:
        """Force scale for the relative convergence test: ``force_scale`` or ``||s f_ext||``."""
        if self.force_scale is not None:
            return float(self.force_scale)
        return abs(s) * float(np.linalg.norm(self.f_ext)) if self.f_ext is not None else 0.0

    def evaluate(self, q: np.ndarray, s: float, order: int):
        E, f, K = self.model.evaluate(q, order)
        if self.f_ext is not None:
            E -= s * float(self.f_ext @ q)
            if f is not None:
                f = f - s * self.f_ext
        return E, f, K

    def linear_solution(self, s: float = 1.0) -> np.ndarray:
        """One Newton correction from q = g(s): the linearized (small-displacement) solution."""
        from .linalg import _linsolve, reduce_tangent

        P, g, free = self.constraints(s)
        E, R, K = self.evaluate(g, s, 2)
        PT = P.T.tocsr()
        z = -_linsolve(reduce_tangent(PT, K, P), PT @ R)
        return P @ z + g


def point_load(model: ShellModel, t: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """Consistent nodal load vector of Cartesian point forces ``forces`` (m,3) at parameters ``t`` (m,2)."""
    dofs, M = model.space.point_operator(np.atleast_2d(t))
    f = np.zeros(model.n_dofs)
    np.add.at(f, dofs.ravel(), np.einsum("mxj,mx->mj", M, np.atleast_2d(forces)).ravel())
    return f


def body_load(model: ShellModel, b: np.ndarray) -> np.ndarray:
    """Consistent nodal load vector of a dead load ``b`` (3,) per reference area (Cartesian)."""
    b = np.asarray(b, float)
    f = np.zeros(model.n_dofs)
    for el in model._chunks():
        B, idx = model._B(el)
        fe = np.einsum("m,mxd,x->md", model.w[idx], B[:, :3], b).reshape(len(el), model.nq, -1).sum(1)
        np.add.at(f, model.edofs[el].ravel(), fe.ravel())
    return f
