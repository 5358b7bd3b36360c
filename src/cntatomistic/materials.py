"""Shell constants of a graphene wall measured with the reference's own intralayer potential.

The shell engine's sheet (:class:`shellfe.materials.SheetMaterial`) needs the 2D Lame constants
``lam``, ``mu`` [N/m = nN/nm] and the bending stiffness ``c_b`` [nN nm] (paper Appendix B, Table
coil_param). They are measured here with LAMMPS on the potential that the flexible statics use
between bonded atoms (``"airebo"``: AIREBO, REBO with its LJ and torsion, the paper's REBO+LJ;
``"rebo"``: REBO alone, as under KC):

* **membrane**: a periodic sheet is strained homogeneously (box and atoms together, the atoms then
  relaxed at fixed box: the internal relaxation of the two sublattices), and the energy per reference
  area is fitted by ``W = W0 + s (e_x + e_y) + C11 (e_x^2 + e_y^2) / 2 + C12 e_x e_y`` on a small grid
  of strains; graphene is isotropic at this order, so ``lam = C12`` and ``mu = (C11 - C12) / 2``;
* **bending**: relaxed periodic single-walled tubes of several radii ``R``; the energy per atom above the
  relaxed sheet, per reference area per atom, fitted by ``c_b / (2 R^2) + d / R^4``;
* **free radius**: the same relaxed tubes are wider than their chirality radius ``R`` (the bonds stretch with the
  curvature): ``R_relaxed - R = eps R + e(theta) / R``, ``e`` interpolated between zigzag and armchair walls
  (:func:`contactlaws.nanotube.free_radius`); ``eps`` is the built lattice's misfit (REBO's bond is 0.142 nm).
"""
from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .adapter import shipped_potentials_dir
from .runner import LammpsSession
from .structures import A_CC, Structure, graphene_sheet, nanotube

EV_PER_A2_TO_N_PER_M = 16.021766            # 1 eV/A^2 = 16.02 N/m
EV_TO_NN_NM = 0.16021766                    # 1 eV = 0.1602 nN nm
INTRALAYER = {"airebo": ("airebo 3.0 1 1", "CH.airebo"), "rebo": ("rebo", "CH.rebo")}


@dataclass
class ShellConstants:
    """Measured shell constants: ``lam``, ``mu`` [N/m], ``c_b`` [nN nm]; ``E_2d`` [N/m] and ``nu`` derived;
    the fitted data and their residuals for the record."""

    intralayer: str
    lam: float
    mu: float
    c_b: float
    a_cc: float
    membrane_rms: float                     #: RMS residual of the membrane fit [N/m]
    bending_rms: float                      #: RMS residual of the bending fit [N/m]
    radius_excess_zigzag: float = 0.0       #: e_z [nm^2]: a relaxed free zigzag wall's radius is R + e_z / R
    radius_excess_armchair: float = 0.0     #: e_a [nm^2]: the same for armchair walls (contactlaws.nanotube.free_radius)
    hoop_prestrain: float = 0.0             #: uniform part of the free walls' expansion (the built bond's misfit)
    tubes: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def E_2d(self) -> float:
        """Plane-stress 2D Young's modulus [N/m]: 4 mu (lam + mu) / (lam + 2 mu)."""
        return 4.0 * self.mu * (self.lam + self.mu) / (self.lam + 2.0 * self.mu)

    @property
    def nu(self) -> float:
        """2D Poisson ratio lam / (lam + 2 mu)."""
        return self.lam / (self.lam + 2.0 * self.mu)

    def material_set(self) -> dict[str, float]:
        """The values of a ``graphene`` material set (``lam``, ``mu``, ``c_b``, and the rolled walls' radius excess
        ``radius_excess_zigzag`` / ``_armchair`` of :data:`contactlaws.nanotube.ROLLING_KEYS`)."""
        return {"lam": round(self.lam, 3), "mu": round(self.mu, 3), "c_b": round(self.c_b, 4),
                "radius_excess_zigzag": round(self.radius_excess_zigzag, 6),
                "radius_excess_armchair": round(self.radius_excess_armchair, 6)}


def _pair(intralayer: str):
    if intralayer not in INTRALAYER:
        raise ValueError(f"intralayer must be one of {sorted(INTRALAYER)}, got {intralayer!r}")
    style, fname = INTRALAYER[intralayer]
    path = shipped_potentials_dir() / fname

    def commands(_dir):
        return [f"pair_style {style}", f"pair_coeff * * {path} C"]
    return commands


def _sheet(na: int, nz: int, a_cc: float) -> Structure:
    xy = graphene_sheet(na, nz, a_cc)
    pos = np.column_stack([xy, np.zeros(len(xy))])
    box = np.array([[0.0, na * 3.0 * a_cc], [0.0, nz * math.sqrt(3.0) * a_cc], [-2.0, 2.0]])
    ones = np.ones(len(xy), int)          # periodic normal too: images 4 nm apart, beyond every cutoff
    return Structure(pos, ones, ones.copy(), box, (True, True, True), {"kind": "sheet"})


def membrane_constants(intralayer: str = "airebo", strain: float = 0.002, na: int = 4, nz: int = 7,
                       a_cc: float = A_CC, ftol: float = 1e-8) -> dict[str, float]:
    """``C11``, ``C12``, ``lam``, ``mu`` [N/m] about the built lattice (``a_cc``, as the reference's tubes are
    built), its energy per atom [eV], and that of the stress-free sheet (box relaxed) [eV] (module docstring);
    ``strain`` is the largest strain of the 3 x 3 grid (small: the fit is quadratic)."""
    if not 0.0 < strain < 0.05:
        raise ValueError(f"strain must be in (0, 0.05), got {strain!r}")
    s = _sheet(na, nz, a_cc)
    area0 = (s.box[0, 1] - s.box[0, 0]) * (s.box[1, 1] - s.box[1, 0]) * 100.0      # A^2
    rows = []
    with LammpsSession(s, _pair(intralayer)) as S:
        S.cmd("min_style cg", f"minimize 0.0 {ftol} 2000 20000")
        e_ref = S.evaluate()
        for ex in (-strain, 0.0, strain):
            for ey in (-strain, 0.0, strain):
                S.cmd(f"change_box all x scale {1.0 + ex:.12f} y scale {1.0 + ey:.12f} remap units box",
                      f"minimize 0.0 {ftol} 2000 20000")
                rows.append((ex, ey, (S.evaluate() - e_ref) / area0 * EV_PER_A2_TO_N_PER_M))
                S.cmd(f"change_box all x scale {1.0 / (1.0 + ex):.12f} y scale {1.0 / (1.0 + ey):.12f} "
                      "remap units box")
        S.cmd("fix relax all box/relax x 0.0 y 0.0 couple none vmax 0.001", f"minimize 0.0 {ftol} 2000 20000",
              "unfix relax", f"minimize 0.0 {ftol} 2000 20000")
        e_free = S.evaluate()                    # the stress-free sheet: the reference of the bending energy
    ex, ey, w = (np.array(c) for c in zip(*rows))
    A = np.column_stack([np.ones_like(ex), ex + ey, 0.5 * (ex**2 + ey**2), ex * ey])
    coef, *_ = np.linalg.lstsq(A, w, rcond=None)
    c11, c12 = float(coef[2]), float(coef[3])
    return {"C11": c11, "C12": c12, "lam": c12, "mu": 0.5 * (c11 - c12), "prestress": float(coef[1]),
            "rms": float(np.sqrt(np.mean((A @ coef - w) ** 2))), "energy_per_atom_eV": e_ref / s.n_atoms,
            "free_energy_per_atom_eV": e_free / s.n_atoms}


def single_tube(n: int, m: int, cells: int, a_cc: float = A_CC) -> Structure:
    """One CNT(n, m) of ``cells`` axial periods in a box periodic along its axis ``x`` (1.5 nm of space around)."""
    x, geo = nanotube(n, m, cells, a_cc)
    L = cells * geo.axial_period
    r = geo.radius + 1.5
    ones = np.ones(len(x), int)
    return Structure(x, ones, ones.copy(), np.array([[0.0, L], [-r, r], [-r, r]]), (True, False, False), {})


def tube_strain_energy(n: int, m: int, intralayer: str = "airebo", cells: int | None = None, a_cc: float = A_CC,
                       ftol: float = 1e-8) -> dict[str, float]:
    """A relaxed periodic CNT(n, m) (axial box relaxed too): its mean radius [nm] and energy per atom [eV]."""
    geo_cells = cells
    if geo_cells is None:
        from contactlaws.nanotube import Nanotube

        geo_cells = max(1, math.ceil(1.2 / Nanotube(n, m, a_cc).axial_period))     # >= 1.2 nm: beyond REBO's reach
    s = single_tube(n, m, geo_cells, a_cc)
    x = s.positions
    with LammpsSession(s, _pair(intralayer)) as S:
        S.cmd("min_style cg", f"minimize 0.0 {ftol} 5000 50000", "fix relax all box/relax x 0.0 vmax 0.001",
              f"minimize 0.0 {ftol} 5000 50000", "unfix relax", f"minimize 0.0 {ftol} 5000 50000")
        e = S.evaluate()
        p = S.positions()
    radius = float(np.hypot(p[:, 1], p[:, 2]).mean()) / 10.0
    return {"n": n, "m": m, "atoms": len(x), "radius": radius, "energy_per_atom_eV": e / len(x)}


def shell_constants(intralayer: str = "airebo", tubes: Sequence[tuple[int, int]] = ((8, 0), (10, 0), (12, 0),
                    (14, 0), (17, 0), (20, 0), (8, 8), (12, 12)), a_cc: float = A_CC) -> ShellConstants:
    """Membrane and bending constants of graphene under ``intralayer`` (see module docstring)."""
    mem = membrane_constants(intralayer, a_cc=a_cc)
    e_sheet = mem["free_energy_per_atom_eV"]
    area_per_atom = 3.0 * math.sqrt(3.0) / 4.0 * a_cc**2                       # nm^2, reference sheet
    rows = [tube_strain_energy(n, m, intralayer, a_cc=a_cc) for n, m in tubes]
    R = np.array([t["radius"] for t in rows])
    w = np.array([(t["energy_per_atom_eV"] - e_sheet) * EV_TO_NN_NM / area_per_atom for t in rows])   # N/m
    A = np.column_stack([0.5 / R**2, 1.0 / R**4])
    coef, *_ = np.linalg.lstsq(A, w, rcond=None)
    for t, wi in zip(rows, w):
        t["strain_energy_per_area"] = float(wi)
    # the free walls' radius excess: R_relaxed - R = eps R + e(theta) / R, e(theta) = e_a + (e_z - e_a) cos^2(3 theta)
    from contactlaws.nanotube import Nanotube

    geo = [Nanotube(t["n"], t["m"], a_cc) for t in rows]
    r0 = np.array([g.radius for g in geo])
    c2 = np.array([math.cos(3.0 * g.chiral_angle) ** 2 for g in geo])
    B = np.column_stack([r0, (1.0 - c2) / r0, c2 / r0])
    eps, e_a, e_z = np.linalg.lstsq(B, R - r0, rcond=None)[0]
    notes = [f"membrane: 3 x 3 strains up to 0.2 %, prestress of the built lattice {mem['prestress']:.3g} N/m",
             f"free walls: R_relaxed - R = {eps:.3g} R + e/R with e = {e_z:.4g} nm^2 (zigzag), {e_a:.4g} nm^2 "
             f"(armchair), RMS {np.sqrt(np.mean((B @ [eps, e_a, e_z] - (R - r0)) ** 2)):.2g} nm",
             f"bending: {len(rows)} relaxed periodic tubes, R = {R.min():.3f}-{R.max():.3f} nm, fit c_b/(2R^2) + d/R^4 "
             f"(d = {coef[1]:.3g} nN nm^3)"]
    return ShellConstants(intralayer=intralayer, lam=mem["lam"], mu=mem["mu"], c_b=float(coef[0]), a_cc=a_cc,
                          membrane_rms=mem["rms"], bending_rms=float(np.sqrt(np.mean((A @ coef - w) ** 2))),
                          radius_excess_zigzag=float(e_z), radius_excess_armchair=float(e_a),
                          hoop_prestrain=float(eps), tubes=rows, notes=notes)


#: the reach of each intralayer potential's couplings [A]: REBO's three bonds (3.7 A), AIREBO's LJ within the
#: wall (3 sigma, 10.2 A); the coloured Hessian keeps all of them
HESSIAN_CUTOFF = {"rebo": 5.0, "airebo": 10.5}


@functools.lru_cache(maxsize=16)
def tube_hessian(n: int, m: int, cells: int, a_cc: float = A_CC, intralayer: str = "airebo",
                 ftol: float = 1e-10) -> tuple[np.ndarray, Any]:
    """One periodic CNT(n, m) of ``cells`` axial periods (bond ``a_cc`` [nm]), relaxed alone at that fixed length
    with ``intralayer``, and its Hessian there: (positions [nm], (3N, 3N) sparse Hessian [nN/nm], atoms in
    :func:`~cntatomistic.structures.nanotube`'s order), by coloured central differences of the LAMMPS forces
    (:func:`cntatomistic.hessian.coloured_hessian`) over the potential's whole reach (:data:`HESSIAN_CUTOFF`).
    The soft modes need that: at a 5 A cutoff with one-sided differences AIREBO's walls had rigid modes of
    -0.56 nN/nm and their 2-wave ring mode 5-20 % off. Cached per process (the mesh ladder builds the same walls
    at every level); the arrays are shared: do not modify them."""
    from .hessian import coloured_hessian
    from .polish import ForceProbe

    s = single_tube(n, m, cells, a_cc)
    with LammpsSession(s, _pair(intralayer)) as S:
        S.cmd("min_style cg", f"minimize 0.0 {ftol} 20000 200000")
        probe = ForceProbe(S, rotation_free=False)
        x = probe.x0.reshape(-1, 3).copy()
        H, _ = coloured_hessian(x, probe.raw, cutoff=HESSIAN_CUTOFF[intralayer],
                                period=float(s.box[0, 1] - s.box[0, 0]) * 10.0, central=True)
    x = x / 10.0
    x[:, 0] = np.mod(x[:, 0], s.box[0, 1] - s.box[0, 0])
    x.setflags(write=False)
    return x, (H * EV_PER_A2_TO_N_PER_M).tocsr()
