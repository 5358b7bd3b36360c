"""Speed of the atomistic reference itself: LAMMPS' CG against preconditioned Newton-Krylov, side by side.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_statics.py [--pairs a15-20 a21-26 a6-11 z26-35] [--json FILE]
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_statics.py --mode twist --pairs a15-20 z26-35 c14.6-21.9

For each pair of the validation suite (LJ inside AIREBO), the statics of ``bench_validation.py`` (its shortest
periodic box, its load points, its force tolerance: 1e-6 eV/A for armchair pairs, 1e-4 for zigzag) run twice in
one process, ``tube_statics(minimizer="cg")`` (LAMMPS' CG, the polish where it stops above ftol) and
``minimizer="newton"`` (:mod:`cntatomistic.minimize`, the default with AIREBO). Prints wall time, the ratio,
the force evaluations, the largest load difference (scaled to the pair's ~10 nm, as the validation records)
against the amplitude, and the residual forces. ``--mode twist``: the twisting statics of
``bench_validation_twist.py`` (eight rotations over the moment's period, ftol 1e-6 eV/A). Appends a record to
``benchmarks/results/statics/newton_vs_cg.json``.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import bench_validation as bench  # noqa: E402

OUT = HERE / "results" / "statics" / "newton_vs_cg.json"


def run(label: str, minimizer: str, mode: str = "pullout") -> dict:
    from cntatomistic.tubes import tube_statics

    import bench_validation_twist as twist

    if mode == "pullout":
        inner, outer, kind = next((i, o, k) for lab, i, o, k in bench.PAIRS if lab == label)
        geo = bench.pair_geometry(inner, outer)
        ftol, steps, scale, load = bench.md_ftol(kind), geo["u"], geo["length"] / geo["md_length"], "pullout_force"
    else:
        inner, outer, cells = next((i, o, c) for lab, i, o, c in twist.PAIRS if lab == label)
        geo = bench.pair_geometry(inner, outer)
        tg = twist.geometry(inner, outer, cells)
        ftol, steps, scale, load = twist.FTOL, tg["phi"], tg["cells"] / tg["md_cells"], "twisting_moment"
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = tube_statics(inner=inner, outer=outer, cells=geo["md_cells"], steps=steps, ftol=ftol, max_iter=20000,
                          a_cc=0.1397, loading="distributed", intralayer="airebo", minimizer=minimizer, mode=mode)
    wall = time.perf_counter() - t0
    return {"wall_time_s": wall, "load": (ds[load].values * scale).tolist(), "load_name": load,
            "residual_force_nN": ds.residual_force.sel(norm="2-norm").values.tolist(), "ftol_eV_per_A": ftol,
            "minimizer": ds.attrs["minimizer"], "newton_polish": ds.attrs["newton_polish"],
            "atoms": int(ds.attrs["atoms"]), "md_cells": geo["md_cells"],
            "relaxed_gap_nm": float(ds.attrs["relaxed_mean_gap_nm"])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", nargs="+", default=["a15-20", "a21-26", "a6-11", "z26-35"])
    ap.add_argument("--mode", choices=["pullout", "twist"], default="pullout")
    ap.add_argument("--json", type=Path, default=OUT)
    args = ap.parse_args()
    if bench.POTENTIAL != "LJ-AIREBO":
        raise SystemExit("bench_statics compares the LJ-in-AIREBO statics (Newton stalls on KC's forces)")
    rows = []
    unit = "nN" if args.mode == "pullout" else "nN nm"
    print(f"{'pair':8} {'atoms':>5} {'CG [s]':>8} {'Newton [s]':>10} {'CG/Newton':>9} {'max |dP| [' + unit + ']':>16} "
          f"{'amplitude [' + unit + ']':>17} {'gap diff [nm]':>13}")
    for label in args.pairs:
        newton, cg = run(label, "newton", args.mode), run(label, "cg", args.mode)
        P_n, P_c = np.array(newton["load"]), np.array(cg["load"])
        row = {"pair": label, "mode": args.mode, "units": unit, "cg": cg, "newton": newton,
               "ratio": cg["wall_time_s"] / newton["wall_time_s"],
               "max_load_difference": float(np.abs(P_n - P_c).max()), "amplitude": float(np.ptp(P_c))}
        rows.append(row)
        print(f"{label:8} {cg['atoms']:5d} {cg['wall_time_s']:8.1f} {newton['wall_time_s']:10.1f} {row['ratio']:9.1f} "
              f"{row['max_load_difference']:16.2e} {row['amplitude']:17.4g} "
              f"{newton['relaxed_gap_nm'] - cg['relaxed_gap_nm']:13.1e}", flush=True)
        print(f"         newton: {newton['minimizer']}", flush=True)
    record = {"created": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "machine": f"{os.cpu_count()} cores, shared",
              "note": "one process, the two minimizers back to back per pair (Newton first)", "rows": rows}
    args.json.parent.mkdir(parents=True, exist_ok=True)
    old = json.loads(args.json.read_text()) if args.json.exists() else []
    tmp = args.json.with_suffix(".tmp")
    tmp.write_text(json.dumps(old + [record], indent=1))
    tmp.replace(args.json)
    print(f"record appended to {args.json}")


if __name__ == "__main__":
    main()
