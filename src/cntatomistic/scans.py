"""Rigid flat-bilayer energy scans ``Psi_flat(g_n, g_a, g_z)`` (Eq. (e:Psif)) with LAMMPS.

Two rigid, periodic, AA-aligned sheets (no relaxation): the top sheet is moved to
each gap ``(g_n, g_a, g_z)`` [nm] and ``run 0`` gives the energy. Only the
interlayer potential is defined (``pair_coeff * * none`` plus the interlayer
sub-style between the two layers), so the energy is the interlayer energy alone;
intralayer terms of a rigid sheet would be a constant anyway. Energies are per
reference area of one sheet [nN/nm], tractions ``t = F_top / A`` [nN/nm^2] are the
total interlayer force on the top sheet per area (``t = -dPsi/dg``).
"""
from __future__ import annotations

import math
import platform
from collections.abc import Sequence

import numpy as np
import xarray as xr

from contactlaws import archive
from .adapter import EV_PER_A2_TO_NN_PER_NM, lammps_version
from .potentials import InterlayerPotential, interlayer_potential
from .runner import LammpsSession, Stopwatch
from .structures import A_CC, flat_bilayer

#: eV per Angstrom^3 -> nN/nm^2
EV_PER_A3_TO_NN_PER_NM2 = EV_PER_A2_TO_NN_PER_NM * 10.0


def registry_grid(a_cc: float = A_CC, n_a: int = 13, n_z: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Default tangential grid [nm]: ``g_a`` in steps of ``l_a/24`` over half a period
    (contains AA 0, the PsiT = 0 point l_a/8 = 3 a_cc/8, AB a_cc, SP 1.5 a_cc) and
    ``g_z`` in steps of ``l_z/4`` over half a period (0, sqrt(3) a_cc/4, l_z/2). The
    other halves follow from the mirror symmetries ``g_a -> -g_a``, ``g_z -> -g_z``."""
    l_a, l_z = 3.0 * a_cc, math.sqrt(3.0) * a_cc
    return np.arange(n_a) * l_a / 24.0, np.arange(n_z) * l_z / 4.0


def default_gn() -> np.ndarray:
    """Default normal gaps [nm]: 0.28-0.45 by 0.005, 0.46-1.0 by 0.02, 1.1-1.5 by 0.1."""
    return np.round(np.concatenate([np.arange(0.28, 0.4501, 0.005), np.arange(0.46, 1.0001, 0.02),
                                    np.arange(1.1, 1.5001, 0.1)]), 6)


def _check_grid(name: str, values: Sequence[float], positive: bool = False) -> np.ndarray:
    arr = np.asarray(values, dtype=float).ravel()
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a non-empty list of finite values in nm")
    if positive and np.any(arr <= 0.0):
        raise ValueError(f"{name} must be > 0 nm (got min {arr.min()})")
    if np.any(np.diff(arr) <= 0.0):
        raise ValueError(f"{name} must be strictly increasing")
    return arr


def flat_scan(potential: str | InterlayerPotential, g_n: Sequence[float] | None = None,
              g_a: Sequence[float] | None = None, g_z: Sequence[float] | None = None,
              na: int = 4, nz: int = 7, a_cc: float = A_CC, **potential_options) -> xr.Dataset:
    """Scan ``Psi_flat`` [nN/nm] and the traction [nN/nm^2] of a rigid bilayer.

    ``potential``: "LJ", "KC", "Lebedeva" or an :class:`InterlayerPotential`
    (``potential_options`` go to :func:`interlayer_potential`). Grids in nm
    (defaults :func:`default_gn`, :func:`registry_grid`). ``na x nz`` periodic
    rectangular cells (4 atoms each per sheet; the box may be smaller than the
    cutoff, LAMMPS then uses several periodic images).
    Returns a dataset with ``energy (g_n, g_a, g_z)``, ``traction (g_n, g_a, g_z, component)``,
    and every setting in the attributes (:func:`energy_per_atom` converts to meV/atom).
    """
    pot = potential if isinstance(potential, InterlayerPotential) else interlayer_potential(potential, **potential_options)
    gn = _check_grid("g_n", default_gn() if g_n is None else g_n, positive=True)
    ga_def, gz_def = registry_grid(a_cc)
    ga = _check_grid("g_a", ga_def if g_a is None else g_a)
    gz = _check_grid("g_z", gz_def if g_z is None else g_z)
    s = flat_bilayer(float(gn[0]), 0.0, 0.0, na=na, nz=nz, a_cc=a_cc)
    area_a2 = s.info["area"] * 100.0
    nat = s.info["atoms_per_sheet"]
    energy = np.empty((gn.size, ga.size, gz.size))
    traction = np.empty((gn.size, ga.size, gz.size, 3))
    clock = Stopwatch()
    with LammpsSession(s, lambda d: pot.commands(d, [(1, 2)])) as S:
        S.cmd("group top type 2")
        setup = list(S.log)
        top = S.types == 2
        cur = np.array([gn[0], 0.0, 0.0])
        e_ref = 0.0
        f_ref = np.zeros(3)
        if pot.whole_system:  # reference: same rigid layers far apart (beyond the cutoff)
            far = gn[0] + pot.cutoff / 10.0 + 1.0
            S.cmd(f"change_box all z final {s.box[2, 0] * 10.0} {(far + 2.0) * 10.0} units box",
                  f"displace_atoms top move 0 0 {(far - gn[0]) * 10.0:.12f} units box")
            e_ref = S.evaluate()
            f_ref = S.forces()[top].sum(axis=0)
            S.cmd(f"displace_atoms top move 0 0 {(gn[0] - far) * 10.0:.12f} units box")
        for i, n_ in enumerate(gn):
            for j, a_ in enumerate(ga):
                for k, z_ in enumerate(gz):
                    d = (np.array([n_, a_, z_]) - cur) * 10.0
                    S.cmd(f"displace_atoms top move {d[1]:.12f} {d[2]:.12f} {d[0]:.12f} units box")
                    cur = np.array([n_, a_, z_])
                    energy[i, j, k] = (S.evaluate() - e_ref) / area_a2 * EV_PER_A2_TO_NN_PER_NM
                    F = (S.forces()[top].sum(axis=0) - f_ref) / area_a2 * EV_PER_A3_TO_NN_PER_NM2
                    traction[i, j, k] = (F[2], F[0], F[1])
        commands = setup + ["loop: displace_atoms top move <d_a> <d_z> <d_n> units box; run 0 post no "
                            "(increments to the next grid point, Angstrom)"]
    wall = clock()
    area_per_atom = 3.0 * math.sqrt(3.0) / 4.0 * a_cc**2  # nm^2
    ds = xr.Dataset(
        {"energy": (("g_n", "g_a", "g_z"), energy,
                    {"units": "nN/nm", "long_name": "interlayer energy per reference area Psi_flat (rigid sheets)"}),
         "traction": (("g_n", "g_a", "g_z", "component"), traction,
                      {"units": "nN/nm^2", "long_name": "traction t = -dPsi/dg on the top sheet (n, a, z)"})},
        coords={"g_n": ("g_n", gn, {"units": "nm", "long_name": "normal gap"}),
                "g_a": ("g_a", ga, {"units": "nm", "long_name": "tangential gap along the armchair direction"}),
                "g_z": ("g_z", gz, {"units": "nm", "long_name": "tangential gap along the zigzag direction"}),
                "component": ("component", ["n", "a", "z"], {"units": "1", "long_name": "traction component"})})
    settings = pot.attributes()
    ds.attrs.update(archive.provenance(
        fidelity="atomistic", method="rigid flat bilayer scan (LAMMPS run 0, no relaxation)",
        engine=f"LAMMPS {lammps_version()} (PyPI wheel), serial", units_lammps="metal",
        a_cc_nm=a_cc, cells=[na, nz], atoms_per_sheet=nat, box_nm=s.box.tolist(), boundary=s.boundary(),
        area_nm2=s.info["area"], area_per_atom_nm2=area_per_atom,
        interlayer_energy_isolation=("E(g) - E(rigid layers far apart): the intralayer energy of rigid "
                                     "sheets cancels" if pot.whole_system else
                                     "only the interlayer sub-style is defined (pair_coeff * * none); "
                                     "rigid sheets, so no intralayer contribution"),
        lammps_commands=commands, wall_time_s=wall, points=int(energy.size), host=platform.node(),
        **settings))
    return ds


def energy_per_atom(energy: xr.DataArray | np.ndarray, a_cc: float = A_CC):
    """Energy per reference area [nN/nm] -> meV per atom of one sheet (area per atom
    ``3 sqrt(3)/4 a_cc^2``; 1 eV = 0.1602176634 nN nm)."""
    return energy * (3.0 * math.sqrt(3.0) / 4.0 * a_cc**2) / 0.1602176634 * 1.0e3
