"""Walls that interact through their own atoms: the ``fe.interaction = "atoms"`` option of ``fe-both``.

Each wall of the shell engine carries the atoms of its ideal lattice (the chirality's, as
:func:`cntatomistic.structures.nanotube` builds them for the molecular statics), embedded at their reference
coordinates on the wall's reference cylinder (:mod:`shellfe.embedded`); neighbouring walls interact through the
reference's interlayer potential between those atoms instead of a contact law: AIREBO's LJ (``LJ-AIREBO``), or KC
with each atom's normal from its three neighbours (``KC-REBO``, :mod:`shellfe.embedded_normals`). The walls'
elasticity stays the
Kirchhoff-Love shell's. What the law approximates is then exact: how the registry pattern's forcing splits
between two curved walls, the pattern's shorter waves, and coincidences of the two lattices' harmonics that a
registry law cannot couple (the twisting of rotationally commensurate pairs). What it cannot have is the atoms'
own relaxation below the mesh (each atom moves with its wall).

Cost: the pair sums grow with the atoms (about 100 partners per atom within LJ's 3 sigma, 300 within KC's 1.6 nm)
but not with the mesh; the periodic cell of whole common periods, at least twice the cutoff, keeps them small
(``docs/validation.md`` measures the trade). Finite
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


#: KC (Kolmogorov-Crespi, LAMMPS' ``kolmogorov/crespi/full``) with the constants of the paper's Appendix A (Ouyang et
#: al. 2018), as the KC statics use them: lengths [nm], energies [meV], plainly cut at 1.6 nm; normals from the
#: three intralayer neighbours (the plane through them, as LAMMPS does)
KC_PAPER = {"z0": 0.333, "C0": 21.84, "C2": 12.06, "C4": 4.711, "C": 6.678e-4, "delta": 0.07718, "lambda": 31.43,
            "A": 12.66, "cutoff": 1.6}
#: where KC's normal-dependent repulsion is summed [nm]: exp(-lambda (r - z0)) is 4e-7 there, the rest of the sum
#: (the isotropic -A (z0/r)^6) runs to the full cutoff
KC_REPULSION_CUTOFF = 0.8
MEV_TO_NN_NM = 1.602176634e-4


def kc_potentials(p: dict[str, float] = KC_PAPER) -> tuple:
    """KC as two engine potentials [nN nm]: the normal-dependent repulsion ``exp(-lambda (r - z0)) [C + f(rho_ab) +
    f(rho_ba)]``, ``f(rho) = exp(-t) (C0 + C2 t + C4 t^2)``, ``t = rho^2 / delta^2``, ``rho_ab^2 = r^2 - (n_a . d)^2``
    (a :class:`shellfe.embedded_normals.NormalPairPotential`, to :data:`KC_REPULSION_CUTOFF`), and the dispersion
    ``-A (z0 / r)^6`` (a :class:`shellfe.embedded.PairPotential`, to the full cutoff)."""
    from shellfe.embedded_normals import NormalPairPotential

    z0, dl, lam = p["z0"], p["delta"], p["lambda"]
    C0, C2, C4, C, A = (p[k] * MEV_TO_NN_NM for k in ("C0", "C2", "C4", "C", "A"))

    def f(t):
        e = np.exp(-t)
        poly, d1, d2 = C0 + C2 * t + C4 * t * t, C2 + 2 * C4 * t, 2 * C4
        return e * poly, e * (d1 - poly), e * (d2 - 2 * d1 + poly)

    def repulsion(r, pa, pb):
        G = np.exp(-lam * (r - z0))
        (fa, fa1, fa2), (fb, fb1, fb2) = f((r * r - pa * pa) / dl ** 2), f((r * r - pb * pb) / dl ** 2)
        tr, trr, tpp = 2 * r / dl ** 2, 2 / dl ** 2, -2 / dl ** 2
        ta, tb = -2 * pa / dl ** 2, -2 * pb / dl ** 2
        bracket = C + fa + fb
        e = G * bracket
        d = np.stack([G * (-lam * bracket + (fa1 + fb1) * tr), G * fa1 * ta, G * fb1 * tb], -1)
        H = np.zeros((len(r), 3, 3))
        H[:, 0, 0] = G * (lam * lam * bracket - 2 * lam * (fa1 + fb1) * tr + (fa2 + fb2) * tr * tr + (fa1 + fb1) * trr)
        H[:, 0, 1] = H[:, 1, 0] = G * (-lam * fa1 * ta + fa2 * tr * ta)
        H[:, 0, 2] = H[:, 2, 0] = G * (-lam * fb1 * tb + fb2 * tr * tb)
        H[:, 1, 1] = G * (fa2 * ta * ta + fa1 * tpp)
        H[:, 2, 2] = G * (fb2 * tb * tb + fb1 * tpp)
        return e, d, H

    def dispersion(r):
        q = A * z0 ** 6
        return -q / r ** 6, 6 * q / r ** 7, -42 * q / r ** 8

    return NormalPairPotential(repulsion, KC_REPULSION_CUTOFF), PairPotential(dispersion, p["cutoff"])


def pair_potential(name: str) -> PairPotential:
    """The radial part of :data:`INTERACTIONS` ``name`` as a :class:`shellfe.embedded.PairPotential` [nN nm]: all of
    LJ-AIREBO, KC-REBO's dispersion."""
    _check(name)
    if name == "KC-REBO":
        return kc_potentials()[1]
    p = PAIR_POTENTIALS[name]
    s = p["sigma_nm"]
    return lennard_jones(p["epsilon_eV"] * EV_TO_NN_NM, s, p["cutoff_sigma"] * s, p["switch_on_sigma"] * s)


def normal_potential(name: str):
    """The normal-dependent part of :data:`INTERACTIONS` ``name`` (a
    :class:`shellfe.embedded_normals.NormalPairPotential`), or None (LJ-AIREBO has none)."""
    _check(name)
    return kc_potentials()[0] if name == "KC-REBO" else None


def cutoff(name: str) -> float:
    """The longest cutoff [nm] of :data:`INTERACTIONS` ``name``."""
    n = normal_potential(name)
    return max(pair_potential(name).cutoff, n.cutoff if n is not None else 0.0)


#: the interlayer potentials the atoms can interact through, by the reference potential's name
INTERACTIONS = ("LJ-AIREBO", "KC-REBO")


def _check(name: str) -> None:
    if name not in INTERACTIONS:
        raise ValueError(f"pair_potential must be one of {list(INTERACTIONS)} (got {name!r})")


def unit_cells(n: int, m: int, a_cc: float, length: float) -> int:
    """How many axial unit cells of CNT(n, m) (bond ``a_cc`` [nm]) make ``length`` [nm]; a ValueError where that is
    not a whole number (the embedded atoms are whole unit cells)."""
    from contactlaws.nanotube import Nanotube

    T = Nanotube(n, m, a_cc).axial_period
    cells = round(length / T)
    if cells < 1 or abs(cells * T - length) > 1e-6 * max(length, T):
        raise ValueError(f"the wall of {length} nm is not a whole number of CNT({n},{m})'s axial period {T:.6f} nm "
                         f"({length / T:.4f}): the embedded atoms are whole unit cells, give lengths of whole axial "
                         f"periods")
    return cells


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
        cells = unit_cells(n, m, a_cc, L)
        T = Nanotube(n, m, a_cc).axial_period
        x, _ = nanotube(n, m, cells, a_cc)
        axial = x[:, 0] if periodic else x[:, 0] - 0.5 * cells * T
        out.append(np.stack([axial, np.mod(np.arctan2(x[:, 2], x[:, 1]), 2 * math.pi)], 1))
    return out


def wall_neighbours(x: np.ndarray, period: float | None) -> np.ndarray:
    """Each atom's three nearest atoms of its own wall (m, 3), from positions ``x`` (m, 3) [nm] (the minimum image
    along a periodic cell of ``period`` [nm]): the triple whose plane is the atom's normal, as LAMMPS'
    ``kolmogorov/crespi/full`` takes it from the intralayer neighbours within 0.2 nm."""
    from scipy.spatial import cKDTree

    y = x - x.min(0)
    if period is not None:
        y[:, 0] = np.mod(x[:, 0], period)
        y[y[:, 0] >= period, 0] = 0.0
        tree = cKDTree(y, boxsize=np.array([period, 4 * (y[:, 1:].max() + 1), 4 * (y[:, 1:].max() + 1)]))
    else:
        tree = cKDTree(y)
    dist, idx = tree.query(y, k=4)
    if not np.all(dist[:, 3] < 0.2):
        raise ValueError("an atom has fewer than three neighbours within 0.2 nm (an open edge?): its normal is "
                         "undefined")
    return idx[:, 1:]
