"""Finite tubes against periodic ones, atomistic and continuum: what the tube ends do to the pull-out force.

    python benchmarks/bench_validation_finite.py --md --jobs 2   # LAMMPS statics of the finite scenes (extra [md])
    python benchmarks/bench_validation_finite.py --run           # fe-both of the same scenes
    python benchmarks/bench_validation_finite.py                 # the table of docs/validation.md (markdown)

For each pair of :data:`FINITE_PAIRS` (the paper's Cases 1 and 2, LJ inside AIREBO) the scene of ``fe-both``'s
finite tubes, built atom by atom: the inner tube of the periodic scene's length (about 10 nm) centred in an outer
tube longer by at least ``2 (u_max + 1 nm)``, so that the inner tube's ends stay inside the outer one over the
whole path; the walls' relative centre-of-mass displacement prescribed (``tube_statics(...,
loading="distributed")``, the load spread over the atoms as the engine's frame motion spreads it), every atom
free, the periodic scene's four load points. ``fe-both`` runs the same lengths (``fe.options.lengths``) from
chirality radii with the recommended calibration. The end effect is the finite amplitude over the periodic one
(the periodic records of :mod:`bench_validation`), each fidelity against its own.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import bench_validation as bench  # noqa: E402

FINITE_PAIRS = ["z26-35", "a15-20"]
#: each end of the outer tube beyond the inner tube's, at the end of the path [nm]
END_MARGIN = 1.0


def finite_geometry(label: str) -> dict[str, Any]:
    """The periodic scene's geometry plus the outer tube's cells and both lengths [nm]."""
    inner, outer = next((i, o) for lab, i, o, _ in bench.PAIRS if lab == label)
    geo = bench.pair_geometry(inner, outer)
    u_max = max(abs(x) for x in geo["u"])
    outer_cells = geo["cells"] + 2 * math.ceil((u_max + END_MARGIN) / geo["period"])
    return {**geo, "inner": inner, "outer": outer, "outer_cells": outer_cells,
            "lengths": [geo["length"], outer_cells * geo["period"]]}


def _path(label: str, rung: str) -> Path:
    return bench.RESULTS / f"{label}--{rung}_finite_centred.json"


def run_md(label: str) -> dict[str, Any]:
    from cntatomistic.tubes import tube_statics

    g = finite_geometry(label)
    ftol = bench.md_ftol(next(k for lab, _, _, k in bench.PAIRS if lab == label))
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = tube_statics(inner=g["inner"], outer=g["outer"], cells=g["cells"], outer_cells=g["outer_cells"],
                          steps=g["u"], ftol=ftol, max_iter=20000, periodic=False, loading="distributed",
                          **bench.POTENTIALS[bench.POTENTIAL]["md"])
    rec = {"label": label, "rung": "md statics, finite tubes (centred, distributed load)", "lengths": g["lengths"],
           "u": ds.u_measured.values.tolist(), "pullout_force": ds.pullout_force.values.tolist(),
           "reaction": ds.reaction.values.tolist(), "atoms": int(ds.attrs["atoms"]),
           "relaxed_gap": float(ds.attrs["relaxed_mean_gap_nm"]), "wall_time_s": time.perf_counter() - t0,
           "boundary_conditions": ds.attrs["boundary_conditions"], "units": "nN",
           "ftol_eV_per_A": ftol, "residual_force_nN": ds.residual_force.values.tolist(),
           "newton_polish": ds.attrs["newton_polish"], "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    bench._write(_path(label, "md_statics"), rec)
    return rec


def run_rigid(label: str) -> dict[str, Any]:
    """Rigid LAMMPS tubes of the same finite scene and of the periodic one (seconds): the end effect without
    relaxation. Records ``<pair>--rigid_lammps_finite_centred.json`` and ``<pair>--rigid_lammps.json``."""
    from cntatomistic.tubes import rigid_tube_scan

    g = finite_geometry(label)
    pot = "LJ-AIREBO" if bench.POTENTIAL == "LJ-AIREBO" else bench.POTENTIALS[bench.POTENTIAL]["md"]["potential"]
    out = {}
    for name, kw in (("rigid_lammps", {}), ("rigid_lammps_finite", {"outer_cells": g["outer_cells"], "periodic": False})):
        t0 = time.perf_counter()
        ds = rigid_tube_scan(inner=g["inner"], outer=g["outer"], cells=g["cells"], potential=pot, steps=g["u"],
                             a_cc=bench.POTENTIALS[bench.POTENTIAL]["a_cc"], **kw)
        rec = {"label": label, "rung": f"rigid LAMMPS, {'finite tubes (centred)' if kw else 'periodic'}",
               "lengths": g["lengths"] if kw else [g["length"]] * 2, "u": g["u"],
               "pullout_force": ds.pullout_force.values.tolist(), "atoms": int(ds.attrs["atoms"]),
               "wall_time_s": time.perf_counter() - t0, "units": "nN"}
        path = _path(label, "rigid_lammps") if kw else bench._record_path(label, "rigid_lammps")
        bench._write(path, rec)
        out[name] = rec
    return out


#: the finite rungs of fe-both: record name -> scene FE changes ("fe-both, atoms": the walls interact through
#: their atoms, AIREBO's LJ as a pair potential; ``docs/fe-both.md``)
FE_RUNGS = {"fe-both": {}, "fe-both, atoms": {"interaction": "atoms", "pair_potential": "LJ-AIREBO"}}   # LJ only


def run_fe_both(label: str, rung: str = "fe-both") -> dict[str, Any]:
    from cntstudies import fidelity

    g = finite_geometry(label)
    sc = bench.scene_for(label, g["inner"], g["outer"], "unrelaxed", None).with_changes(
        fe={"periodic": False, "options": {"lengths": g["lengths"]}, **FE_RUNGS[rung]})
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = fidelity.run(sc, "fe-both")
    P = ds.pullout_force.values
    rec = {"label": label, "rung": f"{rung}, finite tubes (centred)", "lengths": g["lengths"], "u": ds.u.values.tolist(),
           "pullout_force": P.tolist(), "amplitude": float(P.max() - P.min()), "wall_time_s": time.perf_counter() - t0,
           "size": int(ds.attrs.get("size", -1)), "mesh": json.loads(ds.attrs["mesh_selection"])["chosen"]
           if "mesh_selection" in ds.attrs else None, "status": "ok"}
    bench._write(_path(label, bench._slug(rung)), rec)
    return rec


def rows() -> list[dict[str, Any]]:
    """Per pair and fidelity: periodic and finite amplitudes [nN] and the end effect (finite / periodic - 1)."""
    out = []
    for label in FINITE_PAIRS:
        for fid, periodic_rung, finite_rung in (("md statics", "md_statics", "md_statics"),
                                                ("rigid LAMMPS", "rigid_lammps", "rigid_lammps"),
                                                ("fe-both", "fe-both", "fe-both"),
                                                ("fe-both, atoms", "fe-both__atoms", "fe-both__atoms")):
            per, fin = bench._record_path(label, periodic_rung), _path(label, finite_rung)
            if not (per.exists() and fin.exists()):
                continue
            md_u = json.loads(bench._record_path(label, "md_statics").read_text())["u"]
            a_per, a_fin = (bench.amplitude_at(json.loads(p.read_text()), md_u) for p in (per, fin))
            rec = json.loads(fin.read_text())
            out.append({"pair": label, "fidelity": fid, "periodic": a_per, "finite": a_fin,
                        "end_effect": a_fin / a_per - 1.0, "lengths": rec["lengths"], "wall_time_s": rec["wall_time_s"]})
    return out


def table(rs: list[dict[str, Any]]) -> str:
    lines = ["| pair | fidelity | periodic amplitude [nN] | finite amplitude [nN] | end effect | finite vs statics "
             "| lengths [nm] | time [s] |", "|---|---|---|---|---|---|---|---|"]
    md = {r["pair"]: r["finite"] for r in rs if r["fidelity"] == "md statics"}
    for r in rs:
        vs = ("-" if not r["fidelity"].startswith("fe-both") or r["pair"] not in md else
              f"{100 * (r['finite'] / md[r['pair']] - 1):+.1f} %")
        lines.append(f"| {r['pair']} | {r['fidelity']} | {r['periodic']:.4f} | {r['finite']:.4f} | "
                     f"{100 * r['end_effect']:+.1f} % | {vs} | {r['lengths'][0]:.2f} in {r['lengths'][1]:.2f} | "
                     f"{r['wall_time_s']:.3g} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--md", action="store_true", help="LAMMPS statics of the pairs without a record")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--run", action="store_true", help="fe-both of the pairs without a record")
    ap.add_argument("--rerun", action="store_true", help="with --run: also the pairs that have a record")
    args = ap.parse_args(argv)
    bench.RESULTS.mkdir(parents=True, exist_ok=True)
    if args.md:
        todo = [lab for lab in FINITE_PAIRS if not _path(lab, "md_statics").exists()]
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            for lab, rec in zip(todo, pool.map(run_md, todo)):
                print(f"{lab}: finite statics, amplitude {np.ptp(rec['pullout_force']):.4f} nN, "
                      f"{rec['wall_time_s']:.0f} s", flush=True)
    if args.md:
        for lab in FINITE_PAIRS:
            if not _path(lab, "rigid_lammps").exists():
                run_rigid(lab)
    if args.run:
        for lab in FINITE_PAIRS:
            for rung in FE_RUNGS:
                if args.rerun or not _path(lab, bench._slug(rung)).exists():
                    rec = run_fe_both(lab, rung)
                    print(f"{lab}: {rung} finite, amplitude {rec['amplitude']:.4f} nN, {rec['wall_time_s']:.1f} s",
                          flush=True)
    print(table(rows()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
