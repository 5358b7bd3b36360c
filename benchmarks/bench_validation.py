"""Predictive validation: continuum rungs from chirality radii against flexible LAMMPS statics of the same pairs.

    python benchmarks/bench_validation.py --md --jobs 2     # LAMMPS statics of the missing pairs (extra [md])
    python benchmarks/bench_validation.py                   # continuum rungs, table and figure from the records
    python benchmarks/bench_validation.py --markdown        # the table of docs/validation.md

Pairs (:data:`PAIRS`): zigzag (n,0)@(n+9,0) and armchair (n,n)@(n+5,n+5), inner radii 0.39-1.40 nm, and a
same-angle chiral pair, each an axially periodic box of about 10 nm (whole common periods). The reference:
molecular statics with flexible walls, REBO inside them and AIREBO's LJ between them (``tube_statics(...,
intralayer="airebo")``, ftol 1e-4 eV/A), the inner tube's ring pulled in prescribed steps. By the mirror
symmetry of achiral pairs the force is odd in ``u`` with period ``T_f`` (half the common period), so its
fundamental peaks at ``T_f/4`` and ``3 T_f/4``: the path samples ``0, T_f/4, T_f/2, 3 T_f/4`` and the amplitude is
max - min of those samples, for every rung alike (the rungs are also run finely, see ``amplitude_fine``).

Continuum rungs, all from chirality radii and the law, set and material that ``contactlaws.recommend`` gives
for the reference's potential (``LJ-AIREBO``): ``fe-both`` (both walls deformable shells, periodic cell),
``fe`` (rigid master at the predicted relaxed radius), ``rigid`` and ``analytical`` at the predicted relaxed
radii (:mod:`contactlaws.relaxation`, the cheap predictive rung). Records: ``benchmarks/results/validation``.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results" / "validation"
POTENTIAL = "LJ-AIREBO"
#: (label, inner, outer, kind); lengths: whole common periods closest to 10 nm
PAIRS = [
    ("z10-19", (10, 0), (19, 0), "zigzag"), ("z17-26", (17, 0), (26, 0), "zigzag"),
    ("z26-35", (26, 0), (35, 0), "zigzag"), ("z36-45", (36, 0), (45, 0), "zigzag"),
    ("a6-11", (6, 6), (11, 11), "armchair"), ("a10-15", (10, 10), (15, 15), "armchair"),
    ("a15-20", (15, 15), (20, 20), "armchair"), ("a21-26", (21, 21), (26, 26), "armchair"),
    ("c14.6-21.9", (14, 6), (21, 9), "chiral"),
]
MD_FTOL = 1e-4          # eV/A, as the ladder benchmark's statics
TARGET_LENGTH = 10.0    # nm


def pair_geometry(inner, outer) -> dict[str, Any]:
    """Cells, length [nm], force period [nm] and the MD path of a pair."""
    from contactlaws.nanotube import TubePair

    pair = TubePair.from_indices(inner, outer)
    T = pair.axial_period
    cells = max(1, round(TARGET_LENGTH / T))
    chiral = pair.inner.m not in (0, pair.inner.n)
    force_period = T if chiral else T / 2.0
    # chiral: the rigid force vanishes; a short path (as the ladder benchmark's Case 3), not one long period
    u = np.array([0.0, 0.05, 0.10, 0.15]) if chiral else force_period * np.array([0.0, 0.25, 0.5, 0.75])
    return {"cells": cells, "length": cells * T, "period": T, "force_period": force_period, "u": u.tolist(),
            "chiral": bool(chiral), "gap_chirality": pair.gap, "radii_chirality": [pair.inner.radius, pair.outer.radius]}


def _record_path(label: str, rung: str) -> Path:
    return RESULTS / f"{label}--{rung}.json"


def _write(path: Path, rec: dict[str, Any]) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(rec, indent=1) + "\n")
    tmp.replace(path)


def run_md(label: str, inner, outer) -> dict[str, Any]:
    """Flexible LAMMPS statics of one pair; its record (also written)."""
    import warnings

    from cntatomistic.tubes import tube_statics

    geo = pair_geometry(inner, outer)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = tube_statics(inner=inner, outer=outer, cells=geo["cells"], potential="LJ", intralayer="airebo",
                          steps=geo["u"], ftol=MD_FTOL, max_iter=3000)
    rec = {"label": label, "inner": list(inner), "outer": list(outer), "rung": "md statics", "potential": POTENTIAL,
           **geo, "pullout_force": ds.pullout_force.values.tolist(), "units": "nN",
           "reaction": ds.reaction.values.tolist() if "reaction" in ds else None,
           "relaxed_radii": ds.relaxed_radius.values.tolist(), "relaxed_gap": float(ds.attrs["relaxed_mean_gap_nm"]),
           "atoms": int(ds.attrs["atoms"]), "cg_iterations": ds.min_iterations.values.astype(int).tolist(),
           "wall_time_s": time.perf_counter() - t0, "wall_time_relax_s": float(ds.attrs["wall_time_relax_s"]),
           "ftol_eV_per_A": MD_FTOL, "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
    _write(_record_path(label, "md_statics"), rec)
    return rec


def md_main(jobs: int, only: list[str] | None) -> int:
    RESULTS.mkdir(parents=True, exist_ok=True)
    todo = [(lab, i, o) for lab, i, o, _ in PAIRS if (only is None or lab in only)
            and not _record_path(lab, "md_statics").exists()]
    todo.sort(key=lambda t: -sum(t[1]) - sum(t[2]))                     # largest first
    print(f"LAMMPS statics of {len(todo)} pairs on {jobs} processes: {[t[0] for t in todo]}", flush=True)
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(run_md, *t): t[0] for t in todo}
        for fut, lab in futures.items():
            try:
                rec = fut.result()
                print(f"{lab}: {rec['atoms']} atoms, amplitude {max(rec['pullout_force']) - min(rec['pullout_force']):.4f}"
                      f" nN, relaxed gap {rec['relaxed_gap']:.4f} nm, {rec['wall_time_s']:.0f} s", flush=True)
            except Exception as exc:                                   # the others go on; the record is missing
                print(f"{lab}: failed: {type(exc).__name__}: {exc}", flush=True)
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--md", action="store_true", help="run the LAMMPS statics of the pairs without a record")
    ap.add_argument("--jobs", type=int, default=1, help="parallel LAMMPS processes (--md)")
    ap.add_argument("--pairs", nargs="*", default=None, help="labels of the pairs (default: all)")
    args = ap.parse_args(argv)
    if args.md:
        return md_main(args.jobs, args.pairs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
