"""Diagnosis of the armchair deficit (docs/validation.md): statics with a rigid inner tube, only the outer one
relaxing, and the continuum's counterpart (``fe``, outer slave, inner master rigid at its chirality radius), with
the first shell optionally scaled.

    python benchmarks/diag_rigid_inner.py LJ-AIREBO a15-20 [--scale 1.17]   # extra [md] for the statics; ~30 s (LJ)
"""
import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import bench_validation as bench  # noqa: E402


def statics(label: str) -> dict:
    """The rigid-inner statics of one pair (record ``<pair>--[KC--]md_statics_rigid_inner.json``)."""
    from cntatomistic.tubes import tube_statics

    i, o = next((i, o) for lab, i, o, _ in bench.PAIRS if lab == label)
    g = bench.pair_geometry(i, o)
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = tube_statics(inner=i, outer=o, cells=g["cells"], steps=g["u"], ftol=bench.MD_FTOL, max_iter=20000,
                          a_cc=bench.POTENTIALS[bench.POTENTIAL]["a_cc"], loading="distributed", rigid_inner=True,
                          **bench.POTENTIALS[bench.POTENTIAL]["md"])
    P = ds.pullout_force.values
    rec = {"label": label, "rung": "md statics, rigid inner tube (distributed load)", "u": ds.u_measured.values.tolist(),
           "pullout_force": P.tolist(), "relaxed_radii": ds.relaxed_radius.values.tolist(),
           "relaxed_gap": float(ds.attrs["relaxed_mean_gap_nm"]), "atoms": int(ds.attrs["atoms"]),
           "wall_time_s": time.perf_counter() - t, "units": "nN", "ftol_eV_per_A": bench.MD_FTOL,
           "a_cc_nm": bench.POTENTIALS[bench.POTENTIAL]["a_cc"]}
    bench._write(bench._record_path(label, "md_statics_rigid_inner"), rec)
    return rec


def continuum(label: str, scale: float = 1.0) -> float:
    """``fe`` amplitude [nN]: outer slave, inner master rigid at its chirality radius, shell 1 times ``scale``."""
    import contactlaws as cl
    from cntstudies import fidelity

    i, o = next((i, o) for lab, i, o, _ in bench.PAIRS if lab == label)
    r = cl.recommend(bench.POTENTIAL)
    p = cl.get_law(r.law, r.parameter_set).parameters.model_dump()
    p["shells"][0] = {**p["shells"][0], "amplitude": p["shells"][0]["amplitude"] * scale,
                      "amplitude2": p["shells"][0]["amplitude2"] * scale}
    sc = bench.scene_for(label, i, o, "unrelaxed", None)
    sc = sc.with_changes(tubes={"radii": [sc.tubes.pair.inner.radius, sc.tubes.pair.outer.radius]},
                         law={"parameters": p})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        P = fidelity.run(sc, "fe").pullout_force.values
    return float(P.max() - P.min())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("potential", choices=sorted(bench.POTENTIALS))
    ap.add_argument("pair")
    ap.add_argument("--scale", type=float, nargs="*", default=[1.0], help="factors on shell 1 of the continuum")
    ap.add_argument("--no-md", action="store_true", help="read the statics' record instead of running them")
    args = ap.parse_args(argv)
    bench.use_potential(args.potential)
    import json

    rec = (json.loads(bench._record_path(args.pair, "md_statics_rigid_inner").read_text()) if args.no_md
           else statics(args.pair))
    print(f"{args.potential} {args.pair}: statics, rigid inner tube: amplitude {np.ptp(rec['pullout_force']):.4f} nN")
    for s in args.scale:
        print(f"  fe (outer slave, inner rigid at its chirality radius), shell 1 x {s}: {continuum(args.pair, s):.4f} nN")
    return 0


if __name__ == "__main__":
    sys.exit(main())
