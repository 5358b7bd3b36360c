"""One deformable wall against a rigid, movable cylinder: the static problem and its ties.

:class:`NanotubeProblem` is the load-parameter problem for :func:`shellfe.solve.solve_path` (the master is moved
rigidly by ``s``: an axial displacement [nm] or a rotation [rad]); the ``*_constraints`` functions hold the
wall's central cross-section (finite walls) or tie its mean axial displacement and net rotation (periodic cells);
:func:`tube_measures` and :func:`surface_fields` post-process a state. Geometry, law and loading come from the
caller (e.g. :mod:`cntstudies.shell_scene`): nothing here knows the material or the lattice.
"""
from __future__ import annotations

import numpy as np

from .assemble import ShellModel
from .constraints import Constraints
from .contact import CylinderContact
from .space import ShellSpace


class NanotubeProblem:
    """Static problem for the scene: load parameter s = master displacement u_m [nm] or rotation [rad]."""

    def __init__(self, model: ShellModel, term: CylinderContact, constraints: Constraints, kind: str,
                 master0, force_scale: float) -> None:
        self.model, self.term, self.kind, self.master0 = model, term, kind, master0
        self.n_dofs = model.n_dofs
        self._c = constraints
        self._built = None
        self.scale = force_scale

    def set_constraints(self, c: Constraints) -> None:
        self._c, self._built = c, None

    def constraints(self, s: float):
        if self._built is None:
            P, g = self._c.build()
            self._built = (P, g, self._c.free())
        return self._built

    def master_at(self, s: float):
        return self.master0.moved(u=s) if self.kind == "pullout" else self.master0.moved(rotation=s)

    def reference_force(self, s: float) -> float:
        return self.scale

    def evaluate(self, q: np.ndarray, s: float, order: int):
        self.term.master = self.master_at(s)
        return self.model.evaluate(q, order)


def central_nodes(space: ShellSpace) -> np.ndarray:
    """The control points of the middle row (held cross-section of a finite wall)."""
    return space.node_index((space.basis1.n_functions - 1) // 2, np.arange(space.basis2.n_functions))


def pullout_constraints(space: ShellSpace) -> Constraints:
    c = Constraints(space.n_dofs)
    mid = central_nodes(space)
    c.fix(space.dofs(mid, 0))
    th = space.dofs(mid, 2)
    c.tie(int(th[0]), th[1:], -np.ones(th.size - 1))            # no net rotation; lateral motion free
    return c


def twist_constraints(space: ShellSpace, q: np.ndarray) -> Constraints:
    c = Constraints(space.n_dofs)
    mid = central_nodes(space)
    c.fix(space.dofs(mid, 0), q[space.dofs(mid, 0)])
    c.fix(space.dofs(mid, 2), q[space.dofs(mid, 2)])            # circumferential held, radial free
    return c


def periodic_constraints(space: ShellSpace) -> Constraints:
    """Periodic cell: mean axial displacement and sum of circumferential components of all control points
    tied to zero (rigid axial translation and rotation removed; radial and lateral motion free).

    The same ties serve relaxation, pull-out and twisting (the master is moved rigidly)."""
    c = Constraints(space.n_dofs)
    nodes = np.arange(space.n_nodes)
    for comp in (0, 2):
        d = space.dofs(nodes, comp)
        c.tie(int(d[0]), d[1:], -np.ones(d.size - 1))
    return c


def tube_measures(model: ShellModel, q: np.ndarray, periodic: bool = False) -> dict[str, float]:
    """Area-weighted mean radius [nm] and axial strain (end-to-end, averaged around the circumference).

    A periodic cell has a fixed length: its mean axial strain is 0 by construction."""
    x = model.positions(q)
    r = np.linalg.norm(x[:, 1:], axis=1)
    sp_ = model.space
    if periodic:
        return {"radius": float(np.average(r, weights=model.w)), "radius_min": float(r.min()),
                "radius_max": float(r.max()), "axial_strain": 0.0}
    th = np.linspace(0, 2 * np.pi, 4 * sp_.basis2.n_elements, endpoint=False)
    a, b = sp_.basis1.a, sp_.basis1.b
    ua = sp_.displacement_at(q, np.stack([np.full_like(th, a), th], -1))[:, 0].mean()
    ub = sp_.displacement_at(q, np.stack([np.full_like(th, b), th], -1))[:, 0].mean()
    return {"radius": float(np.average(r, weights=model.w)), "radius_min": float(r.min()),
            "radius_max": float(r.max()), "axial_strain": float((ub - ua) / (b - a))}


def surface_fields(model: ShellModel, term: CylinderContact, q: np.ndarray, grid: tuple[int, int]) -> dict:
    """p, t^1, t^2 [nN/nm^2] and g_n [nm] on a (theta1, theta2) grid of the reference slave surface."""
    sp_ = model.space
    t1 = np.linspace(sp_.basis1.a, sp_.basis1.b, grid[0])
    t2 = np.linspace(0, 2 * np.pi, grid[1], endpoint=False)
    T1, T2 = np.meshgrid(t1, t2, indexing="ij")
    t = np.stack([T1.ravel(), T2.ravel()], -1)
    X = sp_.surface.evaluate(t).X
    x = X + sp_.displacement_at(q, t)
    flds = {k: v for k, v in term.master.slave_fields(X).items() if k in term.law.required_fields}
    cs = term.master.contact(term.law, x, X, order=1, **flds)
    shape = T1.shape
    return {"theta1": t1, "theta2": t2, "pressure": cs.pressure.reshape(shape),
            "t1": cs.t_cov[:, 0].reshape(shape), "t2": cs.t_cov[:, 1].reshape(shape),
            "g_n": cs.gap[:, 0].reshape(shape)}
