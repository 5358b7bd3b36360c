"""Calibrate the laws and the shell constants to the atomistic reference's own potentials, in one command.

    python -m contactlaws_reference.calibrate            # fit the committed data, print the tables
    python -m contactlaws_reference.calibrate --write    # ... and write parameter_sets/
    python -m contactlaws_reference.calibrate --rescan --write   # remake the LAMMPS data first (extra [md], ~3 min)
    python -m contactlaws_reference.calibrate --potential KC-REBO   # one reference potential only

Two reference potentials (:data:`REFERENCES`): LJ inside AIREBO (the paper's REBO+LJ, walls at AIREBO's bond
0.1397 nm) and KC between REBO walls (walls at REBO's own bond, 0.14203 nm, measured by relaxing a flat sheet:
built at 0.1397 nm the REBO walls are prestrained and the gap opens by 0.006 nm). Per potential, data in
``data/``: a rigid flat-bilayer scan over a full registry cell (12 x 8 points, g_n 0.28-1.2 nm;
:func:`cntatomistic.scans.flat_scan`) and rigid coaxial tubes of :data:`CALIBRATION_TUBES`; and the shell
constants of graphene measured with AIREBO and with REBO, each at its own lattice
(:func:`cntatomistic.materials.shell_constants`). Fits: the multi-shell law
(:func:`contactlaws_multishell.calibrate.fit_multishell`: registry average by Eq. (e:psi1) over
:attr:`Reference.psi1_range`, every shell's coefficient by Eq. (e:psi2) over :attr:`Reference.corrugation_range`;
for LJ inside AIREBO 0.29-0.38 nm, where the corrugation is well above the noise of AIREBO's plain 3 sigma cutoff,
about 1e-5 nN/nm) with one shell (the paper's law ``mgs2024``: its set is the same fit) and with
:attr:`Reference.shells` shells; then, on curved bilayers, the shells' amplitudes scaled per shell to match the
rigid LAMMPS tubes (:func:`tube_factors`, set ``<potential>-K<shells>T``), and with the corrugation's curvature
factor ``1 - b / Rbar^2`` fitted too (:func:`curvature_fit`, set ``<potential>-K<shells>C``, the one recommended).
"""
from __future__ import annotations

import argparse
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from contactlaws import archive

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"
SETS = HERE / "parameter_sets"
SHELL_CONSTANTS = DATA / "shell_constants.json"
#: the bond lengths [nm] at which each intralayer potential's flat sheet has its energy minimum (measured:
#: quadratic fit of the energy per atom of a periodic sheet over 0.1390-0.1430 nm)
BOND_LENGTH = {"airebo": 0.1397, "rebo": 0.14203}


@dataclass(frozen=True)
class Reference:
    """An atomistic reference potential and how the laws are fitted to it."""

    potential: str                           #: name of the recommendation, e.g. "LJ-AIREBO"
    lammps: str                              #: interlayer potential of the LAMMPS scans (cntatomistic)
    intralayer: str                          #: potential within the walls ("airebo", "rebo")
    shells: int                              #: shells of the multi-shell fit
    corrugation_range: tuple[float, float]   #: normal gaps [nm] of the shells' fit
    psi1_range: tuple[float, float]          #: normal gaps [nm] of Eq. (e:psi1)'s fit
    decay_law: str                           #: per-shell normal dependence (fit_multishell)
    label: str                               #: in words
    per_shell_curvature: bool = False        #: the C set: one curvature per shell (shell_curvature_fit)

    @property
    def a_cc(self) -> float:
        """The walls' and scans' C-C bond length [nm]: the intralayer potential's own."""
        return BOND_LENGTH[self.intralayer]

    @property
    def scan(self) -> Path:
        return DATA / f"flat_{self.potential}.nc"

    @property
    def rigid_tubes(self) -> Path:
        return DATA / f"rigid_tubes_{self.potential}.json"


#: LJ inside AIREBO: above 0.38 nm the first shell's coefficient (4e-5 nN/nm at 0.40 nm) is within a few times the
#: cutoff noise and steepens; the tubes' gaps lie at 0.33-0.36 nm.
LJ_AIREBO = Reference("LJ-AIREBO", "LJ-AIREBO", "airebo", 3, (0.29, 0.38), (0.29, 1.0), "exponential",
                      "LJ inside AIREBO")
#: KC between REBO walls: KC's second shell changes sign at 0.345 nm, amid the tubes' gaps, so it takes two
#: exponentials ("auto"); five shells follow the corrugation to 0.3 % of its largest value over 0.30-0.40 nm.
#: Eq. (e:psi1)'s 10-4 form does not follow KC's registry average over a wide range: fitted over 0.29-1.0 nm its
#: minimum sits at 0.3422 nm, the scan's at 0.3475 nm, and every relaxed gap comes out 0.005 nm too small; over
#: the tubes' gaps, 0.33-0.38 nm, its minimum is at 0.3472 nm (curvature 10 % above the scan's)
KC_REBO = Reference("KC-REBO", "KC", "rebo", 5, (0.29, 0.45), (0.33, 0.38), "auto", "KC between REBO walls", True)
REFERENCES = {r.potential: r for r in (LJ_AIREBO, KC_REBO)}
# the LJ-inside-AIREBO names of earlier versions
SCAN, RIGID_TUBES, SHELLS = LJ_AIREBO.scan, LJ_AIREBO.rigid_tubes, LJ_AIREBO.shells
CORRUGATION_RANGE, PSI1_RANGE = LJ_AIREBO.corrugation_range, LJ_AIREBO.psi1_range
#: curved bilayers of the tube correction: rigid ideal coaxial tubes, periodic, about 10 nm, 9 points over a force
#: period; zigzag pairs feel the shells along the armchair direction (1, 3), armchair pairs shell 2. None of them
#: is a pair of the validation suite (benchmarks/bench_validation.py)
CALIBRATION_TUBES = [((12, 0), (21, 0)), ((20, 0), (29, 0)), ((30, 0), (39, 0)),
                     ((7, 7), (12, 12)), ((12, 12), (17, 17)), ((18, 18), (23, 23))]


def rescan(refs: tuple[Reference, ...] = tuple(REFERENCES.values())) -> None:
    """Remake the LAMMPS data of ``data/``: each reference's flat scan and rigid tubes, and the shell constants."""
    import math

    from cntatomistic.materials import shell_constants
    from cntatomistic.scans import flat_scan

    for ref in refs:
        a = ref.a_cc
        g_a = np.arange(12) * (3 * a / 12)
        g_z = np.arange(8) * (math.sqrt(3) * a / 8)
        g_n = np.round(np.concatenate([np.arange(0.28, 0.6001, 0.01), np.arange(0.64, 1.2001, 0.04)]), 4)
        ds = flat_scan(ref.lammps, g_n=g_n, g_a=g_a, g_z=g_z, a_cc=a)
        ds.attrs["purpose"] = (f"calibration to {ref.label}: full registry cell 12 x 8, g_n 0.28-1.2 nm, "
                               f"a_cc {a} nm")
        archive.write(ds, ref.scan)
        _write_text(ref.rigid_tubes, json.dumps(rigid_tube_scans(ref), indent=1) + "\n")
    out = {}
    for intra in ("airebo", "rebo"):
        c = shell_constants(intra, a_cc=BOND_LENGTH[intra])
        out[intra] = {"values": c.material_set(), "a_cc_nm": BOND_LENGTH[intra], "E_2d_N_per_m": c.E_2d, "nu": c.nu,
                      "membrane_rms_N_per_m": c.membrane_rms, "bending_rms_N_per_m": c.bending_rms,
                      "hoop_prestrain": c.hoop_prestrain, "tubes": c.tubes, "notes": c.notes}
    _write_text(SHELL_CONSTANTS, json.dumps(out, indent=1) + "\n")


def rigid_tube_scans(ref: Reference = LJ_AIREBO) -> list[dict]:
    """LAMMPS pull-out force [nN] of the rigid :data:`CALIBRATION_TUBES` with the reference's potential, walls at
    its bond length."""
    from contactlaws.nanotube import TubePair
    from cntatomistic.tubes import rigid_tube_scan

    out = []
    for inner, outer in CALIBRATION_TUBES:
        T = TubePair.from_indices(inner, outer, ref.a_cc).axial_period
        cells = max(1, round(10.0 / T))
        u = np.linspace(0.0, T / 2.0, 9)
        ds = rigid_tube_scan(inner=inner, outer=outer, cells=cells, potential=ref.lammps, steps=u, a_cc=ref.a_cc)
        out.append({"inner": list(inner), "outer": list(outer), "cells": cells, "length_nm": cells * T,
                    "a_cc_nm": ref.a_cc, "u_nm": u.tolist(), "pullout_force_nN": ds.pullout_force.values.tolist(),
                    "atoms": int(ds.attrs["atoms"])})
    return out


def _write_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def fits(ref: Reference = LJ_AIREBO):
    """The one-shell and the :attr:`Reference.shells`-shell fits of the reference's committed scan."""
    from contactlaws_multishell.calibrate import fit_multishell

    ds = archive.read(ref.scan)
    one = fit_multishell(ds, 1, gn_range=ref.corrugation_range, psi1_range=ref.psi1_range, source=str(ref.scan),
                         a_cc=ref.a_cc)
    many = fit_multishell(ds, ref.shells, gn_range=ref.corrugation_range, psi1_range=ref.psi1_range,
                          source=str(ref.scan), a_cc=ref.a_cc, decay_law=ref.decay_law)
    return [one, many]


def shell_curves(parameters: dict, inner, outer, length: float, u: np.ndarray) -> np.ndarray:
    """The rigid closed-form pull-out force [nN] of each shell alone ((shells, len(u))), chirality radii: the
    columns of the linear tube correction (the force is linear in every shell's amplitude)."""
    import contactlaws
    from contactlaws.analytical import closed_form
    from contactlaws.nanotube import TubePair
    from contactlaws.rigid import RigidTubes

    pair = TubePair.from_indices(inner, outer, parameters["a_cc"])
    cols = []
    for k in range(len(parameters["shells"])):
        p = {**parameters, "shells": [{**sh, "amplitude": sh["amplitude"] if j == k else 0.0,
                                       "amplitude2": sh.get("amplitude2", 0.0) if j == k else 0.0}
                                      for j, sh in enumerate(parameters["shells"])]}
        law = contactlaws.get_law("multishell", p, variants=("curvature",), below_limit="ignore")
        model = RigidTubes(pair, law, length, "outer", r_inner=pair.inner.radius, r_outer=pair.outer.radius)
        cols.append(closed_form(model, u, 0.0)["pullout_force"])
    return np.array(cols)


def tube_columns(fit, ref: Reference = LJ_AIREBO) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """Per rigid tube pair of :attr:`Reference.rigid_tubes`: the flat fit's per-shell rigid forces [nN]
    (:func:`shell_curves`), the LAMMPS force [nN] and the pair's mean radius [nm]."""
    from contactlaws.nanotube import TubePair

    params = fit.parameters.model_dump()
    out = []
    for rec in json.loads(ref.rigid_tubes.read_text()):
        u = np.asarray(rec["u_nm"])
        pair = TubePair.from_indices(rec["inner"], rec["outer"], params["a_cc"])
        cols = shell_curves(params, rec["inner"], rec["outer"], rec["length_nm"], u)
        out.append((cols, np.asarray(rec["pullout_force_nN"]), 0.5 * (pair.inner.radius + pair.outer.radius)))
    return out


def tube_factors(fit, corrugation_curvature: float = 0.0,
                 columns: list[tuple[np.ndarray, np.ndarray, float]] | None = None,
                 ref: Reference = LJ_AIREBO) -> tuple[np.ndarray, float]:
    """Per-shell factors on the flat fit's amplitudes that make the rigid closed form match the rigid LAMMPS
    tubes of the reference (:attr:`Reference.rigid_tubes`; linear least squares, each pair weighted by its amplitude so that the
    armchair pairs count as much as the zigzag ones); a shell that makes under 1 % of every pair's force keeps 1.
    Returns the factors and the largest relative amplitude error over the pairs after the correction. With
    ``corrugation_curvature`` ``b`` [nm^2] the columns carry the law's curvature factor ``1 - b / Rbar^2`` of each
    pair (exact for rigid tubes: the force is all corrugation). ``columns``: :func:`tube_columns` of ``fit``, if
    made already."""
    blocks = [((1.0 - corrugation_curvature / r_bar**2) * cols, y)
              for cols, y, r_bar in (columns if columns is not None else tube_columns(fit, ref))]
    A = np.concatenate([cols.T / np.ptp(y) for cols, y in blocks])
    b = np.concatenate([y / np.ptp(y) for _, y in blocks])
    # a shell is fitted where it makes at least 1 % of some pair's force (shell 3, the second harmonic along the
    # zigzag axis, makes 0.05 %: its factor would be noise)
    felt = np.array([max(np.ptp(cols[k]) / np.ptp(y) for cols, y in blocks) >= 0.01 for k in range(A.shape[1])])
    f = np.ones(A.shape[1])
    f[felt] = np.linalg.lstsq(A[:, felt], b, rcond=None)[0]
    worst = max(abs(np.ptp(f @ cols) / np.ptp(y) - 1.0) for cols, y in blocks)
    return f, float(worst)


def curvature_fit(fit, columns: list[tuple[np.ndarray, np.ndarray, float]] | None = None,
                  ref: Reference = LJ_AIREBO) -> tuple[float, np.ndarray, float]:
    """The corrugation curvature ``b`` [nm^2] (and the shell factors at it) that makes the rigid tubes' largest
    amplitude error smallest (bounded 1-D search over 0-0.05 nm^2), and that error."""
    from scipy.optimize import minimize_scalar

    if columns is None:                          # the closed forms once; each trial b only rescales them
        columns = tube_columns(fit, ref)
    res = minimize_scalar(lambda b: tube_factors(fit, b, columns)[1], bounds=(0.0, 0.05), method="bounded",
                          options={"xatol": 1e-5})
    factors, worst = tube_factors(fit, float(res.x), columns)
    return float(res.x), factors, worst


def shell_curvature_fit(fit, columns: list[tuple[np.ndarray, np.ndarray, float]] | None = None,
                        ref: Reference = LJ_AIREBO) -> tuple[np.ndarray, np.ndarray, float]:
    """One curvature ``b_k`` [nm^2] and one factor ``f_k`` per shell, fitted to the rigid tubes' amplitudes
    (max - min; the rigid force is ``sum_k f_k (1 - b_k / Rbar^2) F_k(u)``). Only a shell that makes most of some
    pair's force is fitted (the pairs of each kind then fix its ``f`` and ``b``); the others keep ``f = 1``,
    ``b = 0``. Amplitudes, not curves: KC's rigid armchair forces carry a second harmonic in ``u`` of a third of
    the fundamental that no shell of the law makes, and a curve fit would trade amplitude for shape. Returns
    ``b``, ``f`` and the largest relative amplitude error over the pairs."""
    from scipy.optimize import least_squares

    blocks = [(cols, y, r_bar) for cols, y, r_bar in (columns if columns is not None else tube_columns(fit, ref))]
    K = blocks[0][0].shape[0]
    dominant = sorted({int(np.argmax([np.ptp(c[k]) for k in range(K)])) for c, _, _ in blocks})

    def shells(x):
        f, b = np.ones(K), np.zeros(K)
        f[dominant], b[dominant] = x[:len(dominant)], x[len(dominant):]
        return f, b

    def residual(x):
        f, b = shells(x)
        return np.array([np.ptp((f * (1.0 - b / r_bar**2)) @ c) / np.ptp(y) - 1.0 for c, y, r_bar in blocks])
    x = least_squares(residual, np.r_[np.ones(len(dominant)), np.zeros(len(dominant))], method="lm").x
    f, b = shells(x)
    return b, f, float(np.abs(residual(x)).max())


def corrected(fit, factors: np.ndarray, corrugation_curvature: float | np.ndarray = 0.0):
    """The multi-shell parameters of ``fit`` with every shell's amplitudes multiplied by its tube factor (and the
    corrugation curvature ``b`` [nm^2])."""
    p = fit.parameters.model_dump()
    p["corrugation_curvature"] = (float(corrugation_curvature) if np.ndim(corrugation_curvature) == 0
                                  else [float(v) for v in corrugation_curvature])
    p["shells"] = [{**sh, "amplitude": sh["amplitude"] * fk, "amplitude2": sh.get("amplitude2", 0.0) * fk}
                   for sh, fk in zip(p["shells"], factors)]
    return p


def mgs2024_values(fit) -> dict[str, float]:
    """The paper's law's parameters from a one-shell fit (the same function: Psi_2 = p02 g02 exp(-g_n/g02))."""
    if fit.shells != 1:
        raise ValueError(f"the paper's law has one shell; this fit has {fit.shells}")
    p = fit.parameters
    return {"p01": p.p01, "g01": p.g01, "p02": p.shells[0].amplitude, "g02": p.shells[0].decay, "a_cc": p.a_cc}


def _mgs2024_toml(fit, ref: Reference = LJ_AIREBO) -> str:
    v = mgs2024_values(fit)
    lines = ['law = "mgs2024"', f'name = "{ref.potential}"',
             f'source = "one-shell fit to the rigid flat-bilayer LAMMPS scan {ref.scan.name} ({ref.label}'
             + (', 3 sigma' if ref is LJ_AIREBO else f', a_cc {ref.a_cc} nm') + f'; '
             f'sha256 {fit.sha256[:16]}): Psi_1 over g_n {ref.psi1_range[0]}-{ref.psi1_range[1]} nm, Psi_2 over '
             f'{ref.corrugation_range[0]}-{ref.corrugation_range[1]} nm"',
             f'description = "the paper\'s law for the flexible statics\' potential; corrugation RMS error '
             f'{fit.corrugation_rms:.3e} nN/nm"', "", "[values]"]
    lines += [f"{k} = {val!r}" for k, val in v.items()]
    return "\n".join(lines) + "\n"


def _multishell_toml(name: str, params: dict, source: str, description: str) -> str:
    shells = ", ".join("{ " + ", ".join(f"{k} = {float(v)!r}" for k, v in sh.items()) + " }" for sh in params["shells"])
    return (f'law = "multishell"\nname = "{name}"\nsource = "{source}"\ndescription = "{description}"\n\n[values]\n'
            f'p01 = {float(params["p01"])!r}\ng01 = {float(params["g01"])!r}\na_cc = {float(params["a_cc"])!r}\n'
            + (f'corrugation_curvature = {_toml_number(params["corrugation_curvature"])}\n'
               if np.any(params.get("corrugation_curvature", 0.0)) else "")
            + f'shells = [{shells}]\n')


def _toml_number(v) -> str:
    return repr(float(v)) if np.ndim(v) == 0 else "[" + ", ".join(repr(float(x)) for x in v) + "]"


def _tubes_source(ref: Reference) -> str:
    return (f"{ref.rigid_tubes.name}: {len(CALIBRATION_TUBES)} zigzag and armchair pairs, none of the validation "
            "suite")


def tube_corrected_toml(fit, factors: np.ndarray, worst: float, ref: Reference = LJ_AIREBO) -> str:
    """The parameter file of the tube-corrected multi-shell set (``<potential>-K<shells>T``)."""
    return _multishell_toml(
        f"{ref.potential}-K{fit.shells}T", corrected(fit, factors),
        f"{ref.potential}-K{fit.shells} (flat scan {ref.scan.name}, sha256 {fit.sha256[:16]}) with the shell amplitudes "
        f"scaled by {', '.join(f'{x:.4f}' for x in factors)} to match rigid LAMMPS tubes with {ref.label} "
        f"({_tubes_source(ref)})",
        f"{ref.label}, {fit.shells} shells, corrected on curved bilayers; rigid tube amplitudes within {worst:.1%}")


def curvature_corrected_toml(fit, b: float | np.ndarray, factors: np.ndarray, worst: float,
                             ref: Reference = LJ_AIREBO) -> str:
    """The parameter file of the curvature-corrected multi-shell set (``<potential>-K<shells>C``); ``b`` [nm^2] one
    for all shells or one per shell."""
    b_text = (f"1 - b/Rbar^2, b = {float(b):.5f} nm^2" if np.ndim(b) == 0 else
              f"1 - b_k/Rbar^2 per shell, b_k = {', '.join(f'{x:.5f}' for x in b)} nm^2 (amplitude fit)")
    return _multishell_toml(
        f"{ref.potential}-K{fit.shells}C", corrected(fit, factors, b),
        f"{ref.potential}-K{fit.shells} (flat scan {ref.scan.name}, sha256 {fit.sha256[:16]}) with the corrugation "
        f"scaled by {b_text}, and the shell amplitudes by "
        f"{', '.join(f'{x:.4f}' for x in factors)}, to match rigid LAMMPS tubes with {ref.label} ({_tubes_source(ref)})",
        f"{ref.label}, {fit.shells} shells, curvature-corrected on curved bilayers; rigid tube amplitudes within "
        f"{worst:.1%}")


def report(ref: Reference, write: bool = False) -> None:
    """Fit one reference's committed data, print the table, and write its parameter sets if ``write``."""
    one, many = fits(ref)
    print(f"{ref.potential} ({ref.label}, a_cc {ref.a_cc} nm): scan {ref.scan.name}, corrugation fit g_n "
          f"{ref.corrugation_range} nm, Psi_1 fit g_n {ref.psi1_range} nm")
    print(f"{'law':<12} {'set':<16} {'shells':>6} {'corrugation RMS [nN/nm]':>24} {'max rel 0.30-0.40':>18}")
    for fit, law, name in ((one, "mgs2024", ref.potential), (one, "multishell", f"{ref.potential}-K1"),
                           (many, "multishell", f"{ref.potential}-K{ref.shells}")):
        print(f"{law:<12} {name:<16} {fit.shells:>6} {fit.corrugation_rms:24.3e} {fit.corrugation_max_rel:18.3e}")
    print(f"mgs2024 {ref.potential}:", {k: float(f"{v:.6g}") for k, v in mgs2024_values(one).items()})
    columns = tube_columns(many, ref)
    factors, worst = tube_factors(many, columns=columns, ref=ref)
    print(f"tube correction of {ref.potential}-K{ref.shells} on {len(CALIBRATION_TUBES)} rigid LAMMPS tube pairs: "
          f"shell factors {', '.join(f'{x:.4f}' for x in factors)}; largest amplitude error after it {worst:.2%}")
    b, c_factors, c_worst = curvature_fit(many, columns, ref)
    print(f"with the corrugation's curvature factor 1 - b/Rbar^2: b = {b:.5f} nm^2, shell factors "
          f"{', '.join(f'{x:.4f}' for x in c_factors)}; largest amplitude error {c_worst:.2%}")
    s_b, s_factors, s_worst = shell_curvature_fit(many, columns, ref)
    print(f"with one curvature per shell, 1 - b_k/Rbar^2 (amplitude fit): b_k = {', '.join(f'{x:.5f}' for x in s_b)} "
          f"nm^2, shell factors {', '.join(f'{x:.4f}' for x in s_factors)}; largest amplitude error {s_worst:.2%}"
          + (" (the C set)" if ref.per_shell_curvature else ""))
    if ref.per_shell_curvature:
        b, c_factors, c_worst = s_b, s_factors, s_worst
    if write:
        _write_text(SETS / f"mgs2024-{ref.potential}.toml", _mgs2024_toml(one, ref))
        for fit in (one, many):
            name = f"{ref.potential}-K{fit.shells}"
            fit.write_toml(SETS / f"multishell-{name}.toml", name, ref.label)
        _write_text(SETS / f"multishell-{ref.potential}-K{ref.shells}T.toml",
                    tube_corrected_toml(many, factors, worst, ref))
        _write_text(SETS / f"multishell-{ref.potential}-K{ref.shells}C.toml",
                    curvature_corrected_toml(many, b, c_factors, c_worst, ref))
        print(f"wrote {ref.potential}'s sets to {SETS}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rescan", action="store_true", help="remake the LAMMPS data first (extra [md])")
    ap.add_argument("--write", action="store_true", help="write the parameter sets")
    ap.add_argument("--potential", choices=sorted(REFERENCES) + ["all"], default="all",
                    help="the reference potential to calibrate to (default all)")
    args = ap.parse_args(argv)
    refs = tuple(REFERENCES.values()) if args.potential == "all" else (REFERENCES[args.potential],)
    if args.rescan:
        rescan(refs)
    for ref in refs:
        report(ref, args.write)
        print()
    consts = json.loads(SHELL_CONSTANTS.read_text())
    for intra, c in consts.items():
        print(f"graphene {intra.upper()} (a_cc {c.get('a_cc_nm', 0.1397)} nm): {c['values']} "
              f"(E_2d {c['E_2d_N_per_m']:.1f} N/m, nu {c['nu']:.3f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
