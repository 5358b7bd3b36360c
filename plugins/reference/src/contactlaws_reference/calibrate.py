"""Calibrate the laws and the shell constants to the atomistic reference's own potentials, in one command.

    python -m contactlaws_reference.calibrate            # fit the committed data, print the table
    python -m contactlaws_reference.calibrate --write    # ... and write parameter_sets/ and data/shell_constants.json
    python -m contactlaws_reference.calibrate --rescan --write   # remake the LAMMPS data first (extra [md], ~1 min)

Data (``data/``): rigid coaxial tubes with LJ inside AIREBO (:data:`CALIBRATION_TUBES`), a rigid flat-bilayer scan with LJ inside AIREBO over a full registry cell (12 x 8 points,
g_n 0.28-1.2 nm; :func:`cntatomistic.scans.flat_scan`), and the shell constants of graphene measured with
AIREBO and with REBO (:func:`cntatomistic.materials.shell_constants`). Fits: the multi-shell law
(:func:`contactlaws_multishell.calibrate.fit_multishell`: registry average by Eq. (e:psi1) over g_n
0.29-1.0 nm, every shell's coefficient by Eq. (e:psi2) over :data:`CORRUGATION_RANGE`, where the corrugation
is well above the noise of AIREBO's plain 3 sigma cutoff, about 1e-5 nN/nm) with one shell (the paper's law
``mgs2024``: its set is the same fit) and with :data:`SHELLS` shells; then, on curved bilayers, the
:data:`SHELLS`-shell set's amplitudes scaled per shell to match rigid LAMMPS tubes of six pairs
(:func:`tube_factors`, set ``LJ-AIREBO-K3T``), and with the corrugation's curvature factor ``1 - b / Rbar^2``
fitted too (:func:`curvature_fit`, set ``LJ-AIREBO-K3C``, the one recommended for LJ inside AIREBO).
"""
from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

import numpy as np

from contactlaws import archive

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"
SETS = HERE / "parameter_sets"
SCAN = DATA / "flat_LJ-AIREBO.nc"
SHELL_CONSTANTS = DATA / "shell_constants.json"
#: normal gaps [nm] of the corrugation fit: above 0.38 nm the first shell's coefficient (4e-5 nN/nm at 0.40 nm)
#: is within a few times the cutoff noise and steepens; the tubes' gaps lie at 0.33-0.36 nm
CORRUGATION_RANGE = (0.29, 0.38)
PSI1_RANGE = (0.29, 1.0)
SHELLS = 3
RIGID_TUBES = DATA / "rigid_tubes_LJ-AIREBO.json"
#: curved bilayers of the tube correction: rigid ideal coaxial tubes, periodic, about 10 nm, 9 points over a force
#: period; zigzag pairs feel the shells along the armchair direction (1, 3), armchair pairs shell 2. None of them
#: is a pair of the validation suite (benchmarks/bench_validation.py)
CALIBRATION_TUBES = [((12, 0), (21, 0)), ((20, 0), (29, 0)), ((30, 0), (39, 0)),
                     ((7, 7), (12, 12)), ((12, 12), (17, 17)), ((18, 18), (23, 23))]


def rescan() -> None:
    """Remake the LAMMPS data of ``data/`` (flat scan and shell constants)."""
    import math

    from cntatomistic.materials import shell_constants
    from cntatomistic.scans import flat_scan

    a = 0.1397
    g_a = np.arange(12) * (3 * a / 12)
    g_z = np.arange(8) * (math.sqrt(3) * a / 8)
    g_n = np.round(np.concatenate([np.arange(0.28, 0.6001, 0.01), np.arange(0.64, 1.2001, 0.04)]), 4)
    ds = flat_scan("LJ-AIREBO", g_n=g_n, g_a=g_a, g_z=g_z)
    ds.attrs["purpose"] = "calibration to the flexible statics' potential: full registry cell 12 x 8, g_n 0.28-1.2 nm"
    archive.write(ds, SCAN)
    _write_text(RIGID_TUBES, json.dumps(rigid_tube_scans(), indent=1) + "\n")
    out = {}
    for intra in ("airebo", "rebo"):
        c = shell_constants(intra)
        out[intra] = {"values": c.material_set(), "E_2d_N_per_m": c.E_2d, "nu": c.nu, "membrane_rms_N_per_m":
                      c.membrane_rms, "bending_rms_N_per_m": c.bending_rms, "hoop_prestrain": c.hoop_prestrain,
                      "tubes": c.tubes, "notes": c.notes}
    _write_text(SHELL_CONSTANTS, json.dumps(out, indent=1) + "\n")


def rigid_tube_scans() -> list[dict]:
    """LAMMPS pull-out force [nN] of the rigid :data:`CALIBRATION_TUBES` with LJ inside AIREBO."""
    from contactlaws.nanotube import TubePair
    from cntatomistic.tubes import rigid_tube_scan

    out = []
    for inner, outer in CALIBRATION_TUBES:
        T = TubePair.from_indices(inner, outer).axial_period
        cells = max(1, round(10.0 / T))
        u = np.linspace(0.0, T / 2.0, 9)
        ds = rigid_tube_scan(inner=inner, outer=outer, cells=cells, potential="LJ-AIREBO", steps=u)
        out.append({"inner": list(inner), "outer": list(outer), "cells": cells, "length_nm": cells * T,
                    "u_nm": u.tolist(), "pullout_force_nN": ds.pullout_force.values.tolist(),
                    "atoms": int(ds.attrs["atoms"])})
    return out


def _write_text(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def fits():
    """The one-shell and the :data:`SHELLS`-shell fits of the committed scan."""
    from contactlaws_multishell.calibrate import fit_multishell

    ds = archive.read(SCAN)
    return [fit_multishell(ds, k, gn_range=CORRUGATION_RANGE, psi1_range=PSI1_RANGE, source=str(SCAN))
            for k in (1, SHELLS)]


def shell_curves(parameters: dict, inner, outer, length: float, u: np.ndarray) -> np.ndarray:
    """The rigid closed-form pull-out force [nN] of each shell alone ((shells, len(u))), chirality radii: the
    columns of the linear tube correction (the force is linear in every shell's amplitude)."""
    import contactlaws
    from contactlaws.analytical import closed_form
    from contactlaws.nanotube import TubePair
    from contactlaws.rigid import RigidTubes

    pair = TubePair.from_indices(inner, outer)
    cols = []
    for k in range(len(parameters["shells"])):
        p = {**parameters, "shells": [{**sh, "amplitude": sh["amplitude"] if j == k else 0.0,
                                       "amplitude2": sh.get("amplitude2", 0.0) if j == k else 0.0}
                                      for j, sh in enumerate(parameters["shells"])]}
        law = contactlaws.get_law("multishell", p, variants=("curvature",), below_limit="ignore")
        model = RigidTubes(pair, law, length, "outer", r_inner=pair.inner.radius, r_outer=pair.outer.radius)
        cols.append(closed_form(model, u, 0.0)["pullout_force"])
    return np.array(cols)


def tube_columns(fit) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """Per rigid tube pair of :data:`RIGID_TUBES`: the flat fit's per-shell rigid forces [nN] (:func:`shell_curves`),
    the LAMMPS force [nN] and the pair's mean radius [nm]."""
    from contactlaws.nanotube import TubePair

    params = fit.parameters.model_dump()
    out = []
    for rec in json.loads(RIGID_TUBES.read_text()):
        u = np.asarray(rec["u_nm"])
        pair = TubePair.from_indices(rec["inner"], rec["outer"])
        cols = shell_curves(params, rec["inner"], rec["outer"], rec["length_nm"], u)
        out.append((cols, np.asarray(rec["pullout_force_nN"]), 0.5 * (pair.inner.radius + pair.outer.radius)))
    return out


def tube_factors(fit, corrugation_curvature: float = 0.0,
                 columns: list[tuple[np.ndarray, np.ndarray, float]] | None = None) -> tuple[np.ndarray, float]:
    """Per-shell factors on the flat fit's amplitudes that make the rigid closed form match the rigid LAMMPS
    tubes of :data:`RIGID_TUBES` (linear least squares, each pair weighted by its amplitude so that the
    armchair pairs count as much as the zigzag ones); a shell that makes under 1 % of every pair's force keeps 1.
    Returns the factors and the largest relative amplitude error over the pairs after the correction. With
    ``corrugation_curvature`` ``b`` [nm^2] the columns carry the law's curvature factor ``1 - b / Rbar^2`` of each
    pair (exact for rigid tubes: the force is all corrugation). ``columns``: :func:`tube_columns` of ``fit``, if
    made already."""
    blocks = [((1.0 - corrugation_curvature / r_bar**2) * cols, y)
              for cols, y, r_bar in (columns if columns is not None else tube_columns(fit))]
    A = np.concatenate([cols.T / np.ptp(y) for cols, y in blocks])
    b = np.concatenate([y / np.ptp(y) for _, y in blocks])
    # a shell is fitted where it makes at least 1 % of some pair's force (shell 3, the second harmonic along the
    # zigzag axis, makes 0.05 %: its factor would be noise)
    felt = np.array([max(np.ptp(cols[k]) / np.ptp(y) for cols, y in blocks) >= 0.01 for k in range(A.shape[1])])
    f = np.ones(A.shape[1])
    f[felt] = np.linalg.lstsq(A[:, felt], b, rcond=None)[0]
    worst = max(abs(np.ptp(f @ cols) / np.ptp(y) - 1.0) for cols, y in blocks)
    return f, float(worst)


def curvature_fit(fit, columns: list[tuple[np.ndarray, np.ndarray, float]] | None = None) -> tuple[float, np.ndarray,
                                                                                             float]:
    """The corrugation curvature ``b`` [nm^2] (and the shell factors at it) that makes the rigid tubes' largest
    amplitude error smallest (bounded 1-D search over 0-0.05 nm^2), and that error."""
    from scipy.optimize import minimize_scalar

    if columns is None:                          # the closed forms once; each trial b only rescales them
        columns = tube_columns(fit)
    res = minimize_scalar(lambda b: tube_factors(fit, b, columns)[1], bounds=(0.0, 0.05), method="bounded",
                          options={"xatol": 1e-5})
    factors, worst = tube_factors(fit, float(res.x), columns)
    return float(res.x), factors, worst


def corrected(fit, factors: np.ndarray, corrugation_curvature: float = 0.0):
    """The multi-shell parameters of ``fit`` with every shell's amplitudes multiplied by its tube factor (and the
    corrugation curvature ``b`` [nm^2])."""
    p = fit.parameters.model_dump()
    p["corrugation_curvature"] = float(corrugation_curvature)
    p["shells"] = [{**sh, "amplitude": sh["amplitude"] * fk, "amplitude2": sh.get("amplitude2", 0.0) * fk}
                   for sh, fk in zip(p["shells"], factors)]
    return p


def mgs2024_values(fit) -> dict[str, float]:
    """The paper's law's parameters from a one-shell fit (the same function: Psi_2 = p02 g02 exp(-g_n/g02))."""
    if fit.shells != 1:
        raise ValueError(f"the paper's law has one shell; this fit has {fit.shells}")
    p = fit.parameters
    return {"p01": p.p01, "g01": p.g01, "p02": p.shells[0].amplitude, "g02": p.shells[0].decay, "a_cc": p.a_cc}


def _mgs2024_toml(fit) -> str:
    v = mgs2024_values(fit)
    lines = ['law = "mgs2024"', 'name = "LJ-AIREBO"',
             f'source = "one-shell fit to the rigid flat-bilayer LAMMPS scan {SCAN.name} (LJ inside AIREBO, 3 sigma; '
             f'sha256 {fit.sha256[:16]}): Psi_1 over g_n {PSI1_RANGE[0]}-{PSI1_RANGE[1]} nm, Psi_2 over '
             f'{CORRUGATION_RANGE[0]}-{CORRUGATION_RANGE[1]} nm"',
             f'description = "the paper\'s law for the flexible statics\' potential; corrugation RMS error '
             f'{fit.corrugation_rms:.3e} nN/nm"', "", "[values]"]
    lines += [f"{k} = {val!r}" for k, val in v.items()]
    return "\n".join(lines) + "\n"


def _multishell_toml(name: str, params: dict, source: str, description: str) -> str:
    shells = ", ".join("{ " + ", ".join(f"{k} = {float(v)!r}" for k, v in sh.items()) + " }" for sh in params["shells"])
    return (f'law = "multishell"\nname = "{name}"\nsource = "{source}"\ndescription = "{description}"\n\n[values]\n'
            f'p01 = {float(params["p01"])!r}\ng01 = {float(params["g01"])!r}\na_cc = {float(params["a_cc"])!r}\n'
            + (f'corrugation_curvature = {float(params["corrugation_curvature"])!r}\n'
               if params.get("corrugation_curvature") else "")
            + f'shells = [{shells}]\n')


def tube_corrected_toml(fit, factors: np.ndarray, worst: float) -> str:
    """The parameter file of the tube-corrected multi-shell set (``LJ-AIREBO-K{SHELLS}T``)."""
    return _multishell_toml(
        f"LJ-AIREBO-K{fit.shells}T", corrected(fit, factors),
        f"LJ-AIREBO-K{fit.shells} (flat scan {SCAN.name}, sha256 {fit.sha256[:16]}) with the shell amplitudes scaled "
        f"by {', '.join(f'{x:.4f}' for x in factors)} to match rigid LAMMPS tubes with LJ inside AIREBO "
        f"({RIGID_TUBES.name}: {len(CALIBRATION_TUBES)} zigzag and armchair pairs, none of the validation suite)",
        f"LJ inside AIREBO, {fit.shells} shells, corrected on curved bilayers; rigid tube amplitudes within "
        f"{worst:.1%}")


def curvature_corrected_toml(fit, b: float, factors: np.ndarray, worst: float) -> str:
    """The parameter file of the curvature-corrected multi-shell set (``LJ-AIREBO-K{SHELLS}C``)."""
    return _multishell_toml(
        f"LJ-AIREBO-K{fit.shells}C", corrected(fit, factors, b),
        f"LJ-AIREBO-K{fit.shells} (flat scan {SCAN.name}, sha256 {fit.sha256[:16]}) with the corrugation scaled by "
        f"1 - b/Rbar^2, b = {b:.5f} nm^2, and the shell amplitudes by {', '.join(f'{x:.4f}' for x in factors)}, to "
        f"match rigid LAMMPS tubes with LJ inside AIREBO ({RIGID_TUBES.name}: {len(CALIBRATION_TUBES)} zigzag and "
        f"armchair pairs, none of the validation suite)",
        f"LJ inside AIREBO, {fit.shells} shells, curvature-corrected on curved bilayers; rigid tube amplitudes within "
        f"{worst:.1%}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rescan", action="store_true", help="remake the LAMMPS data first (extra [md])")
    ap.add_argument("--write", action="store_true", help="write the parameter sets and the shell constants")
    args = ap.parse_args(argv)
    if args.rescan:
        rescan()
    one, many = fits()
    print(f"scan {SCAN.name}: corrugation fit g_n {CORRUGATION_RANGE} nm, Psi_1 fit g_n {PSI1_RANGE} nm")
    print(f"{'law':<12} {'set':<16} {'shells':>6} {'corrugation RMS [nN/nm]':>24} {'max rel 0.30-0.40':>18}")
    for fit, law, name in ((one, "mgs2024", "LJ-AIREBO"), (one, "multishell", "LJ-AIREBO-K1"),
                           (many, "multishell", f"LJ-AIREBO-K{SHELLS}")):
        print(f"{law:<12} {name:<16} {fit.shells:>6} {fit.corrugation_rms:24.3e} {fit.corrugation_max_rel:18.3e}")
    print("mgs2024 LJ-AIREBO:", {k: float(f"{v:.6g}") for k, v in mgs2024_values(one).items()})
    columns = tube_columns(many)
    factors, worst = tube_factors(many, columns=columns)
    print(f"tube correction of LJ-AIREBO-K{SHELLS} on {len(CALIBRATION_TUBES)} rigid LAMMPS tube pairs: shell factors "
          f"{', '.join(f'{x:.4f}' for x in factors)}; largest amplitude error after it {worst:.2%}")
    b, c_factors, c_worst = curvature_fit(many, columns)
    print(f"with the corrugation's curvature factor 1 - b/Rbar^2: b = {b:.5f} nm^2, shell factors "
          f"{', '.join(f'{x:.4f}' for x in c_factors)}; largest amplitude error {c_worst:.2%}")
    consts = json.loads(SHELL_CONSTANTS.read_text())
    for intra, c in consts.items():
        print(f"graphene {intra.upper()}: {c['values']} (E_2d {c['E_2d_N_per_m']:.1f} N/m, nu {c['nu']:.3f})")
    if args.write:
        _write_text(SETS / "mgs2024-LJ-AIREBO.toml", _mgs2024_toml(one))
        for fit in (one, many):
            name = f"LJ-AIREBO-K{fit.shells}"
            fit.write_toml(SETS / f"multishell-{name}.toml", name, "LJ inside AIREBO")
        _write_text(SETS / f"multishell-LJ-AIREBO-K{SHELLS}T.toml", tube_corrected_toml(many, factors, worst))
        _write_text(SETS / f"multishell-LJ-AIREBO-K{SHELLS}C.toml", curvature_corrected_toml(many, b, c_factors,
                                                                                            c_worst))
        print(f"wrote {SETS}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
