"""Walls that interact through their own atoms: the ``fe.interaction = "atoms"`` option of ``fe-both``.

Each wall of the shell engine carries the atoms of its ideal lattice (the chirality's, as
:func:`cntatomistic.structures.nanotube` builds them for the molecular statics), embedded at their reference
coordinates on the wall's reference cylinder (:mod:`shellfe.embedded`); neighbouring walls interact through the
atomistic pair potential between those atoms instead of a contact law. The walls' elasticity stays the
Kirchhoff-Love shell's. What the law approximates is then exact: how the registry pattern's forcing splits
between two curved walls, the pattern's shorter waves, and coincidences of the two lattices' harmonics that a
registry law cannot couple (the twisting of rotationally commensurate pairs). What it cannot have is the atoms'
own relaxation below the mesh (each atom moves with its wall).

Cost: the pair sums grow with the atoms (about 100 partners per atom within 3 sigma) but not with the mesh;
the periodic cell of whole common periods keeps them small (``docs/validation.md`` measures the trade). Finite
walls carry whole unit cells, so their lengths must be whole numbers of their axial periods; the atoms of the
ends interact as any other (no edge chemistry: an open end's dangling bonds are not modelled).
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from shellfe.embedded import PairPotential, lennard_jones

#: nN nm per eV
EV_TO_NN_NM = 0.1602176634

#: The pair potentials the atoms interact through, by the name of the reference potential whose interlayer part
#: they are. ``LJ-AIREBO``: AIREBO's carbon-carbon LJ (Stuart, Tutein & Harrison, J. Chem. Phys. 112, 6472 (2000);
#: epsilon and sigma of LAMMPS' shipped CH.airebo), switched off by ``1 - t^2 (3 - 2 t)`` between 2.16 and 3 sigma
#: as LAMMPS' ``pair_style airebo`` does. Between the walls (r > 2^(1/6) sigma nearly always, and no bonds) that is
#: the whole interlayer term.
PAIR_POTENTIALS: dict[str, dict[str, float]] = {
    "LJ-AIREBO": {"epsilon_eV": 0.002843732471143, "sigma_nm": 0.34, "switch_on_sigma": 2.16, "cutoff_sigma": 3.0},
}


def pair_potential(name: str) -> PairPotential:
    """The :class:`shellfe.embedded.PairPotential` of :data:`PAIR_POTENTIALS` ``name`` (energies in nN nm)."""
    if name not in PAIR_POTENTIALS:
        raise ValueError(f"pair_potential must be one of {sorted(PAIR_POTENTIALS)} (got {name!r}); KC's "
                         f"normal-dependent form needs each atom's normal and is not available for embedded atoms")
    p = PAIR_POTENTIALS[name]
    s = p["sigma_nm"]
    return lennard_jones(p["epsilon_eV"] * EV_TO_NN_NM, s, p["cutoff_sigma"] * s, p["switch_on_sigma"] * s)


def wall_points(walls: Sequence[tuple[int, int]], a_cc: float, lengths: Sequence[float] | float,
                periodic: bool = True) -> list[np.ndarray]:
    """Reference coordinates (theta1 [nm], theta2 [rad] in [0, 2 pi)) of the atoms of each wall (bond length
    ``a_cc`` [nm]); each wall's length [nm] (one for all or one per wall) must hold a whole number of its axial
    periods. Periodic cells: theta1 in [0, L). Finite walls: each centred on theta1 = 0, as the engine's open walls
    (and as the statics' coaxial tubes, whose shorter inner tube is centred in the outer one)."""
    from cntatomistic.structures import nanotube
    from contactlaws.nanotube import Nanotube

    lengths = [float(lengths)] * len(walls) if np.isscalar(lengths) else [float(x) for x in lengths]
    if len(lengths) != len(walls):
        raise ValueError(f"lengths needs one length per wall ({len(walls)}), got {len(lengths)}")
    out = []
    for (n, m), L in zip(walls, lengths):
        T = Nanotube(n, m, a_cc).axial_period
        cells = round(L / T)
        if cells < 1 or abs(cells * T - L) > 1e-6 * L:
            raise ValueError(f"the wall of {L} nm is not a whole number of CNT({n},{m})'s axial period {T:.6f} nm: "
                             f"the embedded atoms need whole unit cells (give lengths of whole periods)")
        x, _ = nanotube(n, m, cells, a_cc)
        axial = x[:, 0] if periodic else x[:, 0] - 0.5 * cells * T
        out.append(np.stack([axial, np.mod(np.arctan2(x[:, 2], x[:, 1]), 2 * math.pi)], 1))
    return out
