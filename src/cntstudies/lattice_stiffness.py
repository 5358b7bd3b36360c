"""Walls that respond as their own lattice: the ``fe.walls = "lattice"`` option of the atoms rung.

A Kirchhoff-Love wall is stiffer than its lattice at waves of a few lattice constants (1.15 times at the 5-wave
ring mode of CNT(15,15), 1.5-2 times at 8-10 waves), and it moves an atom and its neighbours together, where
graphene's two sublattices shift apart under forces that differ between them (``docs/validation.md``, "Which part
of the lattice's response"). Here each wall keeps its shell and its atoms (``fe.interaction = "atoms"``) and gains

* an inner field on its own mesh that moves the two sublattices apart (``x = X + B q_u +- B q_s``,
  :class:`shellfe.embedded.EmbeddedCloud`'s ``basis_signs``), and
* the quadratic energy ``1/2 z^T A z`` over ``z = (q_u, q_s)`` with ``A = B^T H B - diag(K_shell, 0)``: ``H`` the
  Hessian of the wall's own lattice (CNT(n, m) at the scene's bond, relaxed alone in the periodic cell with the
  reference's intralayer potential, LAMMPS: :func:`cntatomistic.materials.tube_hessian`), ``B = [B_u, S B_s]`` at
  the wall's atoms, ``K_shell`` the shell's tangent at rest. To second order the wall is its lattice on the mesh;
  beyond, the shell's nonlinearity.

Nothing of the pair's statics enters: ``H`` is a property of the potential and the chirality. The map ``B`` from
the two fields' dofs to a wall's atoms must be full rank, else ``B^T H B`` is singular: fewer control points of
both fields than the atoms (:func:`mesh_fits`), and no field the atoms barely see (:func:`full_rank`). Where the
walls' own mesh fails, the inner field takes a coarser one (:func:`choose_inner_mesh`).

Measured (``docs/validation.md``), the walls held at their symmetric orientation (``loading.relative_rotation =
"symmetric"``, where the statics' walls settle): with LJ inside AIREBO and with KC every zigzag and armchair pair of
the validation suite within 3 % of the flexible statics.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse as sps

#: the intralayer potential of each interlayer reference (:data:`cntstudies.lattice_walls.INTERACTIONS`): AIREBO
#: for LJ inside AIREBO (REBO, its LJ and torsion), REBO under KC
INTRALAYER = {"LJ-AIREBO": "airebo", "KC-REBO": "rebo"}
#: the largest share of a wall's atoms that the control points of both its fields may reach (rank with a margin)
MESH_SHARE = 0.9


def sublattice_signs(x: np.ndarray, period: float | None) -> np.ndarray:
    """+1 or -1 per atom of a graphene wall (positions ``x`` (m, 3) [nm], axial ``period`` [nm] or None): its two
    sublattices, by two-colouring the bond graph (each atom's three nearest neighbours are of the other one)."""
    from .lattice_walls import wall_neighbours

    nb = wall_neighbours(np.asarray(x, float), period)
    sign = np.zeros(len(x), int)
    sign[0] = 1
    front = [0]
    while front:
        nxt = []
        for a in front:
            for b in nb[a]:
                if sign[b] == 0:
                    sign[b] = -sign[a]
                    nxt.append(b)
                elif sign[b] == sign[a]:
                    raise ValueError("the wall's bond graph is not bipartite (not a graphene lattice)")
        front = nxt
    if not sign.all():
        raise ValueError("the wall's bond graph is not connected")
    return sign.astype(float)


def mesh_fits(n_control_points: int, n_atoms: int, n_inner: int | None = None) -> bool:
    """Whether a wall of ``n_control_points`` and an inner field of ``n_inner`` (default as many) can move
    ``n_atoms`` atoms with a full-rank map (each control point of either field has three dofs, as each atom)."""
    return n_control_points + (n_control_points if n_inner is None else n_inner) <= MESH_SHARE * n_atoms


def full_rank(B, tol: float = 1e-2) -> bool:
    """Whether the map ``B`` (atoms' displacements from a wall's dofs) loses no direction: its smallest singular
    value above ``tol`` times its largest (a field the atoms barely see would have next to no stiffness; a cubic
    B-spline wall well resolved by its atoms has about 5e-2)."""
    B = B.toarray() if sps.issparse(B) else np.asarray(B)
    ev = np.linalg.eigvalsh(B.T @ B)
    return bool(ev[0] > tol ** 2 * ev[-1])


def inner_meshes(n_axial: int, n_circ: int, degree: int):
    """The inner field's candidate elements, finest first: None (the walls' own), then the walls' mesh halved
    around, then along, and so on, down to ``degree + 1`` elements each way."""
    yield None
    a, c = n_axial, n_circ
    while c > degree + 1 or a > degree + 1:
        if c > degree + 1 and (c >= a or a <= degree + 1):
            c = max(degree + 1, -(-c // 2))
        else:
            a = max(degree + 1, -(-a // 2))
        yield a, c


def finest_level(cfg, mesh_of_level, top: int) -> int:
    """The finest level up to ``top`` whose mesh (``mesh_of_level(k)`` -> dict with ``n_axial``, ``n_circ``) the
    walls of the periodic scene ``cfg`` (a :class:`cntstudies.walls.WallsConfig`) can carry with an inner field
    (:func:`choose_inner_mesh`); 0 when none can (the run then says why)."""
    best = 0
    for k in range(top + 1):
        mesh = mesh_of_level(k)
        shell = cfg.model_copy(update={"wall_model": "shell", "mesh": cfg.mesh.model_copy(
            update={"n_axial": mesh["n_axial"], "n_circ": mesh["n_circ"]})})
        try:
            choose_inner_mesh(shell.engine_model())
        except ValueError:
            continue
        best = k
    return best


def choose_inner_mesh(model) -> tuple:
    """For a :class:`shellfe.walls.WallsModel` whose walls carry embedded atoms: the finest inner mesh
    (:func:`inner_meshes`) that leaves every wall's map from its dofs to its atoms full rank (:func:`full_rank`,
    after the count of :func:`mesh_fits`), and the :class:`~shellfe.walls.WallSystem` built with it and the atoms'
    sublattice signs; a ValueError where none does."""
    import dataclasses

    from shellfe.geometry import Cylinder
    from shellfe.walls import WallSystem

    emb, mesh = model.embedded, model.mesh
    signs = [sublattice_signs(Cylinder(R).evaluate(t).X, model.lengths[0]) for t, R in zip(emb.points, model.radii)]
    n_u = mesh.n_axial * mesh.n_circ
    for inner in inner_meshes(mesh.n_axial, mesh.n_circ, mesh.degree):
        n_s = None if inner is None else inner[0] * inner[1]
        if not all(mesh_fits(n_u, len(t), n_s) for t in emb.points):
            continue
        system = WallSystem(dataclasses.replace(model, embedded=dataclasses.replace(emb, basis_signs=signs,
                                                                                    inner_mesh=inner)))
        clouds = [system.embedded[0][2].a] + [term.b for _, _, term in system.embedded]
        if all(full_rank(c.B) for c in clouds):
            return inner, system
    raise ValueError(f"the walls' {mesh.n_axial} x {mesh.n_circ} elements cannot carry an inner field over their "
                     f"atoms ({[len(t) for t in emb.points]}): the map from the dofs to the atoms is singular (more "
                     f"elements around than the atoms resolve); take a coarser mesh or a longer cell")


def lattice_blocks(walls: Sequence[tuple[int, int]], a_cc: float, length: float, maps: Sequence,
                   shell_tangents: Sequence, pair_potential: str) -> list:
    """Per wall of a periodic cell of ``length`` [nm] (chiralities ``walls``, bond ``a_cc`` [nm]): the block ``A``
    [nN/nm] over its (shell, inner field) dofs (module docstring). ``maps``: each wall's ``B`` from those dofs to
    its atoms' displacements (the :class:`~shellfe.embedded.EmbeddedCloud` of :func:`choose_inner_mesh`'s system,
    atoms in :func:`cntatomistic.structures.nanotube`'s order), ``shell_tangents`` the shells' tangents at rest."""
    from cntatomistic.materials import tube_hessian
    from contactlaws.nanotube import Nanotube

    if pair_potential not in INTRALAYER:
        raise ValueError(f"pair_potential must be one of {sorted(INTRALAYER)} (got {pair_potential!r})")
    blocks = []
    for (n, m), B, K0 in zip(walls, maps, shell_tangents):
        cells = round(length / Nanotube(n, m, a_cc).axial_period)
        x, H = tube_hessian(n, m, cells, a_cc, INTRALAYER[pair_potential])
        if 3 * len(x) != B.shape[0]:
            raise ValueError(f"CNT{(n, m)}: the lattice has {len(x)} atoms, the wall carries {B.shape[0] // 3}")
        k_s = B.shape[1] - K0.shape[0]
        shell = sps.block_diag([sps.csr_matrix(K0), sps.csr_matrix((k_s, k_s))], format="csr")
        A = (B.T @ H @ B - shell).tocsr()
        blocks.append(0.5 * (A + A.T))
    return blocks
