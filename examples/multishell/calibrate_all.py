"""Fit the multi-shell law to the committed LAMMPS scans and write its parameter sets.

    python examples/multishell/calibrate_all.py [--max-shells 6] [--write]

Prints the fit error per shell count for LJ, KC and Lebedeva (corrugation RMS
error [nN/nm] over g_n 0.29-0.50 nm, the worst relative corrugation error for
g_n in 0.30-0.40 nm, and the residual of the per-gap projection on the shells,
which shows how many shells the data contain). With ``--write`` the chosen
fits go to ``plugins/multishell/src/contactlaws_multishell/parameter_sets``.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from contactlaws import archive
from contactlaws_multishell.calibrate import fit_multishell

PLUGIN = Path(__file__).resolve().parents[2] / "plugins/multishell/src/contactlaws_multishell"
#: shells and decay law of the registered sets: the smallest K beyond which the
#: corrugation error improves by less than 10 % (see the printed table / docs)
CHOICE = {"LJ": (3, "biexponential"), "KC": (5, "biexponential"), "Lebedeva": (2, "biexponential")}
GN_RANGE = (0.29, 0.50)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-shells", type=int, default=6)
    ap.add_argument("--write", action="store_true")
    args = ap.parse_args()
    print(f"{'potential':<9} {'decay law':<13} {'K':>2} {'RMS corr. err [nN/nm]':>22} {'max rel (0.30-0.40)':>20} "
          f"{'projection RMS [nN/nm]':>23}")
    for pot, (k_best, law) in CHOICE.items():
        scan = PLUGIN / "scans" / f"flat_{pot}.nc"
        ds = archive.read(scan)
        for decay in ("exponential", "biexponential"):
            for k in range(1, args.max_shells + 1):
                fit = fit_multishell(ds, k, gn_range=GN_RANGE, decay_law=decay, source=str(scan))
                mark = " <- registered" if (k, decay) == (k_best, law) else ""
                print(f"{pot:<9} {decay:<13} {k:>2} {fit.corrugation_rms:22.3e} {fit.corrugation_max_rel:20.3e} "
                      f"{fit.projection_residual:23.3e}{mark}")
                if args.write and ((k, decay) == (k_best, law) or (k == 1 and decay == "exponential")):
                    name = f"{pot}-scan-K{k}"
                    fit.write_toml(PLUGIN / "parameter_sets" / f"{name}.toml", name, pot)


if __name__ == "__main__":
    main()
