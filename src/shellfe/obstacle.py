"""The shell obstacle course (linear, small-displacement analyses).

References (cited in docs/shellfe.md):

* Scordelis-Lo roof: R = 25, L = 50, t = 0.25, E = 4.32e8, nu = 0, 80 degree
  opening, gravity 90 per area, rigid diaphragms at the curved ends; vertical
  displacement at the midpoint of a free edge, Kirchhoff-Love reference 0.3006
  (0.3024 for shear-deformable elements).
* Pinched cylinder with rigid diaphragms: R = 300, L = 600, t = 3, E = 3e6,
  nu = 0.3, two opposite unit loads at mid-length; radial displacement under the
  load, reference 1.8248e-5.
* Pinched hemisphere with an 18 degree hole: R = 10, t = 0.04, E = 6.825e7,
  nu = 0.3, four alternating radial loads of magnitude 2 on the equator
  (two outward, two inward); radial displacement under a load, reference 0.0924
  (see docs for the variant discussion).

Full (unsymmetrized) models: closed directions use periodic bases, rigid-body
modes left by free edges are removed by a statically determinate set of dof
constraints whose reactions vanish for self-equilibrated loads.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assemble import ShellModel
from .bspline import BSplineBasis1D
from .constraints import Constraints
from .geometry import Cylinder, Sphere
from .materials import IsotropicKL
from .problem import ShellProblem, body_load, point_load
from .space import ShellSpace

REFERENCE = {"scordelis_lo": 0.3006, "pinched_cylinder": 1.8248e-5, "hemisphere": 0.0924}


@dataclass
class ObstacleResult:
    name: str
    degree: int
    elements: tuple[int, int]
    n_dofs: int
    value: float
    reference: float
    max_reaction: float = 0.0

    @property
    def ratio(self) -> float:
        return self.value / self.reference


def _edge_rows(space: ShellSpace, i1: int) -> np.ndarray:
    return space.node_index(i1, np.arange(space.basis2.n_functions))


def scordelis_lo(ne: int, degree: int = 3) -> ObstacleResult:
    """``ne`` x ``ne`` elements on the full roof (axial x circumferential)."""
    R, L, th = 25.0, 50.0, np.deg2rad(40.0)
    b1 = BSplineBasis1D(degree, ne, 0.0, L)
    b2 = BSplineBasis1D(degree, ne, np.pi / 2 - th, np.pi / 2 + th)
    space = ShellSpace(b1, b2, Cylinder(R))
    model = ShellModel(space, IsotropicKL(E=4.32e8, nu=0.0, thickness=0.25))
    c = Constraints(space.n_dofs)
    for i1 in (0, b1.n_functions - 1):
        nodes = _edge_rows(space, i1)
        c.fix(space.dofs(nodes, 1)).fix(space.dofs(nodes, 2))
    c.fix(space.dofs([space.node_index(0, 0)], 0))             # axial rigid mode
    f = body_load(model, [0.0, 0.0, -90.0])
    q = ShellProblem(model, c, f).linear_solution()
    w = space.displacement_at(q, [[L / 2, np.pi / 2 - th]])[0, 2]
    return ObstacleResult("scordelis_lo", degree, (ne, ne), space.n_dofs, -w, REFERENCE["scordelis_lo"])


def pinched_cylinder(ne_axial: int, ne_circ: int, degree: int = 3) -> ObstacleResult:
    """Full cylinder: ``ne_axial`` x ``ne_circ`` elements (circumference periodic)."""
    R, L = 300.0, 600.0
    b1 = BSplineBasis1D(degree, ne_axial, 0.0, L)
    b2 = BSplineBasis1D(degree, ne_circ, 0.0, 2 * np.pi, "periodic")
    space = ShellSpace(b1, b2, Cylinder(R))
    model = ShellModel(space, IsotropicKL(E=3e6, nu=0.3, thickness=3.0))
    c = Constraints(space.n_dofs)
    for i1 in (0, b1.n_functions - 1):
        nodes = _edge_rows(space, i1)
        c.fix(space.dofs(nodes, 1)).fix(space.dofs(nodes, 2))
    c.fix(space.dofs([space.node_index(b1.n_functions // 2, 0)], 0))
    t = np.array([[L / 2, 0.0], [L / 2, np.pi]])
    f = point_load(model, t, np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]]))
    q = ShellProblem(model, c, f).linear_solution()
    w = -space.displacement_at(q, t[:1])[0, 1]
    return ObstacleResult("pinched_cylinder", degree, (ne_axial, ne_circ), space.n_dofs, w,
                          REFERENCE["pinched_cylinder"])


def hemisphere(ne_merid: int, ne_circ: int, degree: int = 3) -> ObstacleResult:
    """Hemisphere with an 18 degree hole, full ring: ``ne_merid`` x ``ne_circ`` elements."""
    R = 10.0
    b1 = BSplineBasis1D(degree, ne_merid, np.deg2rad(18.0), np.pi / 2)
    if ne_circ % 4:
        raise ValueError(f"ne_circ must be a multiple of 4 (got {ne_circ})")
    b2 = BSplineBasis1D(degree, ne_circ, 0.0, 2 * np.pi, "periodic")
    space = ShellSpace(b1, b2, Sphere(R))
    model = ShellModel(space, IsotropicKL(E=6.825e7, nu=0.3, thickness=0.04))
    n2 = b2.n_functions
    c = Constraints(space.n_dofs)
    if degree % 2 == 1:
        # odd degree: control points sit at azimuths 0, pi/2, pi, 3pi/2 (Greville); impose the symmetry
        # of the solution about the planes y = 0 and x = 0 there (zero reactions by symmetry) + u_z once
        k0 = int(np.argmin(np.abs(np.angle(np.exp(1j * b2.greville())))))
        rows = np.arange(b1.n_functions)
        for k, comp in ((0, 1), (n2 // 2, 1), (n2 // 4, 0), (3 * n2 // 4, 0)):
            c.fix(space.dofs(space.node_index(rows, (k0 + k) % n2), comp))
        c.fix([3 * int(space.node_index(0, k0)) + 2])
    else:
        # statically determinate removal of the six rigid modes at equator control points
        i1 = b1.n_functions - 1
        a, b, cc = (int(space.node_index(i1, k)) for k in (0, n2 // 4, n2 // 2))
        c.fix([3 * a, 3 * a + 1, 3 * a + 2, 3 * cc + 1, 3 * cc + 2, 3 * b + 2])
    t = np.array([[np.pi / 2, 0.0], [np.pi / 2, np.pi / 2], [np.pi / 2, np.pi], [np.pi / 2, 1.5 * np.pi]])
    F = 2.0 * np.array([[1.0, 0, 0], [0, -1.0, 0], [-1.0, 0, 0], [0, 1.0, 0]])
    f = point_load(model, t, F)
    prob = ShellProblem(model, c, f)
    q = prob.linear_solution()
    _, R0, K0 = prob.evaluate(np.zeros_like(q), 1.0, 2)
    react = float(np.abs((K0 @ q + R0)[list(c.fixed)]).max())        # linear reactions
    u = space.displacement_at(q, t)
    ux = 0.5 * (u[0, 0] - u[2, 0])            # radial displacement under the outward loads, translation-free
    return ObstacleResult("hemisphere", degree, (ne_merid, ne_circ), space.n_dofs, ux, REFERENCE["hemisphere"], react)
