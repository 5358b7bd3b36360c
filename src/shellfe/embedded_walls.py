"""What points embedded in coaxial walls are and how they interact (the input of :class:`shellfe.walls.WallSystem`
when the walls interact through pair sums instead of a contact law), and the walls' own quadratic energy."""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sps

from .embedded import PairPotential
from .embedded_normals import NormalPairPotential


@dataclass(frozen=True)
class EmbeddedInteraction:
    """Walls interacting through embedded points (:mod:`shellfe.embedded`): ``points`` one array (m, 2) of
    reference coordinates (theta1 [nm], theta2 [rad]) per wall, ``potential`` a
    :class:`~shellfe.embedded.PairPotential` (or None), ``period`` [nm] the axial cell of periodic walls (None:
    finite); ``normal_potential`` (:class:`~shellfe.embedded_normals.NormalPairPotential`) a part that depends on
    each point's normal, the plane through its three ``neighbours`` (one (m, 3) index array per wall).

    ``basis_signs`` (one (m,) array of +-1 per wall): each wall gets an inner field on its own space that moves
    its points of the two signs apart (:class:`~shellfe.embedded.EmbeddedCloud`); its dofs follow all walls'
    shell dofs. ``inner_mesh`` (n_axial, n_circ): the inner fields' elements, same degree (default: the walls'). ``wall_stiffness`` (one sparse symmetric matrix per wall, or None, [nN/nm]) adds the energy
    ``1/2 z^T A z`` over that wall's dofs ``z = (q_u, q_s)`` (e.g. a lattice's stiffness in the wall's dofs less the
    shell's own at rest, so that the wall responds as the lattice to second order)."""

    points: Sequence[np.ndarray]
    potential: PairPotential | None
    period: float | None = None
    normal_potential: NormalPairPotential | None = None
    neighbours: Sequence[np.ndarray] | None = None
    basis_signs: Sequence[np.ndarray] | None = None
    wall_stiffness: Sequence[Any] | None = None
    inner_mesh: tuple[int, int] | None = None

    def __post_init__(self) -> None:
        if self.potential is None and self.normal_potential is None:
            raise ValueError("EmbeddedInteraction needs a potential, a normal_potential or both")
        if self.normal_potential is not None and (self.neighbours is None or len(self.neighbours) != len(self.points)):
            raise ValueError("a normal_potential needs neighbours: three per point, one array per wall")
        for name in ("basis_signs", "wall_stiffness"):
            v = getattr(self, name)
            if v is not None and len(v) != len(self.points):
                raise ValueError(f"{name} needs one entry per wall ({len(self.points)}), got {len(v)}")


def scatter_blocks(blocks: Sequence[Any], dofs: Sequence[np.ndarray], n: int) -> sps.csr_matrix:
    """One (n, n) sparse matrix from per-wall blocks (None: none) at each wall's system ``dofs``."""
    out = sps.csr_matrix((n, n))
    for A, d in zip(blocks, dofs):
        if A is None:
            continue
        A = sps.coo_matrix(A)
        if A.shape != (len(d), len(d)):
            raise ValueError(f"wall_stiffness block of shape {A.shape} does not match the wall's {len(d)} dofs")
        out = out + sps.csr_matrix((A.data, (d[A.row], d[A.col])), shape=(n, n))
    return out.tocsr()
