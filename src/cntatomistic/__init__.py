"""Atomistic reference with LAMMPS (optional ``[md]`` extra).

* :mod:`.adapter` -- loads LAMMPS (``lammps_available``, ``new_lammps``, ``LammpsUnavailable``);
* :mod:`.structures` -- flat bilayers, nanotubes CNT(n, m), coaxial multi-walled tubes (nm);
* :mod:`.potentials` -- LJ / KC / Lebedeva interlayer potentials with parameter files
  written from the paper's Appendix A constants;
* :mod:`.scans` -- rigid flat-bilayer scans ``Psi_flat(g_n, g_a, g_z)`` (Eq. (e:Psif));
* :mod:`.tubes` -- rigid-tube scans and molecular statics of double-walled tube
  pull-out and twisting.

Importing this package does not import LAMMPS; the functions that run it raise
:class:`LammpsUnavailable` with an install hint when the extra is missing.
"""
from .adapter import LammpsUnavailable, lammps_available, new_lammps
from .potentials import InterlayerPotential, interlayer_potential
from .structures import A_CC, Structure, coaxial_tubes, flat_bilayer, graphene_sheet, nanotube

__all__ = ["LammpsUnavailable", "lammps_available", "new_lammps", "InterlayerPotential", "interlayer_potential",
           "A_CC", "Structure", "coaxial_tubes", "flat_bilayer", "graphene_sheet", "nanotube",
           "flat_scan", "rigid_tube_scan", "tube_statics"]


def __getattr__(name):
    if name == "flat_scan":
        from .scans import flat_scan

        return flat_scan
    if name in ("rigid_tube_scan", "tube_statics"):
        from . import tubes

        return getattr(tubes, name)
    raise AttributeError(name)
