"""Walls that respond as their own lattice: the ``fe.walls = "lattice"`` option of the atoms rung.

A Kirchhoff-Love wall is stiffer than its lattice at waves of a few lattice constants (1.15 times at the 5-wave
ring mode of CNT(15,15), 1.5-2 times at 8-10 waves), and it moves an atom and its neighbours together, where
graphene's two sublattices shift apart under forces that differ between them (``docs/validation.md``, "Which part
of the lattice's response"). Here each wall keeps its shell and its atoms (``fe.interaction = "atoms"``) and gains

* an inner field on its own mesh that moves the two sublattices apart (``x = X + B q_u +- B q_s``,
  :class:`shellfe.embedded.EmbeddedCloud`'s ``basis_signs``), and
* the quadratic energy ``1/2 z^T A z`` over ``z = (q_u, q_s)`` with ``A = B^T H B - diag(K_shell, 0)``: ``H`` the
  Hessian of the wall's own lattice (CNT(n, m) at the scene's bond, relaxed alone in the periodic cell with the
  reference's intralayer potential, LAMMPS: :func:`cntatomistic.materials.tube_hessian`), ``B = [B_u, S B_u]`` at
  the wall's atoms, ``K_shell`` the shell's tangent at rest. To second order the wall is its lattice on the mesh;
  beyond, the shell's nonlinearity.

Nothing of the pair's statics enters: ``H`` is a property of the potential and the chirality. The mesh must give
each wall fewer control points than half its atoms (the two fields have six dofs per control point, the atoms
three each), else ``B^T H B`` is singular: :func:`mesh_fits`.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse as sps

#: the intralayer potential of each interlayer reference (:data:`cntstudies.lattice_walls.INTERACTIONS`): AIREBO
#: for LJ inside AIREBO (REBO, its LJ and torsion), REBO under KC
INTRALAYER = {"LJ-AIREBO": "airebo", "KC-REBO": "rebo"}
#: the largest share of half a wall's atoms that its control points may reach (rank with a margin)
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


def mesh_fits(n_control_points: int, n_atoms: int) -> bool:
    """Whether a wall of ``n_control_points`` can carry the inner field over ``n_atoms`` atoms (see module)."""
    return n_control_points <= MESH_SHARE * n_atoms / 2


def finest_level(cfg, mesh_of_level, top: int) -> int:
    """The finest level up to ``top`` whose mesh (``mesh_of_level(k)`` -> dict with ``n_axial``, ``n_circ``) fits
    every wall of the periodic scene ``cfg`` (a :class:`cntstudies.walls.WallsConfig`; :func:`mesh_fits`); 0 when
    none does (the run then says why)."""
    from .lattice_walls import wall_points

    atoms = [len(p) for p in wall_points(cfg.walls, cfg.a_cc, cfg.resolved()["lengths"], True)]
    best = 0
    for k in range(top + 1):
        mesh = mesh_of_level(k)
        if all(mesh_fits(mesh["n_axial"] * mesh["n_circ"], a) for a in atoms):
            best = k
    return best


def lattice_blocks(walls: Sequence[tuple[int, int]], a_cc: float, length: float, spaces: Sequence,
                   shell_tangents: Sequence, points: Sequence[np.ndarray], pair_potential: str) -> dict:
    """Per wall of a periodic cell of ``length`` [nm]: the sublattice signs of its atoms (``points``, the
    embedded reference coordinates, in :func:`cntatomistic.structures.nanotube`'s order) and the block ``A``
    [nN/nm] over its (shell, inner field) dofs (module docstring); ``spaces`` the walls' shell spaces,
    ``shell_tangents`` their tangents at rest. Also ``hessian_time_s`` and the atoms of each wall."""
    import time

    from cntatomistic.materials import tube_hessian
    from contactlaws.nanotube import Nanotube
    from shellfe.embedded import EmbeddedCloud

    if pair_potential not in INTRALAYER:
        raise ValueError(f"pair_potential must be one of {sorted(INTRALAYER)} (got {pair_potential!r})")
    signs, blocks, atoms = [], [], []
    t0 = time.perf_counter()
    for (n, m), space, K0, t in zip(walls, spaces, shell_tangents, points):
        cells = round(length / Nanotube(n, m, a_cc).axial_period)
        x, H = tube_hessian(n, m, cells, a_cc, INTRALAYER[pair_potential])
        if len(x) != len(t):
            raise ValueError(f"CNT{(n, m)}: the lattice has {len(x)} atoms, the wall carries {len(t)}")
        if not mesh_fits(space.n_nodes, len(x)):
            raise ValueError(f"CNT{(n, m)}: {space.n_nodes} control points are too many for the inner field over "
                             f"{len(x)} atoms (at most {int(MESH_SHARE * len(x) / 2)}); take a coarser mesh")
        sign = sublattice_signs(x, length)
        B = EmbeddedCloud(space, t, basis_signs=sign).B
        k = space.n_dofs
        K0 = sps.csr_matrix(K0)
        shell = sps.block_diag([K0, sps.csr_matrix((k, k))], format="csr")
        A = (B.T @ H @ B - shell).tocsr()
        signs.append(sign)
        blocks.append(0.5 * (A + A.T))
        atoms.append(len(x))
    return {"basis_signs": signs, "wall_stiffness": blocks, "atoms": atoms,
            "hessian_time_s": time.perf_counter() - t0}
