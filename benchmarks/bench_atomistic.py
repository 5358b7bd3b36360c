"""Timings of the atomistic reference (LAMMPS, serial). Not a test: prints numbers.

Run:  python benchmarks/bench_atomistic.py
"""
import time

import numpy as np

from cntatomistic.adapter import lammps_available


def timed(label, fn, per):
    t = time.perf_counter()
    out = fn()
    dt = time.perf_counter() - t
    print(f"{label:55s} {dt:8.2f} s total  {dt / per * 1e3:9.1f} ms/{'point' if per > 1 else 'run'}")
    return out


def main() -> None:
    ok, why = lammps_available()
    if not ok:
        print(f"skipped: {why}")
        return
    from cntatomistic.scans import flat_scan
    from cntatomistic.tubes import rigid_tube_scan, tube_statics

    gn = np.linspace(0.3, 0.5, 5)
    for name in ("LJ", "LJ-AIREBO", "KC", "Lebedeva"):
        timed(f"flat scan {name} (4x7 cells, 224 atoms), 5x13x3 points", lambda: flat_scan(name, g_n=gn), 5 * 39)
    for case in (1, 2):
        timed(f"rigid tube case {case} LJ pull-out, paper length, 9 steps",
              lambda: rigid_tube_scan(case=case, potential="LJ", steps=np.linspace(0, 0.2, 9)), 9)
    timed("statics CNT(26,0)@(35,0) 4 cells LJ/AIREBO, relax + 3 steps",
          lambda: tube_statics(case=1, cells=4, intralayer="airebo", steps=[0.0, 0.02, 0.04]), 3)


if __name__ == "__main__":
    main()
