"""Compare the continuum law mgs2024 with the numbers printed in the paper.

    python scripts/paper_numbers.py [--out docs/paper-numbers.md] [--check]

Writes a markdown report: which Sec. 4.3 / App. D.1 / Table pot_comp numbers
the law reproduces (they are properties of the fitted law) and which are MD
values that it only approximates, and by how much. Everything is computed
from the registered law; the paper values are transcribed below with their
source.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

import contactlaws

ROOT = Path(__file__).resolve().parents[1]
ACC = 0.1397                                   # nm
LA, LZ = 3 * ACC, math.sqrt(3) * ACC
AREA_PER_ATOM = 3 * math.sqrt(3) / 4 * ACC**2  # nm^2, one sheet
EV_PER_NM2 = 6.2415                            # 1 J/m^2 = 1 nN/nm = 6.2415 eV/nm^2
MEV_PER_ATOM = EV_PER_NM2 * AREA_PER_ATOM * 1e3  # (nN/nm) -> meV/atom
STACK = {"AA": (0.0, 0.0), "AB": (ACC, 0.0), "SP": (1.5 * ACC, 0.0)}

# Table pot_comp: Psi_AB, dPsi_AA, dPsi_SP [meV/atom], d0 AA, AB, SP [nm] (MD; DFT row not a law)
POT_COMP = {
    "LJ": (-45.60, 1.00, 0.095, 0.3394, 0.3366, 0.3370),
    "KC": (-48.90, 15.40, 1.600, 0.3580, 0.3307, 0.3343),
    "Lebedeva": (-47.20, 19.90, 2.100, 0.3667, 0.3326, 0.3373),
}


def energy(law, gn, ga, gz):
    return float(law.energy([gn, ga, gz]))


def traction(law, gn, ga, gz):
    return law.evaluate([gn, ga, gz], 1).traction


def d0(law, stack):
    ga, gz = STACK[stack]
    return brentq(lambda g: traction(law, g, ga, gz)[0], 0.3, 0.45, xtol=1e-14)


def amplitude(law, gn, path):
    """t_s^max - t_s^min along a straight sliding path (s = sliding direction), nN/nm^2."""
    s = np.linspace(0, 1, 20001)
    if path == "armchair":
        g = np.column_stack([np.full_like(s, gn), s * LA, 0 * s])
        t = law.evaluate(g, 1).traction[:, 1]
    else:
        ga = 0.0 if path == "zigzag 1" else ACC
        g = np.column_stack([np.full_like(s, gn), np.full_like(s, ga), s * LZ])
        t = law.evaluate(g, 1).traction[:, 2]
    return float(t.max() - t.min())


def pct(a, b):
    return 100.0 * (a - b) / b


def sec43_rows(lj):
    rows = []
    dd = {k: d0(lj, k) for k in STACK}
    for k, paper in zip(STACK, (0.3394, 0.3366, 0.3370)):
        rows.append((f"equilibrium separation d0 {k} [nm]", f"{paper:.4f}", f"{dd[k]:.5f}",
                     f"{(dd[k] - paper) * 1e4:+.1f}e-4 nm", "reproduced (within 1e-4 nm)"))
    from contactlaws_paper.law import registry_potential

    for k, v, paper in (("AA", STACK["AA"], 3), ("AB", STACK["AB"], -1.5), ("SP", STACK["SP"], -1),
                        ("(3a_cc/8, sqrt3 a_cc/4)", (3 * ACC / 8, math.sqrt(3) * ACC / 4), 0)):
        val = float(registry_potential(np.array(v[0]), np.array(v[1]), LA, LZ, 0)[0])
        rows.append((f"PsiT {k}", f"{paper:g}", f"{val:.12g}", f"{val - paper:+.1e}", "exact"))
    p = {k: traction(lj, 0.3, *v)[0] for k, v in STACK.items()}
    rows.append(("p(g_n = 0.3 nm) AA [nN/nm^2]", "~11.8 (MD)", f"{p['AA']:.3f}", f"{pct(p['AA'], 11.8):+.1f} %",
                 "MD value, approximated"))
    for k, paper in (("AB", 15.8), ("SP", 10.9)):
        implied = 11.8 * (1 - paper / 100)
        rows.append((f"p(g_n = 0.3 nm) {k} [nN/nm^2]", f"~{implied:.2f} (MD, 11.8 x (1 - {paper} %))",
                     f"{p[k]:.3f}", f"{pct(p[k], implied):+.1f} %", "MD value, approximated"))
    for k, paper in (("AB", 15.8), ("SP", 10.9)):
        less = 100 * (p["AA"] - p[k]) / p["AA"]
        rows.append((f"p {k} below p AA at 0.3 nm [%]", f"{paper} (MD)", f"{less:.1f}",
                     f"{less - paper:+.1f} points", "MD value, approximated"))
    gab = 0.3366
    amp = {path: amplitude(lj, gab, path) for path in ("armchair", "zigzag 1", "zigzag 2")}
    rows.append(("tangential traction amplitude, armchair, g_n = 0.3366 nm [nN/nm^2]", "0.1460 (MD; printed 'N/m')",
                 f"{amp['armchair']:.4f}", f"{pct(amp['armchair'], 0.1460):+.1f} %", "MD value, approximated"))
    for path, paper in (("zigzag 1", -1.2), ("zigzag 2", -55)):
        red = pct(amp[path], amp["armchair"])
        rows.append((f"amplitude {path} (g_a = {'0' if path == 'zigzag 1' else 'a_cc'}) vs armchair [%]",
                     f"{paper:+g} (MD)", f"{red:+.1f}", f"{red - paper:+.1f} points", "MD value, approximated"))
    e = {k: energy(lj, gab, *v) for k, v in STACK.items()}
    for k, paper in (("AA", 6.129e-3), ("SP", 6.770e-4)):
        dv = e[k] - e["AB"]
        rows.append((f"Delta Psi {k}-AB at 0.3366 nm [N/m]", f"{paper:.4g} (MD)", f"{dv:.4g}",
                     f"{pct(dv, paper):+.1f} %", "MD value, approximated"))
    ab = energy(lj, dd["AB"], *STACK["AB"]) * MEV_PER_ATOM
    rows.append(("binding energy AB at d0 AB [meV/atom]", "-46.9 (text), -45.60 (Table pot_comp)", f"{ab:.2f}",
                 f"{pct(ab, -46.9):+.1f} % / {pct(ab, -45.60):+.1f} %", "MD value, approximated"))
    Gn = 9 * LZ / (2 * math.pi)
    psi2 = float(lj.psi2(np.array(Gn))[0])
    rows.append(("App. D.1: Psi_2(G_n = 9 l_z/2pi = 0.34659 nm) [nN/nm]", "7.7435e-4", f"{psi2:.5e}",
                 f"{pct(psi2, 7.7435e-4):+.3f} %", "reproduced"))
    rows.append(("App. D.1: P_max = 2928 sqrt3 pi Psi_2 a_cc [nN]", "1.7235",
                 f"{2928 * math.sqrt(3) * math.pi * psi2 * ACC:.4f}", "", "reproduced"))
    psi2r = float(lj.psi2(np.array(0.3466))[0])
    rows.append(("Psi_2 at the rounded 0.3466 nm [nN/nm]", "(7.7435e-4)", f"{psi2r:.5e}",
                 f"{pct(psi2r, 7.7435e-4):+.3f} %", "rounding of G_n, not a law error"))
    return rows


def pot_comp_rows():
    rows = []
    for name, paper in POT_COMP.items():
        law = contactlaws.get_law("mgs2024", name)
        dd = [d0(law, k) for k in STACK]
        gab = dd[1]
        e = {k: energy(law, gab, *v) * MEV_PER_ATOM for k, v in STACK.items()}
        vals = (e["AB"], e["AA"] - e["AB"], e["SP"] - e["AB"], *dd)
        rows.append((name, paper, vals))
    return rows


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def render() -> str:
    lj = contactlaws.get_law("mgs2024", "LJ")
    parts = [
        "# Paper numbers: what the continuum law reproduces",
        "",
        "Generated by `python scripts/paper_numbers.py` from the registered law `mgs2024` "
        "(do not edit by hand). Paper: Mokhalingam, Gupta & Sauer, PRB 109, 035435 (2024).",
        "",
        "Two kinds of numbers appear in Sec. 4.3 and Table pot_comp: properties of the *fitted "
        "continuum law* (it must reproduce them; the tests assert them) and *MD results* that the "
        "law, fitted to MD, only approximates (compared here, never asserted as law values).",
        "",
        "Conventions: energies per atom of **one** sheet, area per atom 3 sqrt(3)/4 a_cc^2 = "
        f"{AREA_PER_ATOM:.6f} nm^2, 1 J/m^2 = 6.2415 eV/nm^2, so 1 N/m = {MEV_PER_ATOM / 1e3:.5f} eV/atom. "
        "(The paper's footnote states 1 J/m^2 = 0.15758 eV, 0.4 % less; it corresponds to a_cc = 0.1394 nm.) "
        "Differences are law minus paper. Tangential tractions in nN/nm^2 (the paper prints 0.1460 "
        "with unit N/m; a traction is a force per area, so we read it as nN/nm^2).",
        "",
        "## Sec. 4.3 and App. D.1 (parameter set LJ)",
        "",
        table(["quantity", "paper", "law", "difference", "status"], sec43_rows(lj)),
        "",
        "## Table pot_comp (all three parameter sets, energies at the law's own d0 AB)",
        "",
    ]
    rows = []
    labels = ["Psi AB [meV/atom]", "dPsi AA [meV/atom]", "dPsi SP [meV/atom]", "d0 AA [nm]", "d0 AB [nm]",
              "d0 SP [nm]"]
    for name, paper, vals in pot_comp_rows():
        for lab, p, v in zip(labels, paper, vals):
            if "nm]" in lab and "meV" not in lab:
                rows.append((name, lab, f"{p:.4f}", f"{v:.4f}", f"{(v - p) * 1e4:+.1f}e-4 nm"))
            else:
                rows.append((name, lab, f"{p:g}", f"{v:.3f}", f"{pct(v, p):+.1f} %"))
    parts += [table(["set", "quantity", "Table pot_comp (MD)", "law", "difference"], rows), ""]
    d0_dev = max(abs(v - p) for _, paper, vals in pot_comp_rows() for p, v in zip(paper[3:], vals[3:]))
    lines = []
    for name, paper, vals in pot_comp_rows():
        lines.append(f"{name}: binding {pct(vals[0], paper[0]):+.1f} %, dPsi AA {pct(vals[1], paper[1]):+.1f} %, "
                     f"dPsi SP {pct(vals[2], paper[2]):+.1f} %")
    parts += [
        f"Reading: the equilibrium separations of all three sets are within {d0_dev * 1e4:.1f}e-4 nm of "
        "Table pot_comp (within 0.5e-4 nm for LJ, whose values Sec. 4.3 quotes as captured by the law). "
        "The energies are MD values the fitted ansatz approximates (" + "; ".join(lines) + "). "
        "Psi_2 is fitted to an average over stackings (Sec. 4.2), so the corrugation of the law "
        "differs most; these are errors of the ansatz and fit, not of the code.",
        "",
        "Relative differences are law/paper - 1 (for negative binding energies, + means deeper).",
        "",
    ]
    return "\n".join(parts)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "paper-numbers.md"))
    ap.add_argument("--check", action="store_true", help="exit 1 if the file is not up to date")
    args = ap.parse_args(argv)
    text = render()
    if args.check:
        same = Path(args.out).is_file() and Path(args.out).read_text() == text
        print(f"{args.out}: {'up to date' if same else 'OUT OF DATE, rerun scripts/paper_numbers.py'}")
        return 0 if same else 1
    Path(args.out).write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
