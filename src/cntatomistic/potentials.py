"""Interlayer potentials for LAMMPS, with parameter files written from the paper's constants.

Appendix A (s:contact_pressure) of the paper:

* LJ (Eq. (eq:vdw)): ``sigma = 3.4 A``, ``epsilon = 2.8437 meV``;
* KC (Eq. (eq:vdw_KC)), constants of Ouyang et al. (2018) as printed in the paper:
  ``z0 = 3.33 A, C0 = 21.84, C2 = 12.06, C4 = 4.711, C = 6.678e-4, A = 12.66 meV,
  delta = 0.7718 A, lambda = 3.143 1/A``; LAMMPS ``kolmogorov/crespi/full`` cut at 16 A,
  by default without the Ouyang taper (``taper=True`` switches it on): untapered, the rigid
  AB binding energy is -48.8 meV/atom, the paper's Table pot_comp value (-48.90); tapered
  it is -41.1 meV/atom;
* Lebedeva (Eq. (eq:vdw_Leb)), constants of Lebedeva et al. (2011) as printed in the
  paper: ``A = 10.510, B = 11.652, C = 35.883 meV, z0 = 3.34 A, alpha = 4.16 1/A,
  D1 = -0.86232 1/A^2, D2 = 0.1005 1/A^4, lambda1 = 0.487 1/A^2, lambda2 = 0.46445 1/A^2``;
  LAMMPS ``lebedeva/z`` (normals along z: flat sheets only).

The files shipped with LAMMPS differ: ``CC.Lebedeva`` has the line of Lebedeva et al.
(2012, Chem. Phys. Lett.) active (``C = 29.5 meV``, ``D2 = 0.10049``, ``lambda1 = 0.48703``),
``CC.KC-full`` the original Kolmogorov-Crespi (2005) constants. The runs here use only
the files this module writes; their text and SHA-256 go into every dataset.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

#: LJ constants of Appendix A (Eq. (eq:vdw)): epsilon [eV], sigma [Angstrom]
LJ_EPSILON_EV = 2.8437e-3
LJ_SIGMA_A = 3.4

#: KC constants of Appendix A (Ouyang et al. 2018): lengths in Angstrom, energies in meV
KC_PAPER = dict(z0=3.33, C0=21.84, C2=12.06, C4=4.711, C=6.678e-4, delta=0.7718, lambda_=3.143, A=12.66)
#: Lebedeva constants of Appendix A (Lebedeva et al. 2011): Angstrom, meV
LEBEDEVA_PAPER = dict(A=10.510, B=11.652, C=35.883, z0=3.34, alpha=4.16, D1=-0.86232, D2=0.1005,
                      lambda1=0.487, lambda2=0.46445)

#: normal-vector neighbour cutoff of kolmogorov/crespi/full [Angstrom] (same as the shipped file)
KC_NORMAL_RCUT = 2.0


def kc_file_text() -> str:
    """``CC.KC-full.paper``: LAMMPS kolmogorov/crespi/full format, paper's constants."""
    p = KC_PAPER
    return ("# Kolmogorov-Crespi constants of Ouyang et al. (2018) as printed in Appendix A of\n"
            "# Mokhalingam, Gupta & Sauer, PRB 109, 035435 (2024). Written by contactlaws.atomistic.\n"
            "#      z0     C0     C2     C4       C        delta   lambda  A      S    rcut\n"
            f"C  C  {p['z0']}  {p['C0']}  {p['C2']}  {p['C4']}  {p['C']}  {p['delta']}  {p['lambda_']}  "
            f"{p['A']}  1.0  {KC_NORMAL_RCUT}\n")


def lebedeva_file_text() -> str:
    """``CC.Lebedeva.paper``: LAMMPS lebedeva/z format, paper's constants."""
    p = LEBEDEVA_PAPER
    return ("# Lebedeva et al. (2011) constants as printed in Appendix A of\n"
            "# Mokhalingam, Gupta & Sauer, PRB 109, 035435 (2024). Written by contactlaws.atomistic.\n"
            "# energies in meV; S scales A, B, C\n"
            "#      A       B       C       z0    alpha  D1        D2      lambda1 lambda2  S\n"
            f"C  C  {p['A']}  {p['B']}  {p['C']}  {p['z0']}  {p['alpha']}  {p['D1']}  {p['D2']}  "
            f"{p['lambda1']}  {p['lambda2']}  1.0\n")


def sha256(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class InterlayerPotential:
    """A LAMMPS interlayer potential between molecules (layers / walls).

    ``style`` and ``style_args`` form the hybrid/overlay sub-style; ``coeffs`` are
    ``pair_coeff`` lines with ``{file}`` placeholders; ``files`` maps file names to
    their text (written next to the run); ``modify`` are extra ``pair_modify`` words.
    ``cutoff`` [Angstrom]. ``normals``: "z" if the style assumes normals along z.
    """

    name: str
    style: str
    style_args: str
    coeffs: tuple[str, ...]
    cutoff: float
    files: dict[str, str] = field(default_factory=dict)
    modify: str = ""
    normals: str = "neighbours"
    note: str = ""
    #: a whole-system style (e.g. AIREBO): the commands are ``coeffs`` verbatim and the
    #: interlayer energy is E(g) - E(layers far apart) (rigid layers)
    whole_system: bool = False
    #: store the file text in dataset attributes (False for big files shipped with LAMMPS)
    embed_text: bool = True

    def write_files(self, directory: str | Path) -> dict[str, Path]:
        directory = Path(directory)
        out = {}
        for fname, text in self.files.items():
            path = directory / fname
            path.write_text(text)
            out[fname] = path
        return out

    def commands(self, directory: str | Path, pairs: list[tuple[int, int]], rebo_file: str | None = None,
                 ntypes: int = 2) -> list[str]:
        """``pair_style`` / ``pair_coeff`` lines. ``pairs`` are the interacting type pairs
        (i < j); with ``rebo_file`` the intralayer REBO is overlaid on all types."""
        self.write_files(directory)
        style = f"{self.style} {self.style_args}".strip()
        if self.whole_system:
            if rebo_file is not None:
                raise ValueError(f"{self.name} already contains the intralayer terms; do not overlay REBO")
            return [f"pair_style {style}"] + ["pair_coeff " + c.format(dir=directory, C=" ".join(["C"] * ntypes))
                                              for c in self.coeffs]
        cmds = []
        if rebo_file is None:
            cmds.append(f"pair_style hybrid/overlay {style}")
            cmds.append("pair_coeff * * none")
        else:
            cmds.append(f"pair_style hybrid/overlay rebo {style}")
            cmds.append(f"pair_coeff * * rebo {rebo_file} " + " ".join(["C"] * ntypes))
        for line in self.coeffs:
            if "{i}" in line:
                for i, j in pairs:
                    cmds.append("pair_coeff " + line.format(i=i, j=j, dir=directory, C=" ".join(["C"] * ntypes)))
            else:
                cmds.append("pair_coeff " + line.format(dir=directory, C=" ".join(["C"] * ntypes)))
        if self.modify:
            cmds.append(f"pair_modify pair {self.style} {self.modify}")
        return cmds

    def attributes(self) -> dict[str, object]:
        """Every setting, for dataset attributes."""
        return {
            "potential": self.name, "pair_style": f"{self.style} {self.style_args}".strip(),
            "pair_coeff": list(self.coeffs), "pair_modify": self.modify, "cutoff_angstrom": self.cutoff,
            "potential_files": {k: {"sha256": sha256(v), "text": v if self.embed_text else
                                    "(shipped with the LAMMPS wheel, share/lammps/potentials; not repeated)"}
                                for k, v in self.files.items()},
            "normals": self.normals, "potential_note": self.note,
        }


LJ_STYLES = ("lj/cut-shift", "lj/smooth/linear", "lj/cut")


def interlayer_potential(name: str, cutoff: float | None = None, lj_style: str = "lj/smooth/linear",
                         taper: bool = False) -> InterlayerPotential:
    """The paper's interlayer potential ``name`` ("LJ", "KC", "Lebedeva").

    ``cutoff`` [Angstrom]: LJ default 6 sigma (20.4 A), KC 16 A,
    Lebedeva 20 A. ``lj_style``: "lj/smooth/linear" (energy and force go to zero
    at the cutoff; default), "lj/cut-shift" (energy shifted to zero at the cutoff)
    or "lj/cut" (plain truncation; its cutoff artefacts dominate the tiny LJ
    corrugation, use only to show them). ``taper``: KC only, the Ouyang taper
    (``tap_flag 1``) over the cutoff.
    """
    if name == "LJ":
        rc = 6.0 * LJ_SIGMA_A if cutoff is None else float(cutoff)
        if lj_style not in LJ_STYLES:
            raise ValueError(f"lj_style must be one of {LJ_STYLES}, got {lj_style!r}")
        style = "lj/cut" if lj_style.startswith("lj/cut") else lj_style
        modify = "shift yes" if lj_style == "lj/cut-shift" else ""
        return InterlayerPotential(
            "LJ", style, f"{rc}", (f"{{i}} {{j}} {style} {LJ_EPSILON_EV} {LJ_SIGMA_A}",), rc, modify=modify,
            normals="none", note=f"LJ sigma {LJ_SIGMA_A} A, epsilon {LJ_EPSILON_EV} eV (Appendix A, Eq. (eq:vdw)); {lj_style}")
    if name == "KC":
        rc = 16.0 if cutoff is None else float(cutoff)
        return InterlayerPotential(
            "KC", "kolmogorov/crespi/full", f"{rc} {int(bool(taper))}", ("* * kolmogorov/crespi/full {dir}/CC.KC-full.paper {C}",), rc,
            files={"CC.KC-full.paper": kc_file_text()},
            note="KC constants of Ouyang et al. 2018 as printed in Appendix A; "
                 f"taper {'on (tap_flag 1)' if taper else 'off (tap_flag 0), plain cutoff'}; "
                 "interactions between different molecule ids only")
    if name == "Lebedeva":
        rc = 20.0 if cutoff is None else float(cutoff)
        return InterlayerPotential(
            "Lebedeva", "lebedeva/z", f"{rc}", ("{i} {j} lebedeva/z {dir}/CC.Lebedeva.paper C C",), rc,
            files={"CC.Lebedeva.paper": lebedeva_file_text()}, normals="z",
            note="Lebedeva et al. 2011 constants as printed in Appendix A (C = 35.883 meV), not the active "
                 "line of the shipped CC.Lebedeva (C = 29.5 meV, Lebedeva et al. 2012)")
    if name == "LJ-AIREBO":
        from .adapter import shipped_potentials_dir

        cutlj = 3.0 if cutoff is None else float(cutoff) / LJ_SIGMA_A
        text = (shipped_potentials_dir() / "CH.airebo").read_text()
        return InterlayerPotential(
            "LJ-AIREBO", "airebo", f"{cutlj} 1 1", ("* * {dir}/CH.airebo {C}",), cutlj * LJ_SIGMA_A,
            files={"CH.airebo": text}, normals="none", whole_system=True, embed_text=False,
            note="AIREBO (Stuart 2000, shipped CH.airebo: epsilon_CC 2.84 meV, sigma_CC 3.40 A) with its LJ "
                 f"cut at {cutlj} sigma and its bond-order switch of LJ below 2^(1/6) sigma; interlayer energy "
                 "= E(g) - E(layers far apart)")
    raise ValueError(f"unknown interlayer potential {name!r}; choose 'LJ', 'KC', 'Lebedeva' or 'LJ-AIREBO'")
