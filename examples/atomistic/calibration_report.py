"""Fit the committed rigid scans (Sec. 4.2) and compare with Table fitting_param / pot_comp.

Run:  python examples/atomistic/calibration_report.py   (no LAMMPS needed; prints markdown tables)
"""
from pathlib import Path

import numpy as np

import contactlaws
from contactlaws.calibration import calibrate_mgs2024, fit_range_sensitivity, stacking_summary

DATA = Path(__file__).resolve().parents[2] / "tests" / "atomistic" / "data"
SETS = [("LJ", "flat_LJ.nc", "LJ"), ("LJ (3 sigma, shifted)", "flat_LJ_cut3sigma_shift.nc", "LJ"),
        ("LJ (AIREBO, 3 sigma)", "flat_LJ_airebo.nc", "LJ"), ("KC", "flat_KC.nc", "KC"),
        ("Lebedeva", "flat_Lebedeva.nc", "Lebedeva")]
PAPER_POT_COMP = {"LJ": (-45.60, 1.00, 0.095, 0.3394, 0.3366, 0.3370), "KC": (-48.90, 15.40, 1.600, 0.3580, 0.3307, 0.3343),
                  "Lebedeva": (-47.20, 19.90, 2.100, 0.3667, 0.3326, 0.3373)}


def main() -> None:
    print("| data | p01 [nN/nm^2] | g01 [nm] | p02 [nN/nm^2] | g02 [nm] | max e_abs Psi_1 [N/m] | max e_abs Psi_2 [N/m] |")
    print("|---|---|---|---|---|---|---|")
    for label, fname, paper in SETS:
        r = calibrate_mgs2024(DATA / fname, base=paper)
        v = r.values
        e1, e2 = (s.summary()["max_abs_error"] for s in r.stages)
        print(f"| {label} (this fit) | {v['p01']:.4f} | {v['g01']:.4f} | {v['p02']:.4g} | {v['g02']:.4g} | {e1:.2g} | {e2:.2g} |")
        if label == paper:
            P = contactlaws.get_law("mgs2024", paper).parameters
            print(f"| {paper} (paper) | {P.p01} | {P.g01} | {P.p02:.4g} | {P.g02:.4g} | < 3e-2 | |")
    print()
    print("| source | Psi_AB [meV/atom] | dPsi_AA | dPsi_SP | d0_AA [nm] | d0_AB | d0_SP |")
    print("|---|---|---|---|---|---|---|")
    for label, fname, paper in SETS:
        s = stacking_summary(DATA / fname)
        print(f"| {label} rigid scan | {s['Psi_AB']:.2f} | {s['dPsi_AA']:.2f} | {s['dPsi_SP']:.3f} | {s['d0_AA']:.4f} | "
              f"{s['d0_AB']:.4f} | {s['d0_SP']:.4f} |")
        r = calibrate_mgs2024(DATA / fname, base=paper)
        s = stacking_summary(r.law_instance())
        print(f"| {label} law fitted here | {s['Psi_AB']:.2f} | {s['dPsi_AA']:.2f} | {s['dPsi_SP']:.3f} | "
              f"{s['d0_AA']:.4f} | {s['d0_AB']:.4f} | {s['d0_SP']:.4f} |")
        if label == paper:
            s = stacking_summary(contactlaws.get_law("mgs2024", paper))
            print(f"| {paper} law, paper's set | {s['Psi_AB']:.2f} | {s['dPsi_AA']:.2f} | {s['dPsi_SP']:.3f} | "
                  f"{s['d0_AA']:.4f} | {s['d0_AB']:.4f} | {s['d0_SP']:.4f} |")
            t = PAPER_POT_COMP[paper]
            print(f"| {paper} Table pot_comp (MD) | {t[0]} | {t[1]} | {t[2]} | {t[3]} | {t[4]} | {t[5]} |")
    print()
    print("paper-like Psi_1 ranges:")
    for label, fname, paper, rng in [("LJ (AIREBO, 3 sigma)", "flat_LJ_airebo.nc", "LJ", (0.32, 1.0)),
                                     ("Lebedeva", "flat_Lebedeva.nc", "Lebedeva", (0.32, 1.0)),
                                     ("KC", "flat_KC.nc", "KC", (0.28, 1.0))]:
        r = calibrate_mgs2024(DATA / fname, base=paper, psi1_range=rng)
        s = stacking_summary(r.law_instance())
        v = r.values
        print(f"  {label} {rng}: p01 {v['p01']:.4f} g01 {v['g01']:.5f} p02 {v['p02']:.4g} g02 {v['g02']:.5g}; law "
              f"Psi_AB {s['Psi_AB']:.2f} dAA {s['dPsi_AA']:.2f} dSP {s['dPsi_SP']:.3f} d0 {s['d0_AA']:.4f} "
              f"{s['d0_AB']:.4f} {s['d0_SP']:.4f}; max e_abs Psi_1 {r.stages[0].summary()['max_abs_error']:.3g}")
    print()
    for label, fname, paper in SETS[:1] + SETS[3:]:
        ds = fit_range_sensitivity(DATA / fname, base=paper)
        print(f"range sensitivity {label}:")
        for i in range(ds.sizes["psi1_case"]):
            print(f"  Psi_1 range {ds.psi1_range.values[i]}: p01 {float(ds.p01[i]):.4f} g01 {float(ds.g01[i]):.5f}")
        for i in range(ds.sizes["psi2_case"]):
            print(f"  Psi_2 range {ds.psi2_range.values[i]}: p02 {float(ds.p02[i]):.4g} g02 {float(ds.g02[i]):.5f}")
        for res in ("log",):
            r = calibrate_mgs2024(DATA / fname, base=paper, psi2_residual=res)
            print(f"  psi2_residual={res}: p02 {r.values['p02']:.4g} g02 {r.values['g02']:.5f}")
        r = calibrate_mgs2024(DATA / fname, base=paper, psi1_reference="fit")
        print(f"  psi1_reference=fit: p02 {r.values['p02']:.4g} g02 {r.values['g02']:.5f}")


if __name__ == "__main__":
    np.set_printoptions(precision=3)
    main()
