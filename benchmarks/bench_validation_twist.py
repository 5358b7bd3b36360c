"""Twisting moments of periodic tube pairs: flexible LAMMPS statics loaded as the shell engine is, against the
rigid tubes and the continuum rungs (docs/validation.md).

    python benchmarks/bench_validation_twist.py --md [--potential KC-REBO]   # statics and rigid tubes (extra [md])
    python benchmarks/bench_validation_twist.py --run [--potential KC-REBO]  # the continuum rungs (~4 min)
    python benchmarks/bench_validation_twist.py [--potential KC-REBO]        # the table from the records

The statics hold the walls' linearized relative rotation with a torsional spring and their axial separation with
the axial one (``tube_statics(mode="twist", loading="distributed")``), every atom free: a ring load, the first
records' (``*--md_statics_twist.json``), left a noise of 1e-3 nN nm. The statics run the shortest box of
whole common periods at least twice the cutoff (:func:`bench_validation.md_box_min`, CG and the Newton polish),
their loads scaled to the continuum's cells; the first records, 10 nm boxes with CG alone, are
``*twist_md_statics_cg10nm.json``. Eight rotations over the moment's period
``2 pi / lcm(d_in, d_out)`` (``d`` the walls' pure rotational symmetry orders); the amplitude is max - min of the
samples. Pairs: a zigzag, an armchair and the chiral pair of the validation suite, and ``a5-10`` = (5,5)@(10,10),
whose walls are rotationally commensurate (C5 in C10) and which has a moment even as rigid tubes. Records:
``results/validation/<pair>--[KC--]twist_<rung>.json``.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import bench_validation as bench  # noqa: E402

#: (label, inner, outer, axial cells)
PAIRS = [("z26-35", (26, 0), (35, 0), None), ("a15-20", (15, 15), (20, 20), None),
         ("c14.6-21.9", (14, 6), (21, 9), None), ("a5-10", (5, 5), (10, 10), 40)]
POINTS = 8
FTOL = 1e-6          # eV/A: the moments are 1e-2 nN nm at most
MAX_ITER = 20000     # CG iterations per step (KC pairs reach it: --max-iter bounds their cost)


def geometry(inner, outer, cells) -> dict[str, Any]:
    """Cells and the rotations [rad] of one pair: ``POINTS`` over ``2 pi / lcm(d_in, d_out)``."""
    pg = bench.pair_geometry(inner, outer)
    if cells is None:
        cells = pg["cells"]
    period = 2.0 * math.pi / math.lcm(math.gcd(*inner), math.gcd(*outer))
    return {"cells": cells, "md_cells": pg["md_cells"], "period": period,
            "phi": (period * np.arange(POINTS) / POINTS).tolist()}


def _path(label: str, rung: str) -> Path:
    return bench.RESULTS / f"{label}--{bench.POTENTIALS[bench.POTENTIAL]['tag']}twist_{rung}.json"


def run_md(label: str, inner, outer, cells, max_iter: int = MAX_ITER) -> dict[str, Any]:
    """Flexible statics and rigid LAMMPS tubes of one pair; the statics' record (both written)."""
    from cntatomistic.tubes import rigid_tube_scan, tube_statics

    geo = geometry(inner, outer, cells)
    md = bench.POTENTIALS[bench.POTENTIAL]["md"]
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = tube_statics(inner=inner, outer=outer, cells=geo["md_cells"], mode="twist", steps=geo["phi"], ftol=FTOL,
                          max_iter=max_iter, a_cc=bench.POTENTIALS[bench.POTENTIAL]["a_cc"], loading="distributed", **md)
    scale = geo["cells"] / geo["md_cells"]          # the short box's loads per the continuum's length
    rec = {"label": label, "inner": list(inner), "outer": list(outer), "rung": "md statics (distributed twist)",
           "potential": bench.POTENTIAL, **geo, "twisting_moment": (ds.twisting_moment.values * scale).tolist(),
           "reaction": (ds.reaction.values * scale).tolist(), "phi_measured": ds.phi_measured.values.tolist(),
           "pullout_force": (ds.pullout_force.values * scale).tolist(), "units": "nN nm (moment), nN (force)",
           "force_scale": scale, "residual_force_nN": ds.residual_force.values.tolist(),
           "newton_polish": ds.attrs["newton_polish"],
           "atoms": int(ds.attrs["atoms"]), "ftol_eV_per_A": FTOL, "max_iter": max_iter,
           "cg_iterations": ds.min_iterations.values.astype(int).tolist(), "wall_time_s": time.perf_counter() - t0,
           "boundary_conditions": ds.attrs["boundary_conditions"], "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    bench._write(_path(label, "md_statics"), rec)
    pot = "LJ-AIREBO" if bench.POTENTIAL == "LJ-AIREBO" else md["potential"]
    r = rigid_tube_scan(inner=inner, outer=outer, cells=geo["cells"], mode="twist", steps=geo["phi"], potential=pot,
                        a_cc=bench.POTENTIALS[bench.POTENTIAL]["a_cc"])
    bench._write(_path(label, "rigid_lammps"), {"label": label, "rung": "rigid LAMMPS tubes", **geo,
                                                "twisting_moment": r.twisting_moment.values.tolist(), "units": "nN nm"})
    return rec


#: continuum rungs: record name -> (fidelity, scene FE changes); "fe_both_atoms": the walls interact through their
#: atoms with the reference's interlayer potential, which couples harmonics a registry law cannot
RUNGS = {"rigid": ("rigid", lambda: {}), "fe_both": ("fe-both", lambda: {}),
         "fe_both_atoms": ("fe-both", lambda: {"interaction": "atoms", "pair_potential": bench.POTENTIAL})}


def run_continuum(label: str, inner, outer, cells, fid: str, write: bool = True, rung: str | None = None
                  ) -> dict[str, Any]:
    """The twisting moments of one continuum rung (chirality radii, the recommended calibration); its record
    (written unless ``write`` is False). ``rung`` names a :data:`RUNGS` entry (default: the fidelity's own)."""
    from cntstudies import fidelity

    rung = rung or fid.replace("-", "_")
    geo = geometry(inner, outer, cells)
    sc = bench.scene_for(label, inner, outer, "unrelaxed", None)
    sc = sc.with_changes(tubes={"unit_cells": geo["cells"]}, loading={"mode": "twist", "points": geo["phi"]},
                         fe=RUNGS[rung][1]())
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = fidelity.run(sc, fid)
    rec = {"label": label, "rung": fid, **geo, "phi": ds.phi.values.tolist(),
           "twisting_moment": ds.twisting_moment.values.tolist(), "units": "nN nm",
           "size": int(ds.attrs.get("size", -1)), "size_kind": str(ds.attrs.get("size_kind", "")),
           "wall_time_s": time.perf_counter() - t0}
    if write:
        bench._write(_path(label, rung), rec)
    return rec


def rows() -> list[dict[str, Any]]:
    """One row per recorded pair: amplitudes (max - min) [nN nm] of every rung, and the statics' residual."""
    out = []
    for label, *_ in PAIRS:
        recs = {r: json.loads(_path(label, r).read_text()) for r in ("md_statics", "rigid_lammps", *RUNGS)
                if _path(label, r).exists()}
        if "md_statics" not in recs or recs["md_statics"].get("status", "ok") != "ok":     # failed runs: kept, not used
            continue
        md = recs["md_statics"]
        # as the statics measure theirs: max - min at their rotations (the continuum's paths pass through them)
        amp = {r: float(np.ptp(np.interp(md["phi"], v.get("phi", md["phi"]), v["twisting_moment"])))
               for r, v in recs.items()}
        out.append({"pair": label, "atoms": md["atoms"], **{f"amp_{r}": a for r, a in amp.items()},
                    "spring_residual": float(np.abs(np.subtract(md["reaction"], md["twisting_moment"])).max()),
                    "max_pullout": float(np.abs(md["pullout_force"]).max())})
    return out


def table(rs: list[dict[str, Any]]) -> str:
    head = ("| pair | atoms | flexible statics | rigid LAMMPS | `rigid` | `fe-both` | `fe-both`, atoms | "
            "spring - interlayer |\n|---|---|---|---|---|---|---|---|")
    def f(r, k):
        return f"{r[k]:.2e}" if k in r else "-"
    return "\n".join([head] + [f"| {r['pair']} | {r['atoms']} | {f(r, 'amp_md_statics')} | {f(r, 'amp_rigid_lammps')} | "
                               f"{f(r, 'amp_rigid')} | {f(r, 'amp_fe_both')} | {f(r, 'amp_fe_both_atoms')} | "
                               f"{r['spring_residual']:.1e} |" for r in rs])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--potential", default="LJ-AIREBO", choices=sorted(bench.POTENTIALS))
    ap.add_argument("--md", action="store_true", help="run the LAMMPS statics and rigid tubes of missing pairs")
    ap.add_argument("--run", action="store_true", help="run the continuum rungs (rigid, fe-both)")
    ap.add_argument("--max-iter", type=int, default=MAX_ITER, help="CG iterations per step of the statics")
    ap.add_argument("--only", nargs="*", help="pair labels")
    ap.add_argument("--rungs", nargs="*", help=f"continuum rungs of --run (default all: {', '.join(RUNGS)})")
    args = ap.parse_args(argv)
    bench.use_potential(args.potential)
    bench.RESULTS.mkdir(parents=True, exist_ok=True)
    for label, i, o, cells in PAIRS:
        if args.only and label not in args.only:
            continue
        if args.md and not _path(label, "md_statics").exists():
            rec = run_md(label, i, o, cells, args.max_iter)
            print(f"{label}: statics {rec['atoms']} atoms, amplitude {np.ptp(rec['twisting_moment']):.3e} nN nm, "
                  f"{rec['wall_time_s']:.0f} s", flush=True)
        if args.run:
            for rung, (fid, _) in RUNGS.items():
                if args.rungs and rung not in args.rungs:
                    continue
                rec = run_continuum(label, i, o, cells, fid, rung=rung)
                print(f"{label}: {rung} amplitude {np.ptp(rec['twisting_moment']):.3e} nN nm, "
                      f"{rec['wall_time_s']:.0f} s", flush=True)
    if not args.md:
        print(f"Twisting moments [nN nm], {bench.POTENTIALS[bench.POTENTIAL]['label']}, amplitude max - min over one "
              "rotational period")
        print(table(rows()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
