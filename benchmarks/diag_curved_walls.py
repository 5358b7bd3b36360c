"""Diagnosis of the armchair error of docs/validation.md: how the interlayer traction and the relaxed deformation
split between the two curved walls, in LAMMPS and in the continuum, per Fourier mode around the circumference.

    python benchmarks/diag_curved_walls.py [a15-20 ...]      # extra [md]; about 1 min per pair
    python benchmarks/diag_curved_walls.py --potential KC-REBO a15-20 z26-35   # KC between REBO walls

For each pair of the validation suite (rigid ideal tubes at the chirality radii, LJ inside AIREBO or KC between
REBO walls at REBO's bond):

* the radial interlayer traction on each wall [nN/nm^2]: its mean and the amplitude of the modes of the registry
  pattern (:func:`pattern_modes`: 5, 10, 20 waves for armchair pairs, 9, 18 for zigzag ones), from the LAMMPS forces of the other wall (the whole system's forces minus each wall's
  own) and from the continuum's rigid surface fields (recommended law, curvature variant);
* the relaxed walls' radius modes [nm]: LAMMPS (every atom free, CG to 1e-5 eV/A) and ``fe-both`` (the gap field
  of the relaxed state, periodic cell, 48 cubic elements around).

Mode amplitudes are least-squares fits over all atoms (no binning: the atoms of achiral tubes sit at few angles).
"""
from __future__ import annotations

import math
import sys
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
EV_PER_A_TO_NN = 1.602176634


def pattern_modes(inner, outer) -> tuple[int, ...]:
    """The circumferential wave numbers of the pair's registry pattern: the first-shell harmonics'
    (``TubePair.registry_wavenumbers``) and their doubles. Armchair: 5, 10, 20; zigzag: 9, 18."""
    from contactlaws.nanotube import TubePair

    waves = {round(k) for k in TubePair.from_indices(inner, outer).registry_wavenumbers} - {0}
    return tuple(sorted(waves | {2 * w for w in waves}))


def _fit_modes(theta: np.ndarray, values: np.ndarray, modes: tuple[int, ...]) -> tuple[float, dict[int, float]]:
    A = np.column_stack([np.ones_like(theta)] + [f(n * theta) for n in modes for f in (np.cos, np.sin)])
    c = np.linalg.lstsq(A, values, rcond=None)[0]
    return float(c[0]), {n: float(math.hypot(c[1 + 2 * k], c[2 + 2 * k])) for k, n in enumerate(modes)}


def lammps_walls(inner, outer, cells: int) -> dict:
    """Rigid radial tractions and relaxed radius modes of each wall (LAMMPS, the selected reference potential)."""
    import bench_validation as bench
    from cntatomistic.adapter import shipped_potentials_dir
    from cntatomistic.potentials import interlayer_potential
    from cntatomistic.runner import LammpsSession
    from cntatomistic.structures import Structure, coaxial_tubes

    a_cc = bench.POTENTIALS[bench.POTENTIAL]["a_cc"]
    s = coaxial_tubes([inner, outer], cells, periodic=True, a_cc=a_cc)
    modes = pattern_modes(inner, outer)
    if bench.POTENTIAL == "LJ-AIREBO":
        pot = interlayer_potential("LJ-AIREBO")
        both = lambda d: pot.commands(d, [(1, 2)])                                        # noqa: E731
        alone = ["pair_style airebo 3.0 1 1", f"pair_coeff * * {shipped_potentials_dir()}/CH.airebo C"]
    else:                                     # KC between REBO walls: REBO alone is each wall's own force
        pot = interlayer_potential("KC")
        rebo = str(shipped_potentials_dir() / "CH.rebo")
        both = lambda d: pot.commands(d, [(1, 2)], rebo_file=rebo)                        # noqa: E731
        alone = ["pair_style rebo", f"pair_coeff * * {rebo} C"]
    from contactlaws.nanotube import TubePair

    quarter = TubePair.from_indices(inner, outer, a_cc).axial_period / 8.0   # a quarter of the force period [nm]
    with LammpsSession(s, both) as S:
        S.evaluate()
        f_all, x = S.forces(), S.positions() / 10.0
        S.cmd("group inner type 1", f"displace_atoms inner move {quarter * 10.0:.12f} 0 0 units box")
        S.evaluate()
        f_q = S.forces()
        S.cmd(f"displace_atoms inner move {-quarter * 10.0:.12f} 0 0 units box")
        S.cmd("min_style cg", "minimize 0.0 1e-5 5000 50000")
        x_rel = S.positions() / 10.0
    out = {}
    for w, name in ((1, "inner"), (2, "outer")):
        m = s.molecules == w
        sub = Structure(s.positions[m], np.ones(m.sum(), int), np.ones(m.sum(), int), s.box, s.periodic, {})
        with LammpsSession(sub, lambda d: alone) as S:
            S.evaluate()
            f_own = S.forces()
        f = (f_all[m] - f_own) * EV_PER_A_TO_NN
        f_axial_quarter = np.zeros(len(s.positions))
        f_axial_quarter[m] = (f_q[m, 0] - f_own[:, 0]) * EV_PER_A_TO_NN     # own forces do not move rigidly
        th = np.arctan2(x[m, 2], x[m, 1])
        radial = f[:, 1] * np.cos(th) + f[:, 2] * np.sin(th)
        area = 2 * math.pi * np.hypot(x[m, 1], x[m, 2]).mean() * s.info["length"] / m.sum()
        mean, t_modes = _fit_modes(th, radial / area, modes)
        # the axial traction at the rigid registry u = 0 is zero by symmetry; a quarter period on it is not
        a_mean, a_modes = _fit_modes(th, f_axial_quarter[m] / area, modes)
        th_r = np.arctan2(x_rel[m, 2], x_rel[m, 1])
        r_mean, r_modes = _fit_modes(th_r, np.hypot(x_rel[m, 1], x_rel[m, 2]), modes)
        out[name] = {"traction_mean": mean, "traction_modes": t_modes, "radius": r_mean, "radius_modes": r_modes,
                     "axial_mean": a_mean, "axial_modes": a_modes}
    return out


def continuum_walls(label: str, inner, outer) -> dict:
    """The continuum's rigid radial tractions per wall (each wall the slave) and the relaxed gap modes of fe-both."""
    import contactlaws
    from contactlaws.nanotube import TubePair
    from contactlaws.rigid import RigidTubes, surface_fields

    import bench_validation as bench
    from cntstudies import fidelity

    r = contactlaws.recommend(bench.POTENTIAL)
    law = contactlaws.get_law(r.law, r.parameter_set, variants=r.variants, below_limit="ignore")
    pair = TubePair.from_indices(inner, outer, bench.POTENTIALS[bench.POTENTIAL]["a_cc"])
    geo = bench.pair_geometry(inner, outer)
    modes = pattern_modes(inner, outer)
    out = {}
    for slave in ("inner", "outer"):
        model = RigidTubes(pair, law, geo["length"], slave, r_inner=pair.inner.radius, r_outer=pair.outer.radius)
        fields = surface_fields(model, u=0.0, n_circ=720)
        p = fields["pressure"]
        t1 = surface_fields(model, u=geo["period"] / 8.0, n_circ=720)["t1"]
        th = p[p.dims[1]].values
        # the pressure p acts against the normal pointing at the other wall: radially outward on the inner wall
        # means p < 0 there; the LAMMPS radial traction of the inner wall is -p, of the outer wall +p
        sign = -1.0 if slave == "inner" else 1.0
        mean, t_modes = _fit_modes(th, sign * p.mean(dim=p.dims[0]).values, modes)
        a_mean, a_modes = _fit_modes(th, t1.mean(dim=t1.dims[0]).values, modes)
        out[slave] = {"traction_mean": mean, "traction_modes": t_modes, "axial_mean": a_mean, "axial_modes": a_modes}
    sc = bench.scene_for(label, inner, outer, "unrelaxed", None).with_changes(
        fe={"degree": 3, "n_axial": 4, "n_circ": 48}, loading={"points": None, "stop": geo["u"][1], "steps": 1},
        outputs={"fields": True, "field_steps": [0]})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = fidelity.run(sc, "fe-both")
    gn = ds["g_n"].sel(field_step=0).mean(dim="theta1")
    out["gap_mean"], out["gap_modes"] = _fit_modes(gn.theta2.values, gn.values, modes)
    return out


def main(argv: list[str] | None = None) -> int:
    import bench_validation as bench

    args = list(argv if argv is not None else sys.argv[1:])
    if "--potential" in args:
        k = args.index("--potential")
        bench.use_potential(args[k + 1])
        del args[k:k + 2]
    labels = args or ["a15-20"]
    pairs = {lab: (i, o) for lab, i, o, _ in bench.PAIRS}
    for lab in labels:
        inner, outer = pairs[lab]
        md = lammps_walls(inner, outer, bench.pair_geometry(inner, outer)["cells"])
        fe = continuum_walls(lab, inner, outer)
        MODES = pattern_modes(inner, outer)
        print(f"{lab}: rigid radial traction [nN/nm^2], mean and modes {MODES}")
        for wall in ("inner", "outer"):
            a, b = md[wall], fe[wall]
            print(f"  {wall:5s} LAMMPS    {a['traction_mean']:+.4f}  " + "  ".join(
                f"{a['traction_modes'][n]:.3e}" for n in MODES))
            print(f"  {wall:5s} continuum {b['traction_mean']:+.4f}  " + "  ".join(
                f"{b['traction_modes'][n]:.3e}" for n in MODES))
        print(f"  axial traction a quarter force period on [nN/nm^2], mean and modes {MODES}")
        for wall in ("inner", "outer"):
            a, b = md[wall], fe[wall]
            print(f"  {wall:5s} LAMMPS    {a['axial_mean']:+.4f}  " + "  ".join(f"{a['axial_modes'][n]:.3e}" for n in MODES))
            print(f"  {wall:5s} continuum {b['axial_mean']:+.4f}  " + "  ".join(f"{b['axial_modes'][n]:.3e}" for n in MODES))
        gap = {n: md["outer"]["radius_modes"][n] for n in MODES}
        print("  relaxed radius modes [nm]: LAMMPS inner " + "  ".join(f"{md['inner']['radius_modes'][n]:.2e}"
                                                                       for n in MODES)
              + ", outer " + "  ".join(f"{gap[n]:.2e}" for n in MODES))
        print("  relaxed gap modes [nm]: fe-both " + "  ".join(f"{fe['gap_modes'][n]:.2e}" for n in MODES)
              + f" (mean gap {fe['gap_mean']:.5f} nm; LAMMPS {md['outer']['radius'] - md['inner']['radius']:.5f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
