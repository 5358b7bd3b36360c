"""Tensor-product B-spline displacement space on an analytic reference surface.

:class:`ShellSpace` combines two :class:`~shellfe.bspline.BSplineBasis1D`
(direction 1 and 2) with a reference surface from :mod:`shellfe.geometry` and
precomputes, at the Gauss points of all elements, the scalar basis functions
and their first and second parametric derivatives, the exact reference
geometry and the displacement frame. Control point ``I = i1 + n1 * i2`` carries
the three frame components ``(u_I . e_1, u_I . e_2, u_I . e_3)``, global dof
``3 I + k``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .bspline import BSplineBasis1D
from .quadrature import gauss_legendre

#: order of the 6 scalar basis rows: N, N_1, N_2, N_11, N_12, N_22
DERIVS = ("N", "N1", "N2", "N11", "N12", "N22")


@dataclass
class ShellSpace:
    """Displacement space; ``n_gauss`` points per direction (default degree + 1)."""

    basis1: BSplineBasis1D
    basis2: BSplineBasis1D
    surface: object
    n_gauss: int | None = None
    # filled in __post_init__
    conn: np.ndarray = field(init=False, repr=False)
    N: np.ndarray = field(init=False, repr=False)
    weights: np.ndarray = field(init=False, repr=False)
    points: np.ndarray = field(init=False, repr=False)
    geo: object = field(init=False, repr=False)

    def __post_init__(self) -> None:
        b1, b2 = self.basis1, self.basis2
        ng = self.n_gauss or max(b1.degree, b2.degree) + 1
        self.n_gauss = ng
        g, w = gauss_legendre(ng)
        e1, e2 = np.meshgrid(np.arange(b1.n_elements), np.arange(b2.n_elements), indexing="xy")
        e1, e2 = e1.ravel(), e2.ravel()                  # element e = e1 + ne1 * e2
        q1, q2 = np.meshgrid(g, g, indexing="ij")
        q1, q2 = q1.ravel(), q2.ravel()
        wq = np.outer(w, w).ravel()
        t1 = b1.a + b1.h * (e1[:, None] + q1[None, :])   # (ne, nq)
        t2 = b2.a + b2.h * (e2[:, None] + q2[None, :])
        self.points = np.stack([t1, t2], -1)
        ne, nq = t1.shape
        d1, c1 = b1.evaluate(t1.ravel(), 2, np.repeat(e1, nq))
        d2, c2 = b2.evaluate(t2.ravel(), 2, np.repeat(e2, nq))
        n1p, n2p = b1.degree + 1, b2.degree + 1
        # tensor products: local function (j1, j2) -> j1 + n1p * j2
        pairs = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]
        N = np.stack([np.einsum("ni,nj->nji", d1[:, a], d2[:, b]).reshape(-1, n1p * n2p) for a, b in pairs], 1)
        self.N = N.reshape(ne, nq, 6, n1p * n2p)
        conn1 = b1.connectivity()[e1]
        conn2 = b2.connectivity()[e2]
        self.conn = (conn1[:, None, :] + b1.n_functions * conn2[:, :, None]).reshape(ne, -1)
        self.geo = self.surface.evaluate(self.points.reshape(-1, 2))
        A1, A2 = self.geo.dX[:, 0], self.geo.dX[:, 1]
        J0 = np.linalg.norm(np.cross(A1, A2), axis=-1).reshape(ne, nq)
        self.weights = wq[None, :] * b1.h * b2.h * J0    # reference area weights dA

    @property
    def n_nodes(self) -> int:
        return self.basis1.n_functions * self.basis2.n_functions

    @property
    def n_dofs(self) -> int:
        return 3 * self.n_nodes

    @property
    def n_elements(self) -> int:
        return self.conn.shape[0]

    def node_index(self, i1: np.ndarray | int, i2: np.ndarray | int) -> np.ndarray:
        """Control point index from the two direction indices."""
        return np.asarray(i1) + self.basis1.n_functions * np.asarray(i2)

    def dofs(self, nodes: np.ndarray, component: int) -> np.ndarray:
        """Global dofs of frame component ``component`` (0,1,2) at ``nodes``."""
        if component not in (0, 1, 2):
            raise ValueError(f"component must be 0, 1 or 2 (got {component})")
        return 3 * np.asarray(nodes, int) + component

    def point_operator(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For parameter points ``t`` (m,2): (dof indices (m, nloc*3), matrix (m, 3, nloc*3)) mapping dofs to
        the displacement vector ``x - X`` (Cartesian) at the points (for point loads and probes)."""
        t = np.atleast_2d(np.asarray(t, float))
        d1, c1 = self.basis1.evaluate(t[:, 0], 0)
        d2, c2 = self.basis2.evaluate(t[:, 1], 0)
        Nv = np.einsum("ni,nj->nji", d1[:, 0], d2[:, 0]).reshape(len(t), -1)
        nodes = (c1[:, None, :] + self.basis1.n_functions * c2[:, :, None]).reshape(len(t), -1)
        T = self.surface.evaluate(t).T                        # (m,3,3)
        M = np.einsum("mI,mxk->mxIk", Nv, T).reshape(len(t), 3, -1)
        dofs = (3 * nodes[:, :, None] + np.arange(3)).reshape(len(t), -1)
        return dofs, M

    def basis_at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tensor-product basis rows ``DERIVS`` at parameter points ``t`` (m,2): (nodes (m, nloc),
        N (m, 6, nloc)); periodic directions wrap, open ones raise outside their interval."""
        t = np.atleast_2d(np.asarray(t, float))
        d1, c1 = self.basis1.evaluate(t[:, 0], 2)
        d2, c2 = self.basis2.evaluate(t[:, 1], 2)
        pairs = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]
        N = np.stack([np.einsum("ni,nj->nji", d1[:, a], d2[:, b]).reshape(len(t), -1) for a, b in pairs], 1)
        nodes = (c1[:, None, :] + self.basis1.n_functions * c2[:, :, None]).reshape(len(t), -1)
        return nodes, N

    def displacement_at(self, q: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Cartesian displacement ``x - X`` at parameter points ``t`` (m,2)."""
        dofs, M = self.point_operator(t)
        return np.einsum("mxj,mj->mx", M, np.asarray(q)[dofs])
