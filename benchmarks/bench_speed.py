"""Speed at atomistic accuracy: fe-both and fe on their automatic mesh against LAMMPS statics, side by side.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_speed.py [--pairs case1 "(22,0)@(31,0)"] [--md-steps 2]
                                                            [--steps 24] [--no-md] [--json FILE]

For each tube pair (about 10 nm, chirality radii, axially periodic), in one process on one machine:

* ``atomistic``: LAMMPS molecular statics (flexible walls, AIREBO = REBO + LJ) through the fidelity
  layer, loaded as the shell engine is (``--md-loading distributed``: the walls' relative centre-of-mass
  displacement; ``ring``: one ring of each tube, the load of the first records, 2-10 times as many CG
  iterations), ``--md-steps`` load steps of the FE curve's increment (one period / ``--steps``): their
  mean minimization time is what a curve costs per step (the first relaxation is reported apart);
* ``fe-both`` and ``fe`` with the default (automatic) mesh over a full ``--steps`` curve, relaxation
  included;
* a mesh-converged reference (``fe-both``, cubic, ladder level ``--ref-level``) at the two load values
  where the auto curve has its extremes.

Prints seconds per load step, the ratio against the atomistic per-step time, the amplitude
(max - min) of each curve and the amplitude difference of the auto mesh to the reference.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import time

import numpy as np

from cntstudies import fidelity
from cntstudies.lattice_walls import cutoff
from cntstudies.scene import Scene


def scene_of(pair: str, steps: int) -> Scene:
    if pair.startswith("case"):
        sc = Scene.paper_case(int(pair[4:]))
        return sc.with_changes(tubes={"radii": "unrelaxed"}, fe={"periodic": True}, loading={"steps": steps})
    inner, outer = pair.split("@")
    inner, outer = (tuple(int(v) for v in t.strip("() ").split(",")) for t in (inner, outer))
    return Scene.from_dict({"name": f"z{inner[0]}-{outer[0]}", "tubes": {"inner": inner, "outer": outer, "length": 10.0},
                            "fe": {"periodic": True}, "loading": {"steps": steps}})


def amplitude(ds, out: str) -> float:
    y = ds[out].values
    return float(y.max() - y.min())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", nargs="+", default=["case1", "(22,0)@(31,0)"])
    ap.add_argument("--steps", type=int, default=24, help="load steps of the FE curves")
    ap.add_argument("--md-steps", type=int, default=2, help="load steps of the atomistic run (timing)")
    ap.add_argument("--ref-level", type=int, default=2, help="ladder level of the cubic reference mesh")
    ap.add_argument("--no-md", action="store_true", help="skip LAMMPS (no ratio)")
    ap.add_argument("--md-loading", choices=["distributed", "ring"], default="distributed",
                    help="the statics' load: the walls' relative centre-of-mass displacement (the shell engine's "
                         "load, default) or one ring of each tube (the first records)")
    ap.add_argument("--md-minimizer", choices=["newton", "cg"], default="newton",
                    help="the statics' minimizer: preconditioned Newton-Krylov (the default with AIREBO) or "
                         "LAMMPS' CG (the records before session 11)")
    ap.add_argument("--md-box", choices=["scene", "shortest"], default="scene",
                    help="the statics' periodic box: the scene's length (default) or the shortest of whole common "
                         "periods at least twice AIREBO's LJ cutoff (1.02 nm) and 2 nm, whose loads per length are the same "
                         "once converged (docs/validation.md); per-step times are then per the box's length")
    ap.add_argument("--json", default="", help="append one JSON record per pair to this file")
    args = ap.parse_args()
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}; compiled kernels: "
          f"{__import__('shellfe.compiled', fromlist=['x']).enabled()}")
    # warm-up: imports and numba's cached compilation are not part of a model's cost
    fidelity.run(scene_of("case1", 1).with_changes(fe={"mesh": "fixed", "degree": 2, "n_axial": 4, "n_circ": 8}),
                 "fe-both")
    for pair in args.pairs:
        sc = scene_of(pair, args.steps)
        out, var = sc.loading.output, sc.loading.variable
        rec: dict = {"pair": pair, "steps": args.steps}
        print(f"\n{sc.tubes.pair}  length {sc.tubes.resolved_length:.3f} nm, periodic, {args.steps} load steps")
        print(f"  {'model':<22} {'size':>8} {'s/step':>9} {'total s':>8} {'ratio':>8} {'amplitude':>11}")
        md_step = None
        if not args.no_md:
            # the same load increment as the FE curve (one period in --steps steps), a few steps of it
            du = float(sc.path_values()[1] - sc.path_values()[0])
            md = sc.with_changes(loading={"stop": du * args.md_steps, "steps": args.md_steps},
                                 atomistic={"options": {"loading": args.md_loading, "box": "scene",
                                                        "minimizer": (args.md_minimizer if args.md_loading ==
                                                                      "distributed" else "cg")}})
            if args.md_box == "shortest":
                T = sc.tubes.pair.axial_period
                shortest = max(2.0, 2.0 * cutoff("LJ-AIREBO"))          # as bench_validation.md_box_min
                md = md.with_changes(tubes={"length": T * math.ceil(shortest / T - 1e-9)})
                rec["md_box_nm"] = md.tubes.resolved_length
            t0 = time.perf_counter()
            try:
                ds = fidelity.run(md, "atomistic")
                t = time.perf_counter() - t0
                md_step = float(ds.attrs.get("wall_time_per_step_s", t / (args.md_steps + 1)))
                md_relax = float(ds.attrs.get("wall_time_relax_s", float("nan")))
                iters = ds["min_iterations"].values.tolist() if "min_iterations" in ds else []
                rec["atomistic"] = {"loading": args.md_loading, "minimizer": ds.attrs.get("minimizer", "cg"), "atoms": int(ds.attrs["size"]), "s_per_step": md_step, "relax_s": md_relax,
                                    "total_s": t, "cg_iterations": iters}
                print(f"  {'atomistic (LAMMPS)':<22} {ds.attrs['size']:>8} {md_step:>9.3f} {t:>8.1f} {'1':>8} "
                      f"{'-':>11}   relax {md_relax:.1f} s, CG iterations {iters}")
            except fidelity.FidelityUnavailable as exc:
                print(f"  atomistic unavailable: {exc}")
        curves = {}
        for fid in ("fe-both", "fe"):
            t0 = time.perf_counter()
            ds = fidelity.run(sc, fid)
            t = time.perf_counter() - t0
            # per load step: the chosen mesh's path (relaxation and mesh selection excluded, as for LAMMPS);
            # the total includes relaxation, the auto-mesh probes and the aliasing check
            per = float(ds.attrs.get("wall_time_path_s", t)) / args.steps
            sel = json.loads(ds.attrs["mesh_selection"])
            curves[fid] = ds
            ratio = f"{md_step / per:.0f}x" if md_step else "-"
            m = sel["chosen"]
            label = f"{fid} auto {m['n_axial']}x{m['n_circ']}p{m['degree']}"
            print(f"  {label:<22} {ds.attrs['size']:>8} {per:>9.4f} {t:>8.2f} {ratio:>8} {amplitude(ds, out):>11.5f}"
                  f"   estimate {sel['relative_error_estimate']:.2%}")
            rec[fid] = {"mesh": m, "dofs": int(ds.attrs["size"]), "s_per_step": per, "total_s": t,
                        "amplitude": amplitude(ds, out), "ratio": (md_step / per) if md_step else None,
                        "ratio_total": (md_step * args.steps / t) if md_step else None,
                        "auto_estimate": sel["relative_error_estimate"]}
        # mesh-converged reference at the auto curve's extremes
        y = curves["fe-both"][out].values
        idx = sorted({int(np.argmax(y)), int(np.argmin(y))})
        vals = tuple(float(v) for v in curves["fe-both"][var].values[idx])
        ref_mesh = fidelity.auto_mesh_level(sc.with_changes(fe={"degree": 3}), "fe-both", args.ref_level)
        ref = sc.with_changes(fe={"mesh": "fixed", **ref_mesh,
                                  "options": {"loading": {"kind": sc.loading.mode, "values": vals}}})
        t0 = time.perf_counter()
        dr = fidelity.run(ref, "fe-both")
        t = time.perf_counter() - t0
        a_ref = amplitude(dr, out)
        a_auto = float(y[idx].max() - y[idx].min())
        err = abs(a_auto - a_ref) / a_ref if a_ref > 0 else float("nan")
        print(f"  reference fe-both {ref_mesh['n_axial']}x{ref_mesh['n_circ']}p3 ({dr.attrs['size']} dofs, "
              f"{t:.1f} s): amplitude {a_ref:.5f}; auto mesh differs by {err:.3%}")
        rec["reference"] = {"mesh": ref_mesh, "dofs": int(dr.attrs["size"]), "amplitude": a_ref,
                            "auto_error": err, "total_s": t}
        if args.json:
            with open(args.json, "a") as fh:
                fh.write(json.dumps(rec) + "\n")


if __name__ == "__main__":
    main()
