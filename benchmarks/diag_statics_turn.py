"""Diagnosis: where the validation's free statics turn the inner wall, against the predicted symmetric orientations.

The statics of ``bench_validation.py`` (same box, tolerance and load points) hold only the walls' axial separation;
``tube_statics`` records each step's ``wall_turn``, the inner wall's rotation relative to the outer's since they
were built (``cntatomistic.holds.relative_turn``). ``cntatomistic.symmetry.symmetric_orientations`` predicts, from
the two lattices alone, the turns where a mirror or glide plane of both walls makes the registry's moment vanish.

    python benchmarks/diag_statics_turn.py a15-20 a10-15                 # LJ inside AIREBO, about 2 min
    python benchmarks/diag_statics_turn.py --potential KC-REBO a15-20    # KC between REBO walls (CG), about 6 min

Measured: LJ ``a15-20`` 0.50001 degrees at every loaded point (predicted 0.5), ``a10-15`` 1.0008 (1.0); KC
``a15-20`` 0.50000. Records: ``benchmarks/results/validation/diagnosis/statics_turn--[KC--]<pair>.json``.
"""
from __future__ import annotations

import argparse
import math
import time
import warnings

import bench_validation as bench


def measure(label: str) -> dict:
    from cntatomistic.symmetry import symmetric_orientations
    from cntatomistic.tubes import tube_statics

    inner, outer, kind = next((i, o, k) for lab, i, o, k in bench.PAIRS if lab == label)
    geo = bench.pair_geometry(inner, outer)
    a_cc = bench.POTENTIALS[bench.POTENTIAL]["a_cc"]
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = tube_statics(inner=inner, outer=outer, cells=geo["md_cells"], steps=geo["u"], ftol=bench.md_ftol(kind),
                          max_iter=20000, a_cc=a_cc, loading=bench.MD_LOADING, **bench.POTENTIALS[bench.POTENTIAL]["md"])
    scale = geo["length"] / geo["md_length"]
    return {"label": label, "potential": bench.POTENTIAL, "u": list(geo["u"]),
            "pullout_force": (ds.pullout_force.values * scale).tolist(), "units": "nN (per the pair's ~10 nm)",
            "wall_turn_deg": [math.degrees(t) for t in ds.wall_turn.values],
            "wall_turn_relaxed_deg": math.degrees(ds.attrs["wall_turn_relaxed_rad"]),
            "symmetric_classes_deg": [math.degrees(p) for p in symmetric_orientations(inner, outer, a_cc)],
            "symmetric_all_deg": [math.degrees(p) for p in symmetric_orientations(inner, outer, a_cc, classes=False)],
            "minimizer": ds.attrs["minimizer"], "wall_time_s": time.perf_counter() - t0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pairs", nargs="+")
    ap.add_argument("--potential", choices=sorted(bench.POTENTIALS), default="LJ-AIREBO")
    a = ap.parse_args()
    bench.use_potential(a.potential)
    out = bench.RESULTS / "diagnosis"
    out.mkdir(parents=True, exist_ok=True)
    for label in a.pairs:
        rec = measure(label)
        tag = bench.POTENTIALS[a.potential]["tag"]
        bench._write(out / f"statics_turn--{tag}{label}.json", rec)
        print(f"{label} ({a.potential}): turn at the load points {[round(t, 5) for t in rec['wall_turn_deg']]} deg, "
              f"after the relaxation {rec['wall_turn_relaxed_deg']:.4f}; predicted classes "
              f"{[round(t, 4) for t in rec['symmetric_classes_deg']]} (all: "
              f"{[round(t, 4) for t in rec['symmetric_all_deg']]}); {rec['wall_time_s']:.0f} s")


if __name__ == "__main__":
    main()
