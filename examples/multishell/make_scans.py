"""Rigid flat-bilayer LAMMPS scans on a full registry cell, for the multi-shell fit.

Writes ``plugins/multishell/src/contactlaws_multishell/scans/flat_<potential>.nc``
(the scans the multishell parameter sets cite). Needs the ``[md]`` extra.

    python examples/multishell/make_scans.py [LJ KC Lebedeva]
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from contactlaws import archive
from cntatomistic.scans import flat_scan

A_CC = 0.1397
OUT = Path(__file__).resolve().parents[2] / "plugins/multishell/src/contactlaws_multishell/scans"

# a full periodic registry cell (l_a = 3 a_cc, l_z = sqrt(3) a_cc): 12 x 8 points
G_A = np.arange(12) * (3 * A_CC / 12)
G_Z = np.arange(8) * (math.sqrt(3) * A_CC / 8)
G_N = np.round(np.arange(0.29, 0.6001, 0.01), 4)


def main(potentials: list[str]) -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for pot in potentials:
        t0 = time.perf_counter()
        ds = flat_scan(pot, g_n=G_N, g_a=G_A, g_z=G_Z)
        ds.attrs["purpose"] = "multishell calibration: full registry cell 12 x 8, g_n 0.29-0.60 nm"
        path = archive.write(ds, OUT / f"flat_{pot}.nc")
        print(f"{pot}: {ds.energy.size} points in {time.perf_counter() - t0:.0f} s -> {path}")


if __name__ == "__main__":
    main(sys.argv[1:] or ["LJ", "KC", "Lebedeva"])
