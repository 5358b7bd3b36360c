"""The rigid-master error of the paper's shell model, and how fe-both removes it.

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_fe_both.py [--case 1 2] [--mesh 8x48] [--steps 8] [--cell 0]

For each case: ``fe`` with the inner and with the outer tube as the deformable slave (rigid master
at the paper's relaxed radius), and ``fe-both`` integrated over the inner wall, the outer wall and
both (two-half-pass). Axially periodic cell (``--cell`` nm, default the smallest whole number of
common periods >= 2 nm) scaled to the paper's tube length; ``--steps`` load steps over one axial
period. Prints the peak-to-peak pull-out force [nN], Newton iterations, wall time [s], dofs, the
rigid-master error |outer - inner| / inner of ``fe`` and the same spread for ``fe-both``.
"""
from __future__ import annotations

import argparse
import json
import time

from cntstudies import fidelity
from cntstudies.scene import Scene

RUNS = (("fe inner slave", "fe", {"slave": "inner"}), ("fe outer slave", "fe", {"slave": "outer"}),
        ("fe-both inner", "fe-both", {"integration": "inner"}), ("fe-both outer", "fe-both", {"integration": "outer"}),
        ("fe-both both", "fe-both", {"integration": "both"}))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--mesh", default="8x48", help="n_axial x n_circ of the periodic cell")
    ap.add_argument("--steps", type=int, default=8)
    ap.add_argument("--cell", type=float, default=0.0, help="cell length [nm] (0: default)")
    ap.add_argument("--json", default="", help="append one JSON record per run to this file")
    args = ap.parse_args()
    na, nc = (int(v) for v in args.mesh.split("x"))
    for case in args.case:
        amp = {}
        print(f"Case {case}, periodic cell, mesh {args.mesh}, {args.steps} steps")
        print(f"  {'model':<16} {'P p-p [nN]':>11} {'dofs':>6} {'time [s]':>9}  Newton iterations")
        for label, fid, opts in RUNS:
            fe = {"periodic": True, "n_axial": na, "n_circ": nc, **opts}
            if args.cell:
                fe["cell_length"] = args.cell
            sc = Scene.paper_case(case).with_changes(fe=fe, loading={"steps": args.steps})
            t0 = time.perf_counter()
            try:
                ds = fidelity.run(sc, fid)
            except (fidelity.FidelityUnavailable, RuntimeError, ValueError) as exc:
                print(f"  {label:<16} failed: {exc}")
                continue
            P = ds["pullout_force"].values
            amp[label] = float(P.max() - P.min())
            t = time.perf_counter() - t0
            iters = ds["newton_iterations"].values.tolist() if "newton_iterations" in ds else ""
            print(f"  {label:<16} {amp[label]:>11.5f} {ds.attrs['size']:>6} {t:>9.1f}  {iters}")
            if args.json:
                with open(args.json, "a") as fh:
                    fh.write(json.dumps({"case": case, "mesh": args.mesh, "model": label, "amplitude": amp[label],
                                         "dofs": int(ds.attrs["size"]), "time": t}) + "\n")
        if "fe inner slave" in amp and "fe outer slave" in amp:
            a, b = amp["fe inner slave"], amp["fe outer slave"]
            print(f"  rigid-master error of fe: {abs(b - a) / a:.2%}")
        if "fe-both inner" in amp and "fe-both outer" in amp:
            a, b = amp["fe-both inner"], amp["fe-both outer"]
            print(f"  fe-both, inner vs outer integration: {abs(b - a) / a:.2%}")


if __name__ == "__main__":
    main()
